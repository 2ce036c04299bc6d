<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS 2.9 profiles for ddmr-remote. Names are used in common/dds/topics.hpp.
     The transport under the emulated network must be lossless: what is lost is exactly
     what the netem was told to lose. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <!-- Plain UDPv4 on every interface, for ddmr_udp_only (several hosts, containers). -->
        <transport_id>ddmr_udpv4</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
      <transport_descriptor>
        <!-- UDPv4 on the loopback interface only: on one host nothing leaves the machine, discovery included. -->
        <transport_id>ddmr_udpv4_loopback</transport_id>
        <type>UDPv4</type>
        <!-- Unicast discovery reaches the participant ids 0..N-1 of each initial peer: 4 by default, too few for one netem with four robots and operators (nine participants). -->
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
      <transport_descriptor>
        <!-- Shared memory between processes of one host (~18 us). -->
        <transport_id>ddmr_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
    </transport_descriptors>

    <!-- Participants ======================================================= -->

    <participant profile_name="ddmr_default">
      <rtps>
        <!-- One host: SHM for data, UDPv4 on loopback only, so that no packet (not even multicast discovery) leaves the machine. -->
        <userTransports>
          <transport_id>ddmr_shm</transport_id>
          <transport_id>ddmr_udpv4_loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <!-- Lease 2 s (default 20 s): a killed peer is dropped within 2 s, so that no reliable writer keeps a dead reader's history and blocks the loop (measured: 15 s stalls with the default). In lockstep the nodes announce an infinite lease instead (dds::ParticipantOptions::infinite_lease). -->
          <discovery_config>
            <leaseDuration>
              <sec>2</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>0</sec>
              <nanosec>500000000</nanosec>
            </leaseAnnouncement>
          </discovery_config>
          <!-- Discovery by unicast to 127.0.0.1: the loopback interface carries no multicast. -->
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>

    <participant profile_name="ddmr_udp_loopback">
      <rtps>
        <!-- UDPv4 only, on loopback: the UDP path of ddmr_udp_only, tested on one host without leaving it. -->
        <userTransports>
          <transport_id>ddmr_udpv4_loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <!-- Lease 2 s (default 20 s): a killed peer is dropped within 2 s, so that no reliable writer keeps a dead reader's history and blocks the loop (measured: 15 s stalls with the default). In lockstep the nodes announce an infinite lease instead (dds::ParticipantOptions::infinite_lease). -->
          <discovery_config>
            <leaseDuration>
              <sec>2</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>0</sec>
              <nanosec>500000000</nanosec>
            </leaseAnnouncement>
          </discovery_config>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>

    <participant profile_name="ddmr_udp_only">
      <rtps>
        <!-- UDPv4 only, no SHM: containers and separate hosts do not share /dev/shm. -->
        <userTransports>
          <transport_id>ddmr_udpv4</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <!-- Lease 2 s (default 20 s): a killed peer is dropped within 2 s, so that no reliable writer keeps a dead reader's history and blocks the loop (measured: 15 s stalls with the default). In lockstep the nodes announce an infinite lease instead (dds::ParticipantOptions::infinite_lease). -->
          <discovery_config>
            <leaseDuration>
              <sec>2</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>0</sec>
              <nanosec>500000000</nanosec>
            </leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <!-- stream: heading samples, commands, lockstep markers ======================= -->

    <data_writer profile_name="stream">
      <topic>
        <!-- KEEP_ALL: a sample leaves the history only when every reader acknowledged it; none is overwritten. -->
        <historyQos>
          <kind>KEEP_ALL</kind>
        </historyQos>
        <!-- Generous bounds: 5 s of 1 kHz backlog per instance, 32 instances (robots x key); Fast DDS 2.9 demands max_samples >= max_instances * max_samples_per_instance. Reached only by a stalled reader. -->
        <resourceLimitsQos>
          <max_samples>160000</max_samples>
          <max_instances>32</max_instances>
          <max_samples_per_instance>5000</max_samples_per_instance>
          <allocated_samples>1000</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <!-- RELIABLE: the transport repairs its own losses; the loop's write() blocks at most 100 ms on a full history, then fails and is counted. -->
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time>
            <sec>0</sec>
            <nanosec>100000000</nanosec>
          </max_blocking_time>
        </reliability>
        <!-- VOLATILE: a stream sample is useful only around its stamp; late joiners need none of the past. -->
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <!-- Liveliness AUTOMATIC, lease 1 s: a reader learns within 1 s that a writer's process died (the robot logs it). -->
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>1</sec>
          </lease_duration>
          <announcement_period>
            <sec>0</sec>
            <nanosec>250000000</nanosec>
          </announcement_period>
        </liveliness>
        <!-- Deadline 10 ms offered (a sample per instance at least every 10 ms; they come every 1 ms): the robot requests its watchdog's overdue_after (>= 10 ms) on the streams it lives on and counts the misses DDS reports. -->
        <deadline>
          <period>
            <sec>0</sec>
            <nanosec>10000000</nanosec>
          </period>
        </deadline>
        <!-- SYNCHRONOUS: sent in write() itself, no queueing thread between the loop and the wire (lowest latency). -->
        <publishMode>
          <kind>SYNCHRONOUS</kind>
        </publishMode>
        <!-- Data sharing OFF: Fast DDS 2.9 never shares a keyed type (AUTOMATIC silently stays off), and every type of ours is keyed by robot_id; on one host the samples go through the shared-memory transport instead. As a trial with the stream keys removed, data sharing did engage (fast_datasharing_* segments in /dev/shm) and made lockstep slower: 4.9x real time against 8.7x (2026-12-24, bench/lockstep_speed.sh 5 12). -->
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <times>
        <!-- Heartbeat every 10 ms instead of 3 s: a repaired loss stalls the ordered stream for ms, not seconds. -->
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>10000000</nanosec>
        </heartbeatPeriod>
      </times>
    </data_writer>

    <data_reader profile_name="stream">
      <topic>
        <!-- KEEP_ALL: the listener takes every sample at once; nothing is overwritten meanwhile. -->
        <historyQos>
          <kind>KEEP_ALL</kind>
        </historyQos>
        <!-- Same generous bounds as the writer. -->
        <resourceLimitsQos>
          <max_samples>160000</max_samples>
          <max_instances>32</max_instances>
          <max_samples_per_instance>5000</max_samples_per_instance>
          <allocated_samples>1000</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <!-- Liveliness AUTOMATIC, lease 2 s requested (the writers offer 1 s): without a finite lease the reader does not track its writers, and a killed one would never be reported. -->
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>2</sec>
          </lease_duration>
        </liveliness>
        <!-- RELIABLE: must match the writer's; requests repairs. -->
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <!-- VOLATILE: as the writer. -->
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <!-- Data sharing OFF, as the writer. -->
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
    </data_reader>

    <!-- state: link configuration, design parameters ============================ -->

    <data_writer profile_name="state">
      <topic>
        <!-- KEEP_LAST 1 per instance (robot): only the current configuration matters. -->
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <!-- RELIABLE: a configuration must arrive. -->
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <!-- TRANSIENT_LOCAL: the writer keeps the last sample for readers that join later. -->
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <!-- SYNCHRONOUS: rare writes; sent before write() returns. -->
        <publishMode>
          <kind>SYNCHRONOUS</kind>
        </publishMode>
        <!-- Data sharing off, as everywhere. -->
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
    </data_writer>

    <data_reader profile_name="state">
      <topic>
        <!-- KEEP_LAST 1: the newest configuration replaces an untaken older one. -->
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <!-- RELIABLE: as the writer. -->
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <!-- TRANSIENT_LOCAL: a late-joining reader asks the writer for the sample it keeps. -->
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <!-- Data sharing off, as everywhere. -->
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
    </data_reader>

    <!-- telemetry: robot/operator telemetry, netem statistics, events, loop timing == -->

    <data_writer profile_name="telemetry">
      <topic>
        <!-- KEEP_ALL: the recorder must keep every sample; none is overwritten. -->
        <historyQos>
          <kind>KEEP_ALL</kind>
        </historyQos>
        <!-- Generous bounds, as for streams. -->
        <resourceLimitsQos>
          <max_samples>160000</max_samples>
          <max_instances>32</max_instances>
          <max_samples_per_instance>5000</max_samples_per_instance>
          <allocated_samples>1000</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <!-- RELIABLE: every sample reaches the recorder; write() blocks at most 100 ms on a full history. -->
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time>
            <sec>0</sec>
            <nanosec>100000000</nanosec>
          </max_blocking_time>
        </reliability>
        <!-- VOLATILE: the recorder starts before the run; no history for late joiners. -->
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <!-- SYNCHRONOUS, not ASYNCHRONOUS: Fast DDS 2.9.1 sends an asynchronous writer's samples from a flow-controller thread, and that thread and the removal of one of the writer's readers (a peer leaving) take the same two locks in opposite orders (upstream PRs eProsima/Fast-DDS#3468 and #5432, after 2.9.1). Seen here with gdb: the netem serving four robots deadlocked when the first robot left. A reliable synchronous writer still sends its repairs from that thread, so this makes the deadlock rarer, not impossible. -->
        <publishMode>
          <kind>SYNCHRONOUS</kind>
        </publishMode>
        <!-- Data sharing OFF, as for the stream. -->
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
      <times>
        <!-- Heartbeat every 50 ms: losses repaired soon enough for a live recorder. -->
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>50000000</nanosec>
        </heartbeatPeriod>
      </times>
    </data_writer>

    <data_reader profile_name="telemetry">
      <topic>
        <!-- KEEP_ALL: as the writer. -->
        <historyQos>
          <kind>KEEP_ALL</kind>
        </historyQos>
        <!-- Generous bounds, as the writer. -->
        <resourceLimitsQos>
          <max_samples>160000</max_samples>
          <max_instances>32</max_instances>
          <max_samples_per_instance>5000</max_samples_per_instance>
          <allocated_samples>1000</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <!-- RELIABLE: as the writer. -->
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <!-- VOLATILE: as the writer. -->
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <!-- Data sharing OFF, as for the stream. -->
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
    </data_reader>
  </profiles>
</dds>

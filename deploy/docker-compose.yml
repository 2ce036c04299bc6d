# The paper scenario over the emulated network, one container per process:
#   docker-compose -f deploy/docker-compose.yml up --build     # results in out/compose/
#   docker-compose -f deploy/docker-compose.yml down           # SIGTERM: each process stops cleanly
# Offline (no registry, no NAT): deploy/build-image.sh, then `up --no-build`.
# deploy/docker-compose.two-robots.yml runs two robots, each with its operator, on one netem.
# Variables (all optional): DDMR_IMAGE (the image, default ddmr-remote:latest),
# DDMR_COMPOSE_OUT (the results folder, default out/compose), DDMR_DOMAIN_ID (default 0).
# Fast DDS in containers:
#  - each container has its own /dev/shm, so shared memory must not be used: the image sets
#    DDMR_DDS_PARTICIPANT=ddmr_udp_only (UDP only, data sharing off);
#  - discovery is multicast on the compose bridge network, which forwards it between the
#    containers (also with dockerd --iptables=false: the bridge forwards without NAT); where
#    multicast is not available, run fast-discovery-server and set
#    ROS_DISCOVERY_SERVER=<its address>:11811 for every process (tests/integration/test_hosts_netns.sh
#    runs exactly that in network namespaces).
#  - the containers share the host's CLOCK_MONOTONIC, the stamps' time base; across
#    hosts it must be synchronised (PTP/NTP): the netem reports the offset it sees.
# Each service mounts what it needs by itself (volumes, environment), so that an override
# file (docker-compose -f this -f override.yml) can give one service more, e.g. its own
# credentials read-only, without touching the others.
version: "3.8"

x-node: &node
  build:
    context: ..
    dockerfile: deploy/Dockerfile
    target: runtime
  image: ${DDMR_IMAGE:-ddmr-remote:latest}
  volumes:
    - ./scenarios:/scenarios:ro
    - ${DDMR_COMPOSE_OUT:-../out/compose}:/out
  environment:
    DDMR_DDS_PARTICIPANT: ddmr_udp_only
    DDMR_DOMAIN_ID: ${DDMR_DOMAIN_ID:-0}
  stop_signal: SIGTERM
  stop_grace_period: 15s
  # The real-time path (docs/realtime.md): SCHED_FIFO and locked memory need these
  # capabilities (they stand in for the rtprio and memlock limits, which an engine may not
  # be allowed to raise: runc then refuses to start the container). Where they are not
  # granted, each process says so in one line and runs on the normal scheduler, which a
  # loaded host delays by tens of milliseconds.
  cap_add: [SYS_NICE, IPC_LOCK]
  networks:
    - ddmr

services:
  netem:
    <<: *node
    command: [netem, --scenario, /scenarios/paper-network.yaml, --output, /out]
  operator:
    <<: *node
    depends_on: [netem]   # the netem first: it publishes the link configuration the others adopt
    command: [operator, --scenario, /scenarios/paper-network.yaml, --output, /out, --record-all]
  robot:
    <<: *node
    depends_on: [netem]
    command: [robot, --scenario, /scenarios/paper-network.yaml, --output, /out]

networks:
  ddmr:
    driver: bridge

# The paper scenario over the emulated network, one container per process:
#   docker-compose -f deploy/docker-compose.yml up --build     # results in out/compose/
#   docker-compose -f deploy/docker-compose.yml down           # SIGTERM: each process stops cleanly
# Fast DDS in containers:
#  - each container has its own /dev/shm, so shared memory must not be used: the image sets
#    DDMR_DDS_PARTICIPANT=ddmr_udp_only (UDP only, data sharing off);
#  - discovery is multicast on the compose bridge network, which forwards it between the
#    containers; where multicast is not available, run fast-discovery-server and set
#    ROS_DISCOVERY_SERVER=<its address>:11811 for every process (tests/integration/test_hosts_netns.sh
#    runs exactly that in network namespaces).
#  - the three containers share the host's CLOCK_MONOTONIC, the stamps' time base; across
#    hosts it must be synchronised (PTP/NTP): the netem reports the offset it sees.
version: "3.8"

x-node: &node
  build:
    context: ..
    dockerfile: deploy/Dockerfile
  image: ddmr-remote:latest
  volumes:
    - ./scenarios:/scenarios:ro
    - ../out/compose:/out
  environment:
    DDMR_DDS_PARTICIPANT: ddmr_udp_only
    DDMR_DOMAIN_ID: "0"
  stop_signal: SIGTERM
  stop_grace_period: 15s
  networks:
    - ddmr

services:
  netem:
    <<: *node
    command: [netem, --scenario, /scenarios/paper-network.yaml, --output, /out]
  operator:
    <<: *node
    command: [operator, --scenario, /scenarios/paper-network.yaml, --output, /out, --record-all]
  robot:
    <<: *node
    command: [robot, --scenario, /scenarios/paper-network.yaml, --output, /out]

networks:
  ddmr:
    driver: bridge

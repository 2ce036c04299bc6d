# Two robots on one emulated network: one netem serves both (--serve), and each robot has
# its own operator (deploy/scenarios/two-robots/robot{1,2}.yaml: robot_id 1 and 2, their own
# tau, links and seed). Results in out/compose-two-robots/robot{1,2}/.
# In lockstep: five processes in real time need more than a loaded 2-core machine (here a
# robot stopped for overdue commands at 0.8 s); in lockstep each robot's run equals
# ddmr-sim's for its scenario exactly, however slow the machine. For real time on a bigger
# machine, add `--clock, realtime` to every command.
#   docker-compose -f deploy/docker-compose.two-robots.yml up --build
#   docker-compose -f deploy/docker-compose.two-robots.yml down
# The image, variables and Fast DDS notes are those of docker-compose.yml; the scenarios'
# output folders are relative, so every process runs in /out (working_dir).
version: "3.8"

x-node: &node
  build:
    context: ..
    dockerfile: deploy/Dockerfile
    target: runtime
  image: ${DDMR_IMAGE:-ddmr-remote:latest}
  volumes:
    - ./scenarios/two-robots:/scenarios:ro
    - ${DDMR_COMPOSE_OUT:-../out/compose-two-robots}:/out
  working_dir: /out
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
    command: [netem, --scenario, /scenarios/robot1.yaml, --serve, /scenarios/robot2.yaml]
  operator1:
    <<: *node
    depends_on: [netem]
    command: [operator, --scenario, /scenarios/robot1.yaml, --record-all]
  robot1:
    <<: *node
    depends_on: [netem]
    command: [robot, --scenario, /scenarios/robot1.yaml]
  operator2:
    <<: *node
    depends_on: [netem]
    command: [operator, --scenario, /scenarios/robot2.yaml, --record-all]
  robot2:
    <<: *node
    depends_on: [netem]
    command: [robot, --scenario, /scenarios/robot2.yaml]

networks:
  ddmr:
    driver: bridge

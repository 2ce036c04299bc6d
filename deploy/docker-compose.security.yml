# DDS-Security for the compose demo (an override of docker-compose.yml): each container
# mounts only its own credentials folder, read-only, and its process finds it through
# DDMR_SECURITY. Every participant authenticates; each may write and read only what its
# grant says; traffic is protected at DDMR_SECURITY_LEVEL (default encrypt).
#   deploy/security/make-credentials.sh                  # -> deploy/security/credentials/
#   docker-compose -f deploy/docker-compose.yml -f deploy/docker-compose.security.yml up
# Variables (optional): DDMR_CREDENTIALS (the folder make-credentials.sh wrote; relative
# paths are relative to deploy/, default ./security/credentials), DDMR_SECURITY_LEVEL
# (auth | sign | encrypt).
version: "3.8"

services:
  netem:
    volumes:
      - ${DDMR_CREDENTIALS:-./security/credentials}/netem:/security:ro
    environment:
      DDMR_SECURITY: /security
      DDMR_SECURITY_LEVEL: ${DDMR_SECURITY_LEVEL:-encrypt}
  operator:
    volumes:
      - ${DDMR_CREDENTIALS:-./security/credentials}/operator-1:/security:ro
    environment:
      DDMR_SECURITY: /security
      DDMR_SECURITY_LEVEL: ${DDMR_SECURITY_LEVEL:-encrypt}
  robot:
    volumes:
      - ${DDMR_CREDENTIALS:-./security/credentials}/robot-1:/security:ro
    environment:
      DDMR_SECURITY: /security
      DDMR_SECURITY_LEVEL: ${DDMR_SECURITY_LEVEL:-encrypt}

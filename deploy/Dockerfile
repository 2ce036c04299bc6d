# ddmr-remote in a container: Debian 12, the same install and build scripts as the README.
# One image for the three processes; the compose file picks the process by its command:
#   docker build -f deploy/Dockerfile -t ddmr-remote .
#   docker run --rm ddmr-remote robot --help
FROM debian:12
WORKDIR /ddmr
COPY . /ddmr
RUN rm -rf build out && deploy/build.sh --runtime
# Containers do not share /dev/shm: every participant uses UDP only, without data sharing.
ENV DDMR_DDS_PARTICIPANT=ddmr_udp_only
ENTRYPOINT ["deploy/container-entry.sh"]
CMD ["--help"]

# ddmr-remote in a container: Debian 12, two stages.
#  builder  the compilers and -dev packages (deploy/install-deps.sh --build); builds the four
#           executables only (no tests, no benchmarks)
#  runtime  Debian 12 with the shared libraries (deploy/install-deps.sh --runtime), the
#           executables, the entry point and the DDS profiles: the image the compose files run
# One image for the processes; the compose file picks the process by its command:
#   docker build -f deploy/Dockerfile --target runtime -t ddmr-remote .
#   docker run --rm ddmr-remote robot --help
# Offline (no registry, no NAT): deploy/build-image.sh. Plots are made on the host from the
# results the compose run writes (tools/plot_*.py), so the image holds no Python.
# Paths as in the repository (/ddmr/deploy, /ddmr/build/...): the entry point and the
# profiles' default path are the ones the tests use.

FROM debian:12 AS builder
WORKDIR /ddmr
# The packages first, in a layer of their own: editing the sources does not reinstall them.
COPY deploy/install-deps.sh deploy/
RUN deploy/install-deps.sh --build && rm -rf /var/lib/apt/lists/*
# Only what the executables are built from: editing tests, docs or compose files keeps the
# compiled layer.
COPY CMakeLists.txt ./
COPY common common
COPY idl idl
COPY robot robot
COPY netem netem
COPY operator operator
COPY tools tools
COPY bench bench
COPY deploy/dds deploy/dds
COPY deploy/container-entry.sh deploy/
RUN cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=OFF \
 && cmake --build build -j"$(nproc)" --target ddmr-robot ddmr-netem ddmr-operator ddmr-sim \
 && for exe in robot/ddmr-robot netem/ddmr-netem operator/ddmr-operator tools/sim/ddmr-sim; do \
      install -D -s "build/$exe" "/stage/ddmr/build/$exe"; done \
 && install -D deploy/container-entry.sh /stage/ddmr/deploy/container-entry.sh \
 && install -D -m 644 deploy/dds/profiles.xml /stage/ddmr/deploy/dds/profiles.xml

FROM debian:12 AS runtime
COPY deploy/install-deps.sh /tmp/
RUN /tmp/install-deps.sh --runtime && rm -rf /var/lib/apt/lists/* /tmp/install-deps.sh
COPY --from=builder /stage/ /
# A library missing from install-deps.sh --runtime fails the build here, not a container later.
RUN if ldd /ddmr/build/*/ddmr-* /ddmr/build/tools/sim/ddmr-sim | grep 'not found'; then \
      echo "the runtime stage lacks these libraries: add their packages to install-deps.sh --runtime" >&2; exit 1; fi
WORKDIR /ddmr
# Containers do not share /dev/shm: every participant uses UDP only, without data sharing.
ENV DDMR_DDS_PARTICIPANT=ddmr_udp_only
ENTRYPOINT ["/ddmr/deploy/container-entry.sh"]
CMD ["--help"]

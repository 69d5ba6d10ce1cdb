# camrl in a container, in two stages. The build stage is Debian 12 with the packages
# building bin/camrl needs (deploy/setup.sh, CAMRL_BINARY_ONLY=1: no tests, no Python
# module) and a portable Release build (no -march=native: the image may run on another CPU;
# the hot kernels pick their instruction set at start-up). The image trains and evaluates;
# it reads and writes no video files (CAMRL_VIDEO=0: OpenCV's videoio and FFmpeg would
# weigh about 280 MB), so `camrl render --video` and `camrl control` need a native build.
# The runtime stage is Debian 12 with only the binary, the Debian packages that hold the
# shared libraries it loads (no compiler, no -dev packages), the experiment configs and the
# Cyclone DDS files, run as a non-root user. Build from the repository root:
#   docker build -f deploy/docker/Dockerfile -t camrl:latest .
# or let deploy/docker/docker-compose.yml build it. The entry point is the one binary:
#   docker run --rm camrl:latest --help
# Plain Dockerfile syntax, so the classic builder (docker-compose 1.29, a docker CLI
# without buildx) and BuildKit build it alike.
FROM debian:12 AS build
ENV DEBIAN_FRONTEND=noninteractive
# The packages first, in a layer of their own: a change to the sources rebuilds from here on.
COPY deploy/setup.sh /opt/camrl/deploy/setup.sh
RUN CAMRL_BINARY_ONLY=1 CAMRL_PACKAGES_ONLY=1 /opt/camrl/deploy/setup.sh
COPY . /opt/camrl
WORKDIR /opt/camrl
RUN CAMRL_PORTABLE=1 CAMRL_BINARY_ONLY=1 CAMRL_VIDEO=0 deploy/setup.sh \
 && deploy/docker/runtime_packages.sh build/bin/camrl > runtime-packages.txt

FROM debian:12
ENV DEBIAN_FRONTEND=noninteractive
# Files of the runtime packages that bin/camrl never reads stay out of the image (dpkg's
# path-exclude): documentation, manual pages and translations (the copyright files stay);
# Mesa's DRI drivers and the LLVM and Z3 they load, which only an OpenGL context would
# open (OpenCV's core library links libGLX, camrl draws nothing with OpenGL). The last
# RUN checks that every library the binary needs is still there.
COPY --from=build /opt/camrl/runtime-packages.txt /opt/camrl/runtime-packages.txt
RUN printf '%s\n' 'path-exclude=/usr/share/doc/*' 'path-include=/usr/share/doc/*/copyright' \
      'path-exclude=/usr/share/man/*' 'path-exclude=/usr/share/info/*' 'path-exclude=/usr/share/locale/*' \
      'path-exclude=/usr/lib/x86_64-linux-gnu/dri/*' 'path-exclude=/usr/lib/x86_64-linux-gnu/libLLVM-15.so*' \
      'path-exclude=/usr/lib/x86_64-linux-gnu/libz3.so*' \
      > /etc/dpkg/dpkg.cfg.d/camrl-slim \
 && apt-get update -qq \
 && xargs -a /opt/camrl/runtime-packages.txt apt-get install -y -qq --no-install-recommends >/dev/null \
 && apt-get clean && rm -rf /var/lib/apt/lists/* \
 && useradd --create-home --uid 10001 --shell /usr/sbin/nologin camrl \
 && mkdir -p /runs /data /var/lib/camrl \
 && chown camrl:camrl /runs /var/lib/camrl
COPY --from=build /opt/camrl/build/bin/camrl /opt/camrl/build/bin/camrl
COPY deploy/configs /opt/camrl/deploy/configs
COPY deploy/cyclonedds.xml deploy/cyclonedds-hosts.xml /opt/camrl/deploy/
RUN ! ldd /opt/camrl/build/bin/camrl | grep 'not found' && /opt/camrl/build/bin/camrl --version

# DDS across containers: unicast peers, multicast off (docker-compose.yml sets the peers).
ENV CYCLONEDDS_URI=file:///opt/camrl/deploy/cyclonedds-hosts.xml \
    CAMRL_DDS_IFACE=eth0
USER camrl
WORKDIR /runs
ENTRYPOINT ["/opt/camrl/build/bin/camrl"]
CMD ["--help"]

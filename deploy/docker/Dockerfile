# camrl in a container: Debian 12 with every package deploy/setup.sh installs, a portable
# Release build (no -march=native: the image may run on another CPU), run as a non-root
# user. Build from the repository root:
#   docker build -f deploy/docker/Dockerfile -t camrl:latest .
# or let deploy/docker/docker-compose.yml build it. The entry point is the one binary:
#   docker run --rm camrl:latest --help
FROM debian:12

ENV DEBIAN_FRONTEND=noninteractive
COPY . /opt/camrl
WORKDIR /opt/camrl
# setup.sh installs the PACKAGES list (as root, here at build time) and builds into build/.
RUN CAMRL_PORTABLE=1 deploy/setup.sh \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --create-home --uid 10001 --shell /usr/sbin/nologin camrl \
 && mkdir -p /runs /data \
 && chown camrl:camrl /runs

# DDS across containers: unicast peers, multicast off (docker-compose.yml sets the peers).
ENV CYCLONEDDS_URI=file:///opt/camrl/deploy/cyclonedds-hosts.xml \
    CAMRL_DDS_IFACE=eth0
USER camrl
WORKDIR /runs
ENTRYPOINT ["/opt/camrl/build/bin/camrl"]
CMD ["--help"]

# camrl across containers: replay, learner and N actors, DDS on unicast peers (no broker).
#
#   cd deploy/docker
#   CAMRL_CONFIG=../configs/dcs_hint.pbtxt CAMRL_DATA=/path/to/hpid docker-compose up --build
#
# (`docker compose` with Compose v2.) Written to the keys Debian 12's docker-compose 1.29 and
# Compose v2 both accept (docs/DEPLOY.md lists them); deploy/docker/test.sh runs it.
#
# Variables (shell or .env beside this file): CAMRL_CONFIG (experiment config, default
# ../configs/default.pbtxt), CAMRL_DATA (HPID-layout directory, mounted read-only; the
# synthetic set: `camrl dataset synth --out DIR`), CAMRL_DOMAIN (DDS domain id, default 0),
# CAMRL_EXPERIMENT (experiment name = DDS partition = run directory name, default camrl),
# CAMRL_RECORD_EVERY (seconds between the monitor's rows of services.csv, default 10).
#
# Placement (docs/DEPLOY.md): replay and learner belong on ONE host, because the sample path
# between them carries 32 x 2 frames per learner update; both carry the same placement
# constraint (node.labels.camrl.learner), and so does the monitor, which writes into the
# learner's run directory on the runs volume; the actors carry none. Actors only exchange
# chunks (11 frames each) and weights and may sit on any host: to add one, copy actor-2,
# give it the next --id, the next address and raise every --actors. Every container lists
# every address as a DDS peer (CAMRL_DDS_PEERS_*, one <Peer> slot each in
# ../cyclonedds-hosts.xml), because multicast is off.
#
# This file is written in the YAML subset tests/compose_yaml.h reads (no anchors), and
# tests/compose_test.cc runs every command and health check below outside containers.
# It has no top-level `name:`, which Debian 12's docker-compose 1.29 refuses; the project
# name comes from COMPOSE_PROJECT_NAME in .env beside it, which 1.29 and Compose v2 both read.
#
# Chunk accounting: the replay (--accounting) and each actor (--ledger) keep their counts in
# /var/lib/camrl inside their own container, which survives a restart of that container;
# gathered into one directory, `camrl accounting --dir DIR --actors N` says where every
# chunk went, as `camrl run` does at its end.

networks:
  camrl:
    driver: bridge
    ipam:
      config:
        - subnet: 172.28.0.0/24

volumes:
  runs:

services:
  replay:
    image: camrl:latest
    build:
      context: ../..
      dockerfile: deploy/docker/Dockerfile
    command: ["replay", "--config", "/etc/camrl/experiment.pbtxt", "--domain", "${CAMRL_DOMAIN:-0}", "--experiment", "${CAMRL_EXPERIMENT:-camrl}", "--accounting", "/var/lib/camrl/replay.json"]
    environment:
      CYCLONEDDS_URI: "file:///etc/camrl/cyclonedds.xml"
      CAMRL_DDS_IFACE: "eth0"
      CAMRL_DDS_PEERS_1: "172.28.0.10"
      CAMRL_DDS_PEERS_2: "172.28.0.11"
      CAMRL_DDS_PEERS_3: "172.28.0.21"
      CAMRL_DDS_PEERS_4: "172.28.0.22"
      CAMRL_DDS_PEERS_5: "172.28.0.12"
    networks:
      camrl:
        ipv4_address: 172.28.0.10
    volumes:
      - "${CAMRL_CONFIG:-../configs/default.pbtxt}:/etc/camrl/experiment.pbtxt:ro"
      - "../cyclonedds-hosts.xml:/etc/camrl/cyclonedds.xml:ro"
    healthcheck:
      test: ["CMD", "/opt/camrl/build/bin/camrl", "bench", "probe", "--domain", "${CAMRL_DOMAIN:-0}", "--experiment", "${CAMRL_EXPERIMENT:-camrl}", "--role", "replay", "--id", "0", "--within", "15"]
      interval: 30s
      timeout: 25s
      retries: 3
      start_period: 20s
    restart: on-failure
    deploy:
      placement:
        constraints: ["node.labels.camrl.learner == true"]

  learner:
    image: camrl:latest
    command: ["learner", "--config", "/etc/camrl/experiment.pbtxt", "--domain", "${CAMRL_DOMAIN:-0}", "--experiment", "${CAMRL_EXPERIMENT:-camrl}", "--data", "/data", "--run-dir", "/runs/${CAMRL_EXPERIMENT:-camrl}"]
    environment:
      CYCLONEDDS_URI: "file:///etc/camrl/cyclonedds.xml"
      CAMRL_DDS_IFACE: "eth0"
      CAMRL_DDS_PEERS_1: "172.28.0.10"
      CAMRL_DDS_PEERS_2: "172.28.0.11"
      CAMRL_DDS_PEERS_3: "172.28.0.21"
      CAMRL_DDS_PEERS_4: "172.28.0.22"
      CAMRL_DDS_PEERS_5: "172.28.0.12"
    networks:
      camrl:
        ipv4_address: 172.28.0.11
    volumes:
      - "${CAMRL_CONFIG:-../configs/default.pbtxt}:/etc/camrl/experiment.pbtxt:ro"
      - "../cyclonedds-hosts.xml:/etc/camrl/cyclonedds.xml:ro"
      - "${CAMRL_DATA:-../../data}:/data:ro"
      - "runs:/runs"
    depends_on: ["replay"]
    healthcheck:
      test: ["CMD", "/opt/camrl/build/bin/camrl", "bench", "probe", "--domain", "${CAMRL_DOMAIN:-0}", "--experiment", "${CAMRL_EXPERIMENT:-camrl}", "--role", "learner", "--id", "0", "--within", "15"]
      interval: 30s
      timeout: 25s
      retries: 3
      start_period: 60s
    restart: on-failure
    deploy:
      placement:
        constraints: ["node.labels.camrl.learner == true"]

  # The record `camrl run` keeps in its run directory, for this deployment: every service's
  # stats every CAMRL_RECORD_EVERY seconds (default 10) into /runs/<experiment>/services.csv
  # and TensorBoard scalars in services/ (`camrl plot RUN_DIR --services` draws them). It
  # writes into the learner's run directory on the runs volume, so it goes where the learner
  # goes. A plain view of the run every minute is its log; it exits 0 once the learner has
  # stopped the experiment, or when every process has been silent for two minutes.
  monitor:
    image: camrl:latest
    command: ["monitor", "--domain", "${CAMRL_DOMAIN:-0}", "--experiment", "${CAMRL_EXPERIMENT:-camrl}", "--record", "/runs/${CAMRL_EXPERIMENT:-camrl}", "--record-every", "${CAMRL_RECORD_EVERY:-10}", "--plain", "--refresh", "60", "--exit-when-done", "--stale-after", "120"]
    environment:
      CYCLONEDDS_URI: "file:///etc/camrl/cyclonedds.xml"
      CAMRL_DDS_IFACE: "eth0"
      CAMRL_DDS_PEERS_1: "172.28.0.10"
      CAMRL_DDS_PEERS_2: "172.28.0.11"
      CAMRL_DDS_PEERS_3: "172.28.0.21"
      CAMRL_DDS_PEERS_4: "172.28.0.22"
      CAMRL_DDS_PEERS_5: "172.28.0.12"
    networks:
      camrl:
        ipv4_address: 172.28.0.12
    volumes:
      - "../cyclonedds-hosts.xml:/etc/camrl/cyclonedds.xml:ro"
      - "runs:/runs"
    depends_on: ["replay"]
    healthcheck:
      test: ["CMD", "/opt/camrl/build/bin/camrl", "monitor", "--once", "--json", "--domain", "${CAMRL_DOMAIN:-0}", "--experiment", "${CAMRL_EXPERIMENT:-camrl}", "--timeout", "15"]
      interval: 30s
      timeout: 25s
      retries: 3
      start_period: 60s
    restart: on-failure
    deploy:
      placement:
        constraints: ["node.labels.camrl.learner == true"]

  actor-1:
    image: camrl:latest
    command: ["actor", "--config", "/etc/camrl/experiment.pbtxt", "--domain", "${CAMRL_DOMAIN:-0}", "--experiment", "${CAMRL_EXPERIMENT:-camrl}", "--id", "0", "--actors", "2", "--data", "/data", "--ledger", "/var/lib/camrl/actor-0.ledger"]
    environment:
      CYCLONEDDS_URI: "file:///etc/camrl/cyclonedds.xml"
      CAMRL_DDS_IFACE: "eth0"
      CAMRL_DDS_PEERS_1: "172.28.0.10"
      CAMRL_DDS_PEERS_2: "172.28.0.11"
      CAMRL_DDS_PEERS_3: "172.28.0.21"
      CAMRL_DDS_PEERS_4: "172.28.0.22"
      CAMRL_DDS_PEERS_5: "172.28.0.12"
    networks:
      camrl:
        ipv4_address: 172.28.0.21
    volumes:
      - "${CAMRL_CONFIG:-../configs/default.pbtxt}:/etc/camrl/experiment.pbtxt:ro"
      - "../cyclonedds-hosts.xml:/etc/camrl/cyclonedds.xml:ro"
      - "${CAMRL_DATA:-../../data}:/data:ro"
    depends_on: ["replay"]
    healthcheck:
      test: ["CMD", "/opt/camrl/build/bin/camrl", "bench", "probe", "--domain", "${CAMRL_DOMAIN:-0}", "--experiment", "${CAMRL_EXPERIMENT:-camrl}", "--role", "actor", "--id", "0", "--within", "15"]
      interval: 30s
      timeout: 25s
      retries: 3
      start_period: 60s
    restart: on-failure

  actor-2:
    image: camrl:latest
    command: ["actor", "--config", "/etc/camrl/experiment.pbtxt", "--domain", "${CAMRL_DOMAIN:-0}", "--experiment", "${CAMRL_EXPERIMENT:-camrl}", "--id", "1", "--actors", "2", "--data", "/data", "--ledger", "/var/lib/camrl/actor-1.ledger"]
    environment:
      CYCLONEDDS_URI: "file:///etc/camrl/cyclonedds.xml"
      CAMRL_DDS_IFACE: "eth0"
      CAMRL_DDS_PEERS_1: "172.28.0.10"
      CAMRL_DDS_PEERS_2: "172.28.0.11"
      CAMRL_DDS_PEERS_3: "172.28.0.21"
      CAMRL_DDS_PEERS_4: "172.28.0.22"
      CAMRL_DDS_PEERS_5: "172.28.0.12"
    networks:
      camrl:
        ipv4_address: 172.28.0.22
    volumes:
      - "${CAMRL_CONFIG:-../configs/default.pbtxt}:/etc/camrl/experiment.pbtxt:ro"
      - "../cyclonedds-hosts.xml:/etc/camrl/cyclonedds.xml:ro"
      - "${CAMRL_DATA:-../../data}:/data:ro"
    depends_on: ["replay"]
    healthcheck:
      test: ["CMD", "/opt/camrl/build/bin/camrl", "bench", "probe", "--domain", "${CAMRL_DOMAIN:-0}", "--experiment", "${CAMRL_EXPERIMENT:-camrl}", "--role", "actor", "--id", "1", "--within", "15"]
      interval: 30s
      timeout: 25s
      retries: 3
      start_period: 60s
    restart: on-failure

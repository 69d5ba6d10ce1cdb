#!/usr/bin/env bash
# The container deployment end to end: makes the debian:12 base image when it is absent
# (base_image.sh), builds camrl:latest through the compose file, and runs the compose stack
# (replay, learner, monitor, two actors) twice on deploy/configs/smoke.pbtxt:
#   1. to the end: the learner printed the evaluation table, the chunk accounting has
#      nothing unaccounted, the monitor wrote services.csv with rows of every service, and
#      every container exited with code 0 without a restart;
#   2. the same with one actor's process killed with SIGKILL mid-run: the restart policy
#      brings its container back, the actor publishes again, and the run still ends with
#      nothing unaccounted and every container at exit code 0.
# Prints how long each step took. Exit 77 (skipped) when no Docker daemon answers.
#   deploy/docker/test.sh              build the image, then both passes
#   deploy/docker/test.sh --no-build   both passes on the image camrl:latest as it is
# DOCKER (default docker) and COMPOSE (default docker-compose, else `docker compose`) name
# the clients. The stack runs as compose project camrl-test on the compose file's own
# network (172.28.0.0/24), so a running `camrl` project there makes it fail; everything it
# made (containers, network, volume, files) is removed at exit. Runs as root.
set -euo pipefail
build=1
case "${1:-}" in
  "") ;;
  --no-build) build=0 ;;
  -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
  *) echo "docker/test.sh: unknown argument '$1' (--no-build, --help)" >&2; exit 2 ;;
esac
cd "$(dirname "$0")"
here=$PWD
root=$(cd ../.. && pwd)

DOCKER=${DOCKER:-docker}
if ! $DOCKER info >/dev/null 2>&1; then
  echo "docker/test.sh: no Docker daemon answers ($DOCKER info): skipped"
  exit 77
fi
if [[ -n "${COMPOSE:-}" ]]; then
  read -r -a compose <<<"$COMPOSE"
elif command -v docker-compose >/dev/null; then
  compose=(docker-compose)
elif $DOCKER compose version >/dev/null 2>&1; then
  compose=("$DOCKER" compose)
else
  echo "docker/test.sh: neither docker-compose nor '$DOCKER compose' found" >&2
  exit 1
fi

if [[ $(id -u) -ne 0 ]]; then
  # The container's process runs as uid 10001; only root may SIGKILL it from the host.
  echo "docker/test.sh: run as root (pass 2 kills an actor's process from the host)" >&2
  exit 1
fi

export COMPOSE_PROJECT_NAME=camrl-test
export CAMRL_DOMAIN=228 CAMRL_EXPERIMENT=smoke CAMRL_RECORD_EVERY=5
export CAMRL_CONFIG=$root/deploy/configs/smoke.pbtxt
updates=$(sed -n 's/^ *total_updates: *\([0-9]*\).*/\1/p' "$CAMRL_CONFIG")
kill_at=$((updates / 3))
tmp=$(mktemp -d /tmp/camrl-docker-test.XXXXXX)
export CAMRL_DATA=$tmp/data
dc() { "${compose[@]}" -f "$here/docker-compose.yml" "$@"; }
cleanup() {
  dc down -v --remove-orphans >/dev/null 2>&1 || true
  rm -rf "$tmp"
}
trap cleanup EXIT

t0=$SECONDS
step_start=$SECONDS
step() {  # step NAME: ends the previous step's timing
  echo "docker/test.sh: [$(printf '%4ds' $((SECONDS - step_start)))] $*"
  step_start=$SECONDS
}
fail() {
  echo "docker/test.sh: FAILED: $*" >&2
  # The logs go with the stack at exit: their ends here.
  dc logs --no-color --tail 15 >&2 2>&1 || true
  echo "docker/test.sh: FAILED: $*" >&2
  exit 1
}

services=(replay learner monitor actor-1 actor-2)
# The container of a service, running or not (`ps -q` differs there between 1.29 and v2).
cid() {
  $DOCKER ps -aq --filter "label=com.docker.compose.project=$COMPOSE_PROJECT_NAME" \
    --filter "label=com.docker.compose.service=$1" | head -1
}
state() { $DOCKER inspect -f '{{.State.Status}} {{.State.ExitCode}} {{.RestartCount}}' "$(cid "$1")"; }

# Waits until every service's container has exited and stays exited (a restart policy may
# bring one back), at most $1 seconds.
wait_all_exited() {
  local deadline=$((SECONDS + $1)) s running
  while ((SECONDS < deadline)); do
    running=0
    for s in "${services[@]}"; do
      [[ $(state "$s") == exited* ]] || running=1
    done
    if ((running == 0)); then
      sleep 3  # a restart in flight would show now
      running=0
      for s in "${services[@]}"; do
        [[ $(state "$s") == exited* ]] || running=1
      done
      ((running == 0)) && return 0
    fi
    sleep 2
  done
  for s in "${services[@]}"; do echo "  $s: $(state "$s")" >&2; done
  fail "the stack did not end within $1 s"
}

# The checks of a finished run. $1: pass name; $2: the actor service that was killed, or "".
check_run() {
  local pass=$1 killed=$2 s st out
  for s in "${services[@]}"; do
    st=$(state "$s")
    read -r _ code restarts <<<"$st"
    [[ $code == 0 ]] || fail "$pass: $s exited with code $code"
    if [[ $s == "$killed" ]]; then
      ((restarts >= 1)) || fail "$pass: $s was killed but never restarted"
    else
      ((restarts == 0)) || fail "$pass: $s restarted $restarts time(s)"
    fi
  done
  # The evaluation table: the learner prints it when it has finished its updates.
  out=$(dc logs --no-color learner 2>&1)
  grep -q '| Stay |' <<<"$out" || fail "$pass: the learner printed no evaluation table"
  grep -q "learner: finished $updates updates" <<<"$out" || fail "$pass: the learner did not finish its $updates updates"
  # The chunk accounting, from the replay's and the actors' files in their containers.
  mkdir -p "$tmp/$pass/accounting"
  $DOCKER cp "$(cid replay):/var/lib/camrl/replay.json" "$tmp/$pass/accounting/"
  $DOCKER cp "$(cid actor-1):/var/lib/camrl/actor-0.ledger" "$tmp/$pass/accounting/"
  $DOCKER cp "$(cid actor-2):/var/lib/camrl/actor-1.ledger" "$tmp/$pass/accounting/"
  chmod -R a+rX "$tmp/$pass"
  out=$($DOCKER run --rm -v "$tmp/$pass/accounting:/acc:ro" camrl:latest accounting --dir /acc --actors 2) \
    || fail "$pass: camrl accounting failed: $out"
  echo "$out" | sed 's/^/  /'
  grep -q '; unaccounted 0 ' <<<"$out" || fail "$pass: chunks unaccounted for"
  if [[ -n "$killed" ]]; then
    grep -q '^  actor 0: 2 incarnation(s)' <<<"$out" \
      || fail "$pass: actor 0 did not publish again after its restart"
  fi
  # The monitor's record of every service, on the runs volume.
  $DOCKER cp "$(cid monitor):/runs/smoke/services.csv" "$tmp/$pass/services.csv" \
    || fail "$pass: the monitor wrote no services.csv"
  for s in ',replay,0,' ',learner,0,' ',actor,0,' ',actor,1,'; do
    grep -q -- "$s" "$tmp/$pass/services.csv" || fail "$pass: services.csv has no row of '${s//,/ }'"
  done
  echo "  services.csv: $(($(wc -l <"$tmp/$pass/services.csv") - 1)) rows"
}

# Waits until the learner's progress line has passed update $1, at most $2 seconds.
wait_learner_update() {
  local want=$1 deadline=$((SECONDS + $2)) n
  while ((SECONDS < deadline)); do
    n=$(dc logs --no-color learner 2>&1 | grep -oE 'learner: update [0-9]+/' | tail -1 | grep -oE '[0-9]+' || true)
    [[ -n "$n" ]] && ((n >= want)) && return 0
    sleep 2
  done
  fail "the learner did not reach update $want within $2 s"
}

step "start ($(${compose[@]} version --short 2>/dev/null || echo compose), $($DOCKER version -f '{{.Server.Version}}' 2>/dev/null || echo daemon))"
if ((build)); then
  "$here/base_image.sh"
  step "base image debian:12"
  dc build replay
  step "image camrl:latest built"
fi
echo "  $($DOCKER images camrl:latest --format '{{.Repository}}:{{.Tag}} {{.Size}}')"
# The image is built without video files (the Dockerfile says why); its binary says so.
version=$($DOCKER run --rm camrl:latest --version 2>&1) || fail "camrl --version: $version"
[[ $version == *"video files: no"* ]] || fail "the image's camrl has video files: $version"
echo "  $version"

mkdir -p "$CAMRL_DATA"
out=$($DOCKER run --rm -u "$(id -u):$(id -g)" -v "$CAMRL_DATA:/data" camrl:latest \
  dataset synth --out /data --persons 5 --seed 1 2>&1) || fail "camrl dataset synth: $out"
chmod -R a+rX "$CAMRL_DATA"
step "synthetic data (5 persons)"

dc down -v --remove-orphans >/dev/null 2>&1 || true
dc up -d
wait_all_exited 1200
step "pass 1: the stack ran smoke.pbtxt to the end"
check_run pass1 ""
step "pass 1 checked"

dc down -v --remove-orphans >/dev/null
dc up -d
wait_learner_update "$kill_at" 900
# SIGKILL to the actor's process from outside, as a crash or the OOM killer would. Not
# `docker kill -s KILL`: the daemon counts that as a stop by hand and leaves the container
# down whatever its restart policy (docs/DEPLOY.md).
pid=$($DOCKER inspect -f '{{.State.Pid}}' "$(cid actor-1)")
[[ "$pid" -gt 0 ]] || fail "actor-1 is not running at update $kill_at"
kill -KILL "$pid"
step "pass 2: actor-1 (pid $pid) killed with SIGKILL past learner update $kill_at of $updates"
deadline=$((SECONDS + 120))
until read -r st _ restarts <<<"$(state actor-1)"; [[ $st == running && $restarts -ge 1 ]]; do
  ((SECONDS < deadline)) || fail "actor-1 was not restarted within 120 s: $(state actor-1)"
  sleep 1
done
step "pass 2: actor-1 restarted by its restart policy"
wait_all_exited 1200
step "pass 2: the stack ran to the end"
check_run pass2 actor-1
step "pass 2 checked"
dc down -v --remove-orphans >/dev/null
step "cleaned up"
echo "docker/test.sh: OK in $((SECONDS - t0)) s"

#!/usr/bin/env bash
# The README's main job: install what is missing and build (deploy/setup.sh), then a local
# deployment of camrl on its built-in synthetic data with the short default config:
# replay + learner + actor processes over DDS on this machine, live progress on one line,
# and at the end the Table-4-style evaluation (Stay vs DDQN hint, train persons 1-10,
# test persons 11-15 of a 15-person synthetic set).
#
#   deploy/run.sh                  the main job (runs/default)
#   deploy/run.sh --actors 2       extra arguments go to `camrl run`
#   CAMRL_BUILD_DIR=dir deploy/run.sh
#
# A previous runs/default is moved to runs/default.prev (its generated data is reused), so
# every invocation trains from scratch instead of resuming a finished run.
set -euo pipefail
cd "$(dirname "$0")/.."

t0=$(date +%s)
deploy/setup.sh
t1=$(date +%s)
BUILD_DIR=${CAMRL_BUILD_DIR:-build}

RUN_DIR=runs/default
if [[ -d "$RUN_DIR" ]]; then
  rm -rf "$RUN_DIR.prev"
  mv "$RUN_DIR" "$RUN_DIR.prev"
  if [[ -d "$RUN_DIR.prev/data" ]]; then
    mkdir -p "$RUN_DIR"
    mv "$RUN_DIR.prev/data" "$RUN_DIR/data"
  fi
fi

# Lock-step needs one actor: with --actors the job runs default.pbtxt, the same run without
# taking turns.
CONFIG=deploy/configs/main.pbtxt
for a in "$@"; do [[ "$a" == --actors* ]] && CONFIG=deploy/configs/default.pbtxt; done
"$BUILD_DIR/bin/camrl" run --config "$CONFIG" --run-dir "$RUN_DIR" "$@"
t2=$(date +%s)
echo "run.sh: setup+build $((t1 - t0)) s, run $((t2 - t1)) s, total $((t2 - t0)) s; results in $RUN_DIR/"

# The main job runs in lock-step, so its table is a function of the config, the build and
# the machine: compare it with the table a correct install printed (main.expected.md says
# where), so a newcomer can tell a broken install from a different machine.
# Only the first table of eval.md is compared: the per-person and per-pose tables below it
# break the same figures down.
EXPECTED=deploy/configs/main.expected.md
first_table() { awk '/^\|/ { in_table = 1; print; next } in_table { exit }' "$1"; }
if [[ $# -eq 0 && -f "$RUN_DIR/eval.md" && -f "$EXPECTED" ]]; then
  if diff <(grep '^|' "$EXPECTED") <(first_table "$RUN_DIR/eval.md") >/dev/null; then
    echo "run.sh: the table matches the one in $EXPECTED, to every digit."
  else
    echo "run.sh: the table differs from the one in $EXPECTED, which a correct install printed:"
    grep '^|' "$EXPECTED"
    sed -n '/^What to expect/,$p' "$EXPECTED"
  fi
fi

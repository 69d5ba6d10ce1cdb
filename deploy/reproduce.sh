#!/usr/bin/env bash
# Reproduce the paper's tables through the real system (replay, learner, actors over DDS):
#   deploy/reproduce.sh TARGET --data DIR [camrl reproduce options]
# TARGET: table2 | table3 | table4 | table5 | table6 | all. Resumable: re-running the same
# command skips finished experiments and resumes unfinished ones from their checkpoints.
# Writes results/TARGET.md (paper beside camrl, per split, wall-clock per run) and
# results/figures/. `deploy/reproduce.sh --help` lists every option.
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ $# -eq 0 ]]; then
  echo "usage: deploy/reproduce.sh table2|table3|table4|table5|table6|all --data DIR [options]" >&2
  echo "       (--data: the real HPID (Head Pose Image Database) directory, or a set from 'camrl dataset synth --out DIR')" >&2
  exit 2
fi
if [[ ! -x build/bin/camrl ]]; then
  echo "reproduce: build/bin/camrl missing, running deploy/setup.sh first" >&2
  deploy/setup.sh
fi
if [[ "$1" == "--help" || "$1" == "-h" ]]; then exec build/bin/camrl reproduce --help; fi
exec build/bin/camrl reproduce "$@"

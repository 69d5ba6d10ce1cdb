#!/bin/sh
# ctest reference_update_crosscheck: 20 updates of table 5's keras-rl DDPG learner
# (tests/configs/keras_full_ddpg.pbtxt) replayed by the PyTorch reference, step by step
# (tests/reference/update_crosscheck.py). Skipped (exit 77) without Debian's python3-torch
# and python3-opencv (tests/reference/setup.sh installs them) or without the real HPID at
# SOURCE/../shared/hpid.
#   crosscheck_test.sh DUMP_BIN SOURCE_DIR
set -eu
dump=$1
src=$2
data="$src/../shared/hpid"
if ! /usr/bin/python3 -c 'import torch, cv2' 2>/dev/null; then
  echo "skipped: /usr/bin/python3 lacks torch or cv2 (tests/reference/setup.sh installs them)"
  exit 77
fi
if [ ! -d "$data/Person01" ]; then
  echo "skipped: the real HPID is not at $data"
  exit 77
fi
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$dump" --config "$src/tests/configs/keras_full_ddpg.pbtxt" --data "$data" --out "$out" --updates 20
/usr/bin/python3 "$src/tests/reference/update_crosscheck.py" "$out"

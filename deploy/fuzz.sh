#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan) into build-fuzz/ and runs each for a
# set time, one at a time at nice 5, printing execs, coverage and the result per target.
#
#   bash deploy/fuzz.sh [--seconds N] [--target NAME]... [--build-dir DIR]
#
#   --seconds N   time per target (default 600)
#   --target NAME one of: config checkpoint hpid messages (repeatable; default all)
#   --build-dir   default build-fuzz
#
# Each run starts from the committed seeds fuzz/corpus/NAME plus what earlier runs found
# (DIR/fuzz-work/NAME, not committed). Logs: fuzz/logs/NAME.log. A crash leaves its input
# in DIR/fuzz-artifacts/NAME/; fix the bug, copy the input to fuzz/crashes/NAME/ (the
# fuzz_regression_test replays it) and run that target again for the full time.
# Exit status: 0 if no target crashed, 1 otherwise.
set -uo pipefail
cd "$(dirname "$0")/.."

seconds=600
build=build-fuzz
targets=()
while (($#)); do
  case "$1" in
    --seconds) seconds=${2:?--seconds needs a number}; shift 2 ;;
    --target) targets+=("${2:?--target needs a name}"); shift 2 ;;
    --build-dir) build=${2:?--build-dir needs a directory}; shift 2 ;;
    -h|--help) sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "fuzz.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
((${#targets[@]})) || targets=(config checkpoint hpid messages)
for t in "${targets[@]}"; do
  if [[ ! -d fuzz/corpus/$t ]]; then
    echo "fuzz.sh: unknown target '$t' (no fuzz/corpus/$t; targets: config checkpoint hpid messages)" >&2
    exit 2
  fi
done
command -v clang++ >/dev/null || { echo "fuzz.sh: clang++ not found: run deploy/setup.sh (installs clang)" >&2; exit 2; }

if [[ ! -f $build/build.ninja ]]; then
  CC=clang CXX=clang++ cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DCAMRL_FUZZ=ON -DCAMRL_PORTABLE=ON >/dev/null || { echo "fuzz.sh: configure of $build failed" >&2; exit 2; }
fi
ninja -C "$build" -j2 "${targets[@]/#/fuzz_}" >/dev/null || { echo "fuzz.sh: build failed (ninja -C $build)" >&2; exit 2; }

mkdir -p fuzz/logs
failed=0
for t in "${targets[@]}"; do
  work=$build/fuzz-work/$t
  artifacts=$build/fuzz-artifacts/$t
  log=fuzz/logs/$t.log
  mkdir -p "$work" "$artifacts"
  nice -n 5 "$build/fuzz/fuzz_$t" "$work" "fuzz/corpus/$t" \
    -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$artifacts/" >"$log" 2>&1
  rc=$?
  execs=$(grep -oP '^stat::number_of_executed_units:\s*\K\d+' "$log" | tail -1)
  last=$(grep -E '^#[0-9]+' "$log" | tail -1)
  cov=$(grep -oP 'cov: \K\d+' <<<"$last")
  ft=$(grep -oP 'ft: \K\d+' <<<"$last")
  corp=$(grep -oP 'corp: \K[0-9]+' <<<"$last")
  if ((rc == 0)); then
    result="ok, no crash"
  else
    failed=1
    artifact=$(grep -oP 'Test unit written to \K\S+' "$log" | tail -1)
    result="CRASH rc=$rc ${artifact:-(see $log)}"
  fi
  printf 'fuzz_%-10s %ss  execs=%s  cov=%s  ft=%s  corpus=%s  %s  (log %s)\n' \
    "$t" "$seconds" "${execs:-?}" "${cov:-?}" "${ft:-?}" "${corp:-?}" "$result" "$log"
done
exit $failed

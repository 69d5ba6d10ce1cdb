#!/usr/bin/env bash
# Load and soak benchmark: 16 actors against one replay and one learner on
# this machine for --duration seconds (default 600), then the same learner with no actors,
# fed by a replay restored from the soak's own snapshot (pre-filled, samples_per_insert 0),
# for --baseline seconds. Prints:
#   - the replay's RSS (VmRSS / VmHWM from /proc, sampled every 5 s) against its computed
#     bound, with the formula and every term;
#   - chunks published vs stored vs rejected vs discarded vs lost, and the unaccounted
#     remainder (accounting.json of `camrl run`: the actors' own counts against the replay's);
#   - learner updates/s during the soak vs the no-actor baseline (metrics.csv of each);
#   - the rate limiter's blocked time for inserts and samples, and the actors' flow waits.
# Usage: deploy/soak.sh [--duration S] [--baseline S] [--actors N] [--bin PATH] [--domain D]
#                       [--out DIR] [--data DIR]   (data: generated once, 15 synthetic persons)
# Figures go to stdout and to <out>/soak.json; logs stay in <out>.
set -euo pipefail
cd "$(dirname "$0")/.."
DURATION=600 BASELINE=90 ACTORS=16 BIN=build/bin/camrl DOMAIN=215 OUT="" DATA=runs/soak-data
while [ $# -gt 0 ]; do
  case "$1" in
    --duration) DURATION=$2; shift 2 ;;
    --baseline) BASELINE=$2; shift 2 ;;
    --actors) ACTORS=$2; shift 2 ;;
    --bin) BIN=$2; shift 2 ;;
    --domain) DOMAIN=$2; shift 2 ;;
    --out) OUT=$2; shift 2 ;;
    --data) DATA=$2; shift 2 ;;
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    *) echo "soak.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[ -x "$BIN" ] || { echo "soak.sh: $BIN not found: build first (deploy/setup.sh) or pass --bin" >&2; exit 1; }
OUT=${OUT:-runs/soak-$(date +%Y%m%d-%H%M%S)}
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
EXP="soak_$$"
PIDS=()
cleanup() { for p in "${PIDS[@]}"; do kill -TERM "$p" 2>/dev/null || true; done; }
trap cleanup EXIT

# The paper's DCS protocol (default.pbtxt: capacity 10,000, samples_per_insert 32, batch 32)
# with weights broadcast every 10 updates to the 16 actors and no evaluations, so the
# learner's throughput is training alone.
CFG="$OUT/soak.pbtxt"
sed -e 's/total_updates: [0-9]*/total_updates: 100000000/' \
    -e 's/publish_weights_every: [0-9]*/publish_weights_every: 10/' \
    -e 's/eval_every: [0-9]*/eval_every: 0/' \
    -e 's/eval_episodes: [0-9]*/eval_episodes: 100/' \
    -e 's/restart_policy: "never"/restart_policy: "on-failure"/' \
    deploy/configs/default.pbtxt > "$CFG"
if [ ! -f "$DATA/.soak-synthetic" ]; then
  echo "soak: generating the synthetic data set into $DATA (once)"
  "$BIN" dataset synth --out "$DATA" --persons 15 --seed 1 > /dev/null && touch "$DATA/.soak-synthetic"
fi

rss_kb() { awk -v k="$2" '$1==k":" {print $2}' "/proc/$1/status" 2>/dev/null || echo 0; }
pid_of() { pgrep -f -- "$1 --config .*--experiment $2( |\$)" | head -1; }

echo "soak: $ACTORS actors, replay, learner for ${DURATION}s (domain $DOMAIN, run dir $OUT/run)"
"$BIN" run --config "$CFG" --actors "$ACTORS" --domain "$DOMAIN" --experiment "$EXP" \
  --run-dir "$OUT/run" --data "$DATA" > "$OUT/run.log" 2>&1 &
RUN=$!
PIDS+=("$RUN")
T0=$(date +%s)
MAX_RSS=0
REPLAY=""
: > "$OUT/rss.tsv"
while :; do
  NOW=$(date +%s)
  [ $((NOW - T0)) -ge "$DURATION" ] && break
  kill -0 "$RUN" 2>/dev/null || { echo "soak: camrl run ended early:" >&2; tail -20 "$OUT/run.log" >&2; exit 1; }
  [ -n "$REPLAY" ] && kill -0 "$REPLAY" 2>/dev/null || REPLAY=$(pid_of replay "$EXP" || true)
  if [ -n "$REPLAY" ]; then
    R=$(rss_kb "$REPLAY" VmRSS)
    echo -e "$((NOW - T0))\t$R" >> "$OUT/rss.tsv"
    [ "${R:-0}" -gt "$MAX_RSS" ] && MAX_RSS=$R
  fi
  sleep 5
done
HWM=$(rss_kb "$REPLAY" VmHWM)
LEARNER_SOAK_UPS=$( (awk -F, -v warm=60 'NR>1 && $10>warm {if (!n) {u0=$1; t0=$10} u1=$1; t1=$10; n++}
  END {if (t1>t0) printf "%.2f", (u1-u0)/(t1-t0); else print "nan"}' "$OUT/run/metrics.csv") || echo nan)
kill -TERM "$RUN"
wait "$RUN" || true
PIDS=()
echo "soak: stopped after $(( $(date +%s) - T0 )) s"

# Baseline: the same learner, no actors, the replay restored from the soak's snapshot and
# sampled without a samples-per-insert limit (nothing is inserted any more).
BCFG="$OUT/baseline.pbtxt"
sed -e 's/samples_per_insert: [0-9.]*/samples_per_insert: 0/' "$OUT/run/camrl-run.pbtxt" > "$BCFG"
cp "$OUT/run/replay.snapshot" "$OUT/baseline.snapshot"
BEXP="${EXP}_base"
BDOM=$((DOMAIN + 1))
"$BIN" replay --config "$BCFG" --domain "$BDOM" --experiment "$BEXP" --snapshot "$OUT/baseline.snapshot" \
  > "$OUT/baseline-replay.log" 2>&1 &
BR=$!
PIDS+=("$BR")
"$BIN" learner --config "$BCFG" --domain "$BDOM" --experiment "$BEXP" --run-dir "$OUT/baseline" \
  --total-updates 100000000 > "$OUT/baseline-learner.log" 2>&1 &
BL=$!
PIDS+=("$BL")
sleep "$BASELINE"
LEARNER_BASE_UPS=$( (awk -F, -v warm=15 'NR>1 && $10>warm {if (!n) {u0=$1; t0=$10} u1=$1; t1=$10; n++}
  END {if (t1>t0) printf "%.2f", (u1-u0)/(t1-t0); else print "nan"}' "$OUT/baseline/metrics.csv") || echo nan)
kill -TERM "$BL" "$BR" 2>/dev/null || true
wait "$BL" "$BR" || true
PIDS=()

# Idle RSS of a replay process with a 100-transition table: binary, libraries, DDS.
ICFG="$OUT/idle.pbtxt"
sed -e 's/capacity: [0-9]*/capacity: 100/' -e 's/min_size_to_sample: [0-9]*/min_size_to_sample: 32/' \
    -e 's/error_buffer: [0-9]*/error_buffer: 2048/' "$BCFG" | grep -v snapshot_path > "$ICFG"
"$BIN" replay --config "$ICFG" --domain "$BDOM" --experiment "${EXP}_idle" > "$OUT/idle-replay.log" 2>&1 &
IR=$!
PIDS+=("$IR")
sleep 4
IDLE_RSS=$(rss_kb "$IR" VmRSS)
kill -TERM "$IR" 2>/dev/null || true; wait "$IR" || true
PIDS=()

python3 - "$OUT" "$MAX_RSS" "$HWM" "$IDLE_RSS" "$LEARNER_SOAK_UPS" "$LEARNER_BASE_UPS" "$DURATION" "$ACTORS" <<'EOP'
import json, sys
out, max_rss, hwm, idle, ups, base_ups, duration, actors = sys.argv[1:]
max_rss, hwm, idle = int(max_rss) * 1024, int(hwm or 0) * 1024, int(idle or 0) * 1024
last_rss = int(open(out + "/rss.tsv").read().split()[-1]) * 1024
acc = json.load(open(out + "/run/accounting.json"))
rep = json.load(open(out + "/run/accounting/replay.json"))
FRAME, K = 64 * 64 * 3, 10
chunk = (K + 1) * FRAME + K * (4 + 4 + 4 + 1) + 256          # frames + per-step fields + header
table = rep["frame_capacity"] * FRAME + rep["table_capacity"] * 24   # frame ring + transitions
snapshot = table                                              # EncodeSnapshot's copy, while saving
dds = 64 * chunk                                              # chunk reader history (KEEP_ALL, 64)
staging_peak = rep["max_staged"] * chunk                      # staged chunks at the peak
replies = 2 * 32 * 2 * FRAME                                  # sample replies in flight
# Freed heap: tools/main.cc lets 64 MB of freed heap stay resident (M_TRIM_THRESHOLD), but
# the replay calls malloc_trim(0) after every snapshot, so what stays is what is staged (counted
# above); no separate term.
trim = 0
bound = idle + table + snapshot + dds + staging_peak + replies + trim
t = acc["total"]
def mb(x): return "%.1f MB" % (x / 1e6)
print("replay RSS: peak sampled %s, VmHWM %s; bound %s -> HWM/bound %.2f" % (mb(max_rss), mb(hwm), mb(bound), hwm / bound))
print("  bound = idle process %s + table (frame ring %d x %d B + %d x 24 B) %s + snapshot copy %s"
      % (mb(idle), rep["frame_capacity"], FRAME, rep["table_capacity"], mb(table), mb(snapshot)))
print("          + DDS reader history 64 x %d B %s + staging peak %d chunks %s + sample replies %s"
      % (chunk, mb(dds), rep["max_staged"], mb(staging_peak), mb(replies)))
print("          (no term for freed heap: the replay malloc_trim()s after every snapshot; blocks >= 32 MB,"
      " i.e. the table and the snapshot copy, are mmapped and return to the OS at free)")
print("  steady state (between snapshots, no snapshot copy): last sample %s vs %s"
      % (mb(last_rss), mb(bound - snapshot)))
print("chunks: published %d, stored %d, rejected %d, discarded at stop %d, lost since snapshot %d, lost at actor exit %d, unaccounted %d"
      % (t["published"], t["stored"], t["rejected"], t["discarded_at_stop"], t["lost_since_snapshot"], t["lost_at_actor_exit"], t["unaccounted"]))
ratio = float(ups) / float(base_ups) if base_ups not in ("nan", "0") else float("nan")
print("learner: %s updates/s with %s actors vs %s updates/s with none (same replay, pre-filled): %.0f%%" % (ups, actors, base_ups, 100 * ratio))
print("rate limiter: inserts waited %d times, %.1f s; samples waited %d times, %.1f s; staging peak %d of %d chunks"
      % (rep["insert_waits"], rep["insert_blocked_s"], rep["sample_waits"], rep["sample_blocked_s"], rep["max_staged"], rep["staging_capacity"]))
json.dump({"duration_s": int(duration), "actors": int(actors), "replay_rss_peak_bytes": max_rss, "replay_vmhwm_bytes": hwm,
           "replay_rss_bound_bytes": bound, "bound_terms": {"idle": idle, "table": table, "snapshot": snapshot, "dds": dds,
           "staging_peak": staging_peak, "replies": replies, "trim": trim}, "chunks": t, "learner_updates_per_s": float(ups),
           "learner_updates_per_s_no_actors": float(base_ups), "limiter": {k: rep[k] for k in
           ("insert_waits", "insert_blocked_s", "sample_waits", "sample_blocked_s", "max_staged")}},
          open(out + "/soak.json", "w"), indent=2)
EOP
echo "soak: figures in $OUT/soak.json"

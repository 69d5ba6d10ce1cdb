#!/usr/bin/python3
"""Checks a camrl run directory the way TensorBoard itself reads it.

Loads RUN_DIR through TensorBoard's own code path for `tensorboard --logdir RUN_DIR`
(data_ingester.LocalDataIngester: a plugin_event_multiplexer.EventMultiplexer under a
data_provider.MultiplexerDataProvider) from a TensorBoard source tree, and compares what
its scalars plugin would show with the run's CSV records:

  metrics.csv   (the learner)  step = update; columns loss, mean_q, updates_per_s,
                env_steps -> train/*, eval_* -> eval/*
  services.csv  (`camrl run`)  run "services"; tag <service>/<key>, one value per row

Every tag of the CSVs must be listed as a scalar with exactly the CSV's values (count and
values, zeros included, in the CSV's order), and no tag may have two values at one step.
Exit status 0 when everything matches, 1 with one line per problem otherwise, 2 on bad
arguments.

TensorBoard needs no TensorFlow for this: its event-file reader falls back to its own
stub. It does need its protos compiled: those without a _pb2.py are compiled into the
tree with protoc (so point it at a scratch copy, e.g.
`git -C TB_REPO archive HEAD tensorboard | tar -x -C /tmp/tb`). Run with a Python that has
protobuf, absl and numpy (Debian: python3-protobuf python3-absl python3-numpy).

  /usr/bin/python3 deploy/tensorboard_check.py /tmp/tb runs/default
"""

import argparse
import collections
import csv
import glob
import math
import os
import subprocess
import sys

# metrics.csv column -> TensorBoard tag (learner/run_dir.cc MetricsCsv::WriteTensorBoard).
METRICS_TAGS = [
    ("loss", "train/loss"),
    ("mean_q", "train/mean_q"),
    ("updates_per_s", "train/updates_per_s"),
    ("env_steps", "train/env_steps"),
    ("eval_score", "eval/score"),
    ("eval_a", "eval/a"),
    ("eval_b", "eval/b"),
    ("eval_mean_final_error", "eval/mean_final_error"),
    ("eval_mean_episode_reward", "eval/mean_episode_reward"),
]


def fail_usage(message):
    print("tensorboard_check: " + message, file=sys.stderr)
    sys.exit(2)


def compile_protos(tree):
    """Compiles those of TensorBoard's protos (its compat protos and its plugins') into
    `tree` that have no generated _pb2.py there yet."""
    protos = []
    for pattern in ("tensorboard/compat/proto/*.proto", "tensorboard/plugins/*/*.proto"):
        protos += sorted(glob.glob(pattern, root_dir=tree))
    if not protos:
        fail_usage(tree + ": no tensorboard/compat/proto/*.proto (not a TensorBoard source tree?)")
    missing = [p for p in protos if not os.path.exists(os.path.join(tree, p[:-len(".proto")] + "_pb2.py"))]
    if not missing:
        return
    try:
        subprocess.run(["protoc", "--python_out=.", *missing], cwd=tree, check=True)
    except (OSError, subprocess.CalledProcessError) as e:
        fail_usage("cannot compile TensorBoard's protos with protoc: %s" % e)


def load_tensorboard(tree):
    """Imports TensorBoard's local data ingester from the source tree `tree`."""
    if not os.path.isdir(os.path.join(tree, "tensorboard", "backend", "event_processing")):
        fail_usage(tree + ": no tensorboard/backend/event_processing (not a TensorBoard source tree?)")
    compile_protos(tree)
    sys.path.insert(0, os.path.abspath(tree))
    try:
        from tensorboard.backend.event_processing import data_ingester
    except ImportError as e:
        fail_usage("cannot import TensorBoard from %s: %s" % (tree, e))
    return data_ingester


def tensorboard_flags(logdir, samples):
    """`tensorboard --logdir LOGDIR` with the defaults of its core plugin's flags, loading
    once, in this thread."""
    return argparse.Namespace(
        logdir=logdir,
        logdir_spec="",
        samples_per_plugin={"scalars": samples},
        purge_orphaned_data=True,
        max_reload_threads=1,
        reload_multifile=None,
        reload_multifile_inactive_secs=86400,
        detect_file_replacement=None,
        reload_interval=0,
        reload_task="blocking",
    )


def same_value(csv_text, tb_value):
    """Whether TensorBoard's float32 value is the number the CSV printed, to the digits
    printed: within half a unit of its last decimal, or for integer text 5e-6 relative (the
    %.6g and %.9g formats), exactly for zero; plus float32 rounding. (The same rule as
    SameValue in common/tb/event_file_check.cc.)"""
    want = float(csv_text)
    if math.isnan(want):
        return math.isnan(tb_value)
    if math.isinf(want):
        return tb_value == want
    mantissa, e, exponent = csv_text.lower().partition("e")
    if "." in mantissa or e:
        decimals = len(mantissa.partition(".")[2])
        tolerance = 0.5 * 10.0 ** (int(exponent or 0) - decimals)
    else:
        tolerance = 5e-6 * abs(want)
    return abs(tb_value - want) <= tolerance + abs(want) * 2.0 ** -23


def expected_metrics(path):
    """{tag: [(step, text)]} from metrics.csv, in file order, as TensorBoard should keep
    them. A row that goes back to an earlier update, or repeats the previous row's, starts
    a restarted learner's life, whose first event told TensorBoard to drop the earlier
    values at that update and after (a SessionLog START); not so an evaluation row after a
    row without one at the same update, the layout of files written before an evaluation
    shared its interval's row (its two values at one step are what is reported)."""
    out = collections.OrderedDict()
    previous, previous_eval = None, False
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            step = int(row["update"])
            evaluated = bool((row.get("eval_score") or "").strip())
            old_style_eval = step == previous and evaluated and not previous_eval
            if previous is not None and step <= previous and not old_style_eval:
                for tag in out:
                    out[tag] = [(s, t) for s, t in out[tag] if s < step]
            previous, previous_eval = step, evaluated
            for column, tag in METRICS_TAGS:
                text = (row.get(column) or "").strip()
                if text:
                    out.setdefault(tag, []).append((step, text))
    return out


def service_name(role, sid):
    # tools/run/run_services_log.cc ServicesLog::ServiceName
    return "%s-%s" % (role, sid) if role == "actor" or sid != "0" else role


def expected_services(path):
    """{tag: [(None, text)]} from services.csv, in file order (it has no step column)."""
    out = collections.OrderedDict()
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            tag = service_name(row["role"], row["id"]) + "/" + row["key"]
            out.setdefault(tag, []).append((None, row["value"].strip()))
    return out


def compare(run, expected, scalars, metadata, problems):
    """Appends to `problems` every difference between the CSV values `expected` and what
    the data provider gives for `run`; returns (tags, values) checked."""
    got = scalars.get(run, {})
    values = 0
    for tag, want in expected.items():
        where = "%s: %s" % (run, tag)
        if tag not in got:
            kind = metadata.get(run, {}).get(tag)
            why = ("in the run, but not as a scalar (plugin %r, %s)" % kind
                   if kind is not None else "not in TensorBoard at all")
            problems.append("%s: %d CSV values, %s" % (where, len(want), why))
            continue
        points = got[tag]
        per_step = collections.Counter(p.step for p in points)
        doubled = sorted(s for s, n in per_step.items() if n > 1)
        if doubled:
            problems.append("%s: two or more values at %d steps (first %s)" %
                            (where, len(doubled), ", ".join(str(s) for s in doubled[:5])))
        zeros = sum(1 for _, t in want if float(t) == 0.0)
        if len(points) != len(want):
            problems.append("%s: %d values in TensorBoard, %d in the CSV (%d of them zero)" %
                            (where, len(points), len(want), zeros))
        wrong = []
        for i, ((step, text), p) in enumerate(zip(want, points)):
            if (step is not None and p.step != step) or not same_value(text, p.value):
                wrong.append("#%d csv %s@%s tb %r@%d" % (i, text, "?" if step is None else step, p.value, p.step))
        if wrong:
            problems.append("%s: %d values differ from the CSV (first: %s)" %
                            (where, len(wrong), "; ".join(wrong[:3])))
        values += len(want)
    return len(expected), values


def main():
    parser = argparse.ArgumentParser(
        description="Load a camrl run directory through TensorBoard's data provider (the code "
        "`tensorboard --logdir` uses) and check that every value of metrics.csv and services.csv "
        "is a scalar there, zeros included, with one value per step.")
    parser.add_argument("tensorboard_tree", help="a TensorBoard source tree (holding tensorboard/backend/...)")
    parser.add_argument("run_dir", help="a camrl run directory (holding metrics.csv and/or services.csv)")
    parser.add_argument("--samples", type=int, default=0,
                        help="TensorBoard's --samples_per_plugin=scalars=N; 0 (the default here) keeps "
                        "every value, TensorBoard's own default 1000 reservoir-samples longer series")
    args = parser.parse_args()
    if not os.path.isdir(args.run_dir):
        fail_usage(args.run_dir + ": not a directory")
    sources = []
    metrics_csv = os.path.join(args.run_dir, "metrics.csv")
    services_csv = os.path.join(args.run_dir, "services.csv")
    try:
        if os.path.exists(metrics_csv):
            sources.append((".", "metrics.csv", expected_metrics(metrics_csv)))
        if os.path.exists(services_csv):
            sources.append(("services", "services.csv", expected_services(services_csv)))
    except (OSError, KeyError, ValueError, csv.Error) as e:
        fail_usage("cannot read the run's CSV files: %r" % e)
    if not sources:
        fail_usage(args.run_dir + ": neither metrics.csv nor services.csv (not a camrl run directory?)")

    data_ingester = load_tensorboard(args.tensorboard_tree)
    from tensorboard import context
    from tensorboard.compat.proto import summary_pb2
    from tensorboard.plugins.scalar import metadata as scalar_metadata

    ingester = data_ingester.LocalDataIngester(tensorboard_flags(args.run_dir, args.samples))
    ingester.start()  # blocking: loads every event file once
    provider = ingester.data_provider
    ctx = context.RequestContext()
    listed = provider.list_scalars(ctx, experiment_id="", plugin_name=scalar_metadata.PLUGIN_NAME)
    scalars = provider.read_scalars(ctx, experiment_id="", plugin_name=scalar_metadata.PLUGIN_NAME,
                                    downsample=1 << 62, run_tag_filter=None)
    # What the tags that are not scalars were filed as, to say why one is missing.
    metadata = {}
    mux = ingester.deprecated_multiplexer
    for run in mux.Runs():
        for tag, md in mux.AllSummaryMetadata().get(run, {}).items():
            metadata.setdefault(run, {})[tag] = (md.plugin_data.plugin_name,
                                                 summary_pb2.DataClass.Name(md.data_class))

    print("TensorBoard runs: %s" % ", ".join(
        "%s (%d scalar tags)" % (r, len(listed.get(r, {}))) for r in sorted(mux.Runs())))
    problems = []
    for run, name, expected in sources:
        before = len(problems)
        tags, values = compare(run, expected, scalars, metadata, problems)
        bad = len(problems) - before
        print("%s -> run %r: %d tags, %d values: %s" %
              (name, run, tags, values, "all match" if bad == 0 else "%d problems" % bad))
    for p in problems:
        print("  " + p)
    print("tensorboard_check: %s" % ("OK" if not problems else "FAILED, %d problems" % len(problems)))
    return 0 if not problems else 1


if __name__ == "__main__":
    sys.exit(main())

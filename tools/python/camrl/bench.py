"""Simulator steps per second from Python, beside the C++ figure of `camrl bench env`.

    /usr/bin/python3 -m camrl.bench [--steps N] [--num-envs N] [--data DIR] [--camrl BIN] [--json]

For each kind (dcs, ccs, ccs-cont), on one thread, with the action pattern of
`camrl bench env` (a fixed, state-independent sequence):
  C++           `camrl bench env --json` run by this script (Env::Step + a uint8 frame and a
                float tensor every step), the reference;
  single        camrl.make: one env.step(a) per Python call (a fresh obs array and info dict);
  vec           camrl.make_vec(num_envs=N): one C++ call steps N envs into the C++-owned
                buffers (uint8 frames, rewards, flags, info arrays), the GIL released;
  vec+tensors   the same, also writing the float tensors, i.e. the C++ figure's work.
Data: the in-memory pattern images `camrl bench env` uses, or --data DIR (persons 01-10, for
both). The figures are noisy on a shared machine: the C++ and Python runs alternate.
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import time

import numpy as np

import camrl

KINDS = ("dcs", "ccs", "ccs-cont")


def _find_camrl(explicit):
    if explicit:
        return explicit
    if os.environ.get("CAMRL_BIN"):
        return os.environ["CAMRL_BIN"]
    # BUILD/python/camrl/bench.py -> BUILD/bin/camrl
    here = os.path.dirname(os.path.abspath(__file__))
    candidate = os.path.join(os.path.dirname(os.path.dirname(here)), "bin", "camrl")
    if os.path.exists(candidate):
        return candidate
    return shutil.which("camrl")


def cpp_figures(camrl_bin, steps, data_dir):
    cmd = [camrl_bin, "bench", "env", "--steps", str(steps), "--json"]
    if data_dir:
        cmd += ["--data", data_dir]
    p = subprocess.run(cmd, capture_output=True, text=True, check=True)
    d = json.loads(p.stdout.strip().splitlines()[-1])
    return {"dcs": d["dcs_steps_per_s"], "ccs": d["ccs_steps_per_s"], "ccs-cont": d["ccs_cont_steps_per_s"]}


def action_pattern(kind, count):
    """`camrl bench env`'s actions, i = 0..count-1."""
    i = np.arange(count, dtype=np.int64)
    n = camrl.num_actions(kind)
    if n:
        return (i * 7 + i // 3) % n
    return np.stack([((i * 37) % 200) / 100.0 - 1, ((i * 53) % 200) / 100.0 - 1,
                     ((i * 29) % 200) / 100.0 - 1], axis=1).astype(np.float32)


def single_rate(kind, data, steps):
    env = camrl.make(kind, data=data, seed=0)
    acts = action_pattern(kind, steps)
    acts = acts.tolist() if acts.ndim == 1 else list(acts)
    step, reset = env.step, env.reset
    reset()
    t0 = time.perf_counter()
    for a in acts:
        _, _, terminated, truncated, _ = step(a)
        if terminated or truncated:
            reset()
    return steps / (time.perf_counter() - t0)


def vec_rate(kind, data, steps, num_envs, tensors):
    vec = camrl.make_vec(kind, num_envs=num_envs, data=data, seed=0, tensors=tensors)
    rounds = max(1, steps // num_envs)
    acts = action_pattern(kind, rounds * num_envs)
    acts = acts.reshape((rounds, num_envs) + acts.shape[1:])
    step = vec.step
    vec.reset()
    t0 = time.perf_counter()
    for k in range(rounds):
        step(acts[k])
    return rounds * num_envs / (time.perf_counter() - t0)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python3 -m camrl.bench", description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=200000, help="steps per kind and form (C++ and vec)")
    ap.add_argument("--single-steps", type=int, default=None, help="steps of the single-env form (default steps/4)")
    ap.add_argument("--num-envs", type=int, default=8,
                    help="envs of the vec form (CCS: each env has a 768 KiB frame; with many, the frames leave "
                         "the cache and steps/s falls, see --sweep)")
    ap.add_argument("--sweep", action="store_true", help="also the vec form's steps/s for 1, 2, 4, ..., 64 envs")
    ap.add_argument("--data", default=None, help="HPID-layout directory (default: in-memory pattern images)")
    ap.add_argument("--camrl", default=None, help="build/bin/camrl (default: beside this package, $CAMRL_BIN, PATH)")
    ap.add_argument("--kinds", default=",".join(KINDS))
    ap.add_argument("--json", action="store_true", help="also print one JSON line")
    ap.add_argument("--check", action="store_true", help="exit 1 unless vec+tensors reaches half the C++ figure")
    args = ap.parse_args(argv)
    kinds = [k for k in args.kinds.split(",") if k]
    for k in kinds:
        if k not in KINDS:
            ap.error("unknown kind %r" % k)
    if args.steps < 1000:
        ap.error("--steps must be >= 1000 (as camrl bench env)")
    camrl_bin = _find_camrl(args.camrl)
    if not camrl_bin or not os.path.exists(camrl_bin):
        ap.error("camrl binary not found: pass --camrl build/bin/camrl")
    single_steps = args.single_steps or max(1000, args.steps // 4)

    if args.data:
        datas = {"dcs": camrl.load_data(args.data, persons="01-10", ccs=False),
                 "ccs": camrl.load_data(args.data, persons="01-10", dcs=False)}
        source = "%s persons 01-10" % args.data
    else:
        pattern = camrl.pattern_data(4)
        datas = {"dcs": pattern, "ccs": pattern}
        source = "in-memory pattern images (4 subjects)"

    cpp = cpp_figures(camrl_bin, args.steps, args.data)
    rows = {}
    for kind in kinds:
        data = datas["dcs" if kind == "dcs" else "ccs"]
        rows[kind] = {
            "cpp": cpp[kind],
            "single": single_rate(kind, data, single_steps),
            "vec": vec_rate(kind, data, args.steps, args.num_envs, tensors=False),
            "vec_tensors": vec_rate(kind, data, args.steps, args.num_envs, tensors=True),
        }
    cpp2 = cpp_figures(camrl_bin, args.steps, args.data)  # again after: the mean of the two runs
    for kind in kinds:
        rows[kind]["cpp"] = (cpp[kind] + cpp2[kind]) / 2

    print("camrl.bench: one thread, steps/s; data: %s; vec: %d envs per C++ call" % (source, args.num_envs))
    print("  %-9s %14s %14s %14s %14s   %s" % ("kind", "C++ bench env", "py single", "py vec", "py vec+tensors",
                                               "vec/C++  vec+tensors/C++"))
    ok = True
    for kind in kinds:
        r = rows[kind]
        ratio, ratio_t = r["vec"] / r["cpp"], r["vec_tensors"] / r["cpp"]
        ok = ok and ratio_t >= 0.5
        print("  %-9s %14.0f %14.0f %14.0f %14.0f   %5.2fx  %5.2fx" % (kind, r["cpp"], r["single"], r["vec"],
                                                                      r["vec_tensors"], ratio, ratio_t))
    print("  (C++: frame + tensor each step; py vec: frame, reward, flags and info arrays; "
          "+tensors: and the float tensor)")
    if args.sweep:
        sizes = [1, 2, 4, 8, 16, 32, 64]
        print("  vec steps/s by num_envs (frames / frames+tensors):")
        print("  %-9s %s" % ("kind", " ".join("%17d" % n for n in sizes)))
        for kind in kinds:
            data = datas["dcs" if kind == "dcs" else "ccs"]
            cells = []
            for n in sizes:
                a = vec_rate(kind, data, args.steps, n, tensors=False)
                b = vec_rate(kind, data, args.steps, n, tensors=True)
                cells.append("%8.0f/%-8.0f" % (a, b))
                rows[kind].setdefault("sweep", {})[n] = [a, b]
            print("  %-9s %s" % (kind, " ".join(cells)))
    if args.json:
        print(json.dumps({"data": source, "num_envs": args.num_envs, "steps": args.steps, "kinds": rows}))
    if args.check and not ok:
        print("camrl.bench: vec+tensors is below half the C++ figure", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The benchmark script runs (a short smoke run; the figures themselves are in the report:
`/usr/bin/python3 -m camrl.bench`)."""

import json
import os
import subprocess
import sys

from conftest import CAMRL_BIN, REPO


def test_bench_script_prints_figures():
    p = subprocess.run([sys.executable, str(REPO / "examples" / "bench_env.py"), "--steps", "2000",
                        "--num-envs", "4", "--camrl", str(CAMRL_BIN), "--json"],
                       capture_output=True, text=True, timeout=120, env=dict(os.environ))
    assert p.returncode == 0, p.stdout + p.stderr
    out = json.loads(p.stdout.strip().splitlines()[-1])
    assert set(out["kinds"]) == {"dcs", "ccs", "ccs-cont"}
    for row in out["kinds"].values():
        assert all(row[k] > 0 for k in ("cpp", "single", "vec", "vec_tensors"))
    assert "C++ bench env" in p.stdout

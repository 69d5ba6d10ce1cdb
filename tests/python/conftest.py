"""Fixtures of the camrl Python module's tests (ctest `python_module`, or by hand:
``PYTHONPATH=build/python /usr/bin/python3 -m pytest -q tests/python``).

Data: the 4-person synthetic set (seed 11) the C++ multi-process tests share, in
BUILD/tests/data-synth-4, written once per build tree under the same lock and marker as
tests/harness.cc's TinyData(); train persons 1-3, test person 4, as in tests/configs.
"""

import fcntl
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
BUILD = Path(os.environ.get("CAMRL_BUILD_DIR", REPO / "build"))
CAMRL_BIN = Path(os.environ.get("CAMRL_BIN", BUILD / "bin" / "camrl"))
TRAIN = "1-3"
TEST = "4"

try:
    import camrl  # noqa: F401
except ImportError as e:  # say where the module was looked for, not a bare collection error
    raise ImportError("tests/python: cannot import camrl (%s); put BUILD/python on PYTHONPATH "
                      "(ctest python_module does), sys.path = %s" % (e, sys.path)) from e


def _tiny_data():
    d = BUILD / "tests" / "data-synth-4"
    marker = d / ".complete"
    d.parent.mkdir(parents=True, exist_ok=True)
    with open(d.parent / "data-synth-4.lock", "a+") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            if not marker.exists():
                camrl.synthesize(str(d), persons=4, seed=11, threads=2)
                marker.write_text("persons=4 seed=11\n")
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)
    return str(d)


@pytest.fixture(scope="session")
def data_dir():
    return _tiny_data()


@pytest.fixture(scope="session")
def camrl_bin():
    if not CAMRL_BIN.exists():
        pytest.fail("%s is not built (set CAMRL_BIN)" % CAMRL_BIN)
    return str(CAMRL_BIN)


def run_camrl(camrl_bin, *args, timeout=120):
    """Runs bin/camrl; returns its stdout (fails the test, with stderr, on a non-zero exit)."""
    p = subprocess.run([camrl_bin, *map(str, args)], capture_output=True, text=True, timeout=timeout)
    if p.returncode != 0:
        pytest.fail("camrl %s exited %d:\n%s\n%s" % (" ".join(map(str, args)), p.returncode, p.stdout, p.stderr))
    return p.stdout


def camrl_eval_json(camrl_bin, data_dir, env, agent, *extra, split="train", episodes=500):
    """`camrl eval ... --json`: the JSON object of its last stdout line."""
    persons = ("--persons-train", TRAIN) if split == "train" else ("--persons-test", TEST)
    out = run_camrl(camrl_bin, "eval", "--env", env, "--agent", agent, "--data", data_dir, "--split", split,
                    *persons, "--episodes", episodes, "--json", *extra)
    return json.loads(out.strip().splitlines()[-1])

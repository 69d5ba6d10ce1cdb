"""examples/torch_dqn.py, short: a few hundred steps of a PyTorch DQN through the module,
then camrl's protocol. Skipped where torch is not importable (deploy/setup.sh installs
python3-torch, so not on a set-up machine)."""

import json
import os
import subprocess
import sys

import pytest

import camrl
from conftest import REPO, TEST, TRAIN


def test_torch_dqn_example_trains_and_evaluates(data_dir):
    pytest.importorskip("torch")
    env = dict(os.environ, OMP_NUM_THREADS="1")
    p = subprocess.run([sys.executable, str(REPO / "examples" / "torch_dqn.py"), "--data", data_dir,
                        "--persons-train", TRAIN, "--persons-test", TEST, "--steps", "300", "--eval-episodes", "20",
                        "--threads", "1", "--log-every", "0", "--json"],
                       capture_output=True, text=True, timeout=240, env=env)
    assert p.returncode == 0, p.stdout + p.stderr
    lines = p.stdout.strip().splitlines()
    assert "| Method | Train tilt (deg) | Train pan (deg) | Test tilt (deg) | Test pan (deg) |" in lines
    assert any(line.startswith("| DQN (torch) |") for line in lines)
    out = json.loads(lines[-1])
    assert out["steps"] == 300 and out["updates"] > 0
    stay = camrl.evaluate("dcs", "stay", data=data_dir, persons=TRAIN, episodes=20)
    assert out["rows"]["Stay"]["train"] == dict(stay)
    for split in ("train", "test"):
        r = out["rows"]["DQN (torch)"][split]
        assert r["episodes"] == 20 and r["agent"] == "torch-dqn"
        assert 0 <= r["tilt_error_deg"] <= 60 and 0 <= r["pan_error_deg"] <= 90

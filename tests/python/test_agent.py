"""camrl.Agent.load: the C++ greedy agents of learner/network_agents, acting from Python as
`camrl eval --agent dqn|ddpg --checkpoint` does."""

import os
import shutil
import subprocess

import numpy as np
import pytest

import camrl
from conftest import BUILD, REPO, TRAIN, camrl_eval_json
from test_protocol import protocol_from_python

DDPG_CKPT = str(REPO / "tests" / "data" / "ccs_cont_hint_g01_synth.ckpt")  # committed (tests/data/README.md)
DQN_DOMAIN = 219  # DDS domain of this test's `camrl run` (the C++ tests use others)


@pytest.fixture(scope="module")
def dqn_run(data_dir, camrl_bin):
    """A DCS DDQN run of 40 lock-step updates (a few seconds): its directory."""
    run_dir = BUILD / "tests" / "tmp" / ("python_dqn_%d" % os.getpid())
    shutil.rmtree(run_dir, ignore_errors=True)
    run_dir.parent.mkdir(parents=True, exist_ok=True)
    log = str(run_dir) + ".log"
    with open(log, "w") as out:
        p = subprocess.run([camrl_bin, "run", "--config", str(REPO / "tests" / "python" / "tiny_dqn.pbtxt"),
                            "--data", data_dir, "--domain", str(DQN_DOMAIN), "--experiment",
                            "py_dqn_%d" % os.getpid(), "--run-dir", str(run_dir)],
                           stdout=out, stderr=subprocess.STDOUT, timeout=120)
    if p.returncode != 0:
        pytest.fail("camrl run exited %d:\n%s" % (p.returncode, open(log).read()[-3000:]))
    assert (run_dir / "best.ckpt").exists()
    yield run_dir
    shutil.rmtree(run_dir, ignore_errors=True)
    os.remove(log)


def test_dqn_checkpoint_acts_as_camrl_eval(dqn_run, data_dir, camrl_bin):
    ckpt = str(dqn_run / "best.ckpt")
    agent = camrl.Agent.load(ckpt)
    assert (agent.name, agent.env, agent.checkpoint) == ("dqn", "dcs", ckpt)
    cpp = camrl_eval_json(camrl_bin, data_dir, "dcs", "dqn", "--checkpoint", ckpt, episodes=40)
    assert dict(camrl.evaluate("dcs", agent, data=data_dir, persons=TRAIN, episodes=40)) == cpp
    # Stepped from Python, the agent called on the same batches as the C++ protocol.
    data = camrl.load_data(data_dir, persons=TRAIN, ccs=False)
    python, _ = protocol_from_python("dcs", data, None, 40, batch_policy=agent.act)
    for k, v in python.items():
        assert cpp[k] == v, k


def test_dqn_checkpoint_matches_the_learners_own_evaluation(dqn_run, data_dir):
    import json
    learned = json.loads((dqn_run / "eval.json").read_text())["learned"]
    agent = camrl.Agent.load(dqn_run / "best.ckpt")
    for split, persons in (("train", TRAIN), ("test", "4")):
        r = camrl.evaluate("dcs", agent, data=data_dir, split=split, persons=persons,
                           episodes=learned[split]["episodes"])
        for k in ("tilt_error_deg", "pan_error_deg", "mean_error", "mean_final_error"):
            assert r[k] == pytest.approx(learned[split][k], abs=1e-6), (split, k)


def test_dqn_act_single_and_batch(dqn_run, data_dir):
    agent = camrl.Agent.load(dqn_run / "ckpt-40.pb", env="dcs", network="target")
    vec = camrl.make_vec("dcs", num_envs=8, data=data_dir, persons=TRAIN, seed=4)
    obs, _ = vec.reset()
    batch = agent.act(obs)
    assert batch.dtype == np.int64 and batch.shape == (8,)
    single = [agent.act(obs[i]) for i in range(8)]
    assert all(isinstance(a, int) for a in single)
    assert list(batch) == single
    assert list(agent(obs[::2])) == single[::2]  # a strided view is copied to contiguous
    vec.step(batch)


def test_ddpg_checkpoint_acts_as_camrl_eval(data_dir, camrl_bin):
    agent = camrl.Agent.load(DDPG_CKPT)
    assert (agent.name, agent.env) == ("ddpg", "ccs-cont")
    cpp = camrl_eval_json(camrl_bin, data_dir, "ccs-cont", "ddpg", "--checkpoint", DDPG_CKPT, episodes=30)
    assert dict(camrl.evaluate("ccs-cont", agent, data=data_dir, persons=TRAIN, episodes=30)) == cpp
    data = camrl.load_data(data_dir, persons=TRAIN, dcs=False)
    python, _ = protocol_from_python("ccs-cont", data, None, 30, batch_policy=agent.act)
    for k, v in python.items():
        assert cpp[k] == v, k
    env = camrl.make("ccs-cont", data=data, seed=1)
    obs, _ = env.reset()
    a = agent.act(obs)
    assert a.dtype == np.float32 and a.shape == (3,) and np.all(np.abs(a) <= 1)
    np.testing.assert_allclose(agent.act(obs[None])[0], a, atol=1e-5)
    assert env.action_space.contains(a)
    env.step(a)


def test_bad_checkpoints_raise_with_the_cpp_message(tmp_path, dqn_run):
    with pytest.raises(FileNotFoundError, match="no such checkpoint"):
        camrl.Agent.load(tmp_path / "missing.ckpt")
    bad = tmp_path / "bad.ckpt"
    bad.write_bytes(b"not a checkpoint")
    with pytest.raises(ValueError, match="truncated or corrupt"):
        camrl.Agent.load(bad)
    with pytest.raises(ValueError, match="does not fit env ccs"):
        camrl.Agent.load(dqn_run / "best.ckpt", env="ccs")
    with pytest.raises(ValueError, match="actor_critic.*does not fit env dcs"):
        camrl.Agent.load(DDPG_CKPT, env="dcs")
    with pytest.raises(ValueError, match="bogus"):
        camrl.Agent.load(dqn_run / "best.ckpt", network="bogus")
    with pytest.raises(ValueError, match="unknown env"):
        camrl.Agent.load(DDPG_CKPT, env="nope")


def test_bad_observations_raise(dqn_run):
    agent = camrl.Agent.load(dqn_run / "best.ckpt")
    with pytest.raises(TypeError, match="uint8"):
        agent.act(np.zeros((64, 64, 3), np.float32))
    with pytest.raises(ValueError, match="shape"):
        agent.act(np.zeros((32, 32, 3), np.uint8))
    assert agent.act(np.zeros((0, 64, 64, 3), np.uint8)).shape == (0,)


def test_builtin_agents():
    stay = camrl.Agent.builtin("stay", "ccs-cont")
    assert list(stay.act(np.zeros((64, 64, 3), np.uint8))) == [0, 0, 0]
    oracle = camrl.Agent.builtin("oracle", "dcs")
    with pytest.raises(ValueError, match="true states"):
        oracle.act(np.zeros((64, 64, 3), np.uint8))  # it acts inside camrl.evaluate only

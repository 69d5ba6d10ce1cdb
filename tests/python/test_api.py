"""The Gymnasium API of camrl.make: spaces, reset/step, info, seeding, errors."""

import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

import camrl
from conftest import TRAIN


@pytest.fixture(scope="module")
def dcs_data(data_dir):
    return camrl.load_data(data_dir, persons=TRAIN, ccs=False)


@pytest.fixture(scope="module")
def ccs_data(data_dir):
    return camrl.load_data(data_dir, persons=TRAIN, dcs=False)


def test_spaces(dcs_data, ccs_data):
    dcs = camrl.make("dcs", data=dcs_data, seed=0)
    assert dcs.action_space.n == 5 and dcs.action_space.shape == ()
    assert camrl.make("ccs", data=ccs_data, seed=0).action_space.n == 7
    cont = camrl.make("ccs-cont", data=ccs_data, seed=0).action_space
    assert cont.shape == (3,) and cont.dtype == np.float32
    assert np.all(cont.low == -1) and np.all(cont.high == 1)
    assert cont.contains(cont.sample()) and not cont.contains(np.array([0, 0, 2], np.float32))
    obs_space = dcs.observation_space
    assert obs_space.shape == (64, 64, 3) and obs_space.dtype == np.uint8
    assert np.all(obs_space.low == 0) and np.all(obs_space.high == 255)
    obs, _ = dcs.reset(seed=1)
    assert obs_space.contains(obs) and obs_space.contains(obs_space.sample())
    a = dcs.action_space.sample()
    assert dcs.action_space.contains(a) and not dcs.action_space.contains(5)
    assert 4 in dcs.action_space and -1 not in dcs.action_space


def test_own_spaces_without_gymnasium():
    from camrl import spaces
    d = spaces.Discrete(5, seed=3)
    assert repr(d) == "Discrete(5)" and d.n == 5 and d.dtype == np.int64
    assert all(d.contains(d.sample()) for _ in range(20))
    assert not d.contains(1.0) and not d.contains(True)
    b = spaces.Box(-1.0, 1.0, (3,), np.float32, seed=3)
    assert repr(b) == "Box(-1.0, 1.0, (3,), float32)"
    s = b.sample()
    assert s.dtype == np.float32 and b.contains(s) and not b.contains(np.zeros(4))
    u = spaces.Box(0, 255, (2, 2), np.uint8, seed=1)
    assert u.sample().dtype == np.uint8
    m = spaces.MultiDiscrete([5, 5], seed=1)
    assert m.contains(m.sample()) and not m.contains([5, 0])


def test_reset_step_and_info(dcs_data):
    env = camrl.make("dcs", data=dcs_data, reward="hint", seed=5)
    with pytest.raises(RuntimeError, match="reset"):
        env.step(0)
    obs, info = env.reset()
    assert obs.shape == (64, 64, 3) and obs.dtype == np.uint8 and obs.flags.owndata
    assert set(info) == {"error", "tilt_error_deg", "pan_error_deg", "step", "episode_seed", "state"}
    s = info["state"]
    assert info["tilt_error_deg"] == abs(s["tilt"]) and info["pan_error_deg"] == abs(s["pan"])
    assert 0 <= info["error"] <= 1 and info["step"] == 0
    for t in range(50):
        obs2, r, terminated, truncated, info = env.step(np.int64(camrl.num_actions("dcs") - 1 - t % 5))
        assert isinstance(r, float) and not terminated
        assert truncated == (t == 49) and info["step"] == t + 1
    with pytest.raises(RuntimeError, match="episode ended"):
        env.step(0)
    assert env.state == info["state"]


def test_ccs_info_and_terminated_at_end(ccs_data):
    env = camrl.make("ccs-cont", data=ccs_data, seed=2, episode_length=3, episode_end="terminated")
    obs, info = env.reset()
    s = info["state"]
    assert info["position_error_px"] == pytest.approx(abs(s["cx"] - s["fx"]) + abs(s["cy"] - s["fy"]), abs=1e-4)
    assert info["zoom_error_px"] == abs(s["z"] - 96)
    for t in range(3):
        obs, r, terminated, truncated, info = env.step([1.0, -1.0, 0.5])
    assert terminated and not truncated
    with pytest.raises(ValueError, match="3 numbers"):
        env.reset()
        env.step([1.0, 2.0])


def test_seeding(dcs_data):
    a = camrl.make("dcs", data=dcs_data, seed=11)
    b = camrl.make("dcs", data=dcs_data, seed=99)
    seeds_a = [a.reset()[1]["episode_seed"] for _ in range(3)]
    seeds_b = [b.reset(seed=11)[1]["episode_seed"]] + [b.reset()[1]["episode_seed"] for _ in range(2)]
    assert seeds_a == seeds_b and len(set(seeds_a)) == 3
    obs1, info1 = a.reset(options={"episode_seed": 1234})
    obs2, info2 = b.reset(options={"episode_seed": 1234})
    np.testing.assert_array_equal(obs1, obs2)
    assert info1["state"] == info2["state"]
    with pytest.raises(ValueError, match="unknown"):
        a.reset(options={"episode": 3})
    with pytest.raises(ValueError, match="seed"):
        a.reset(seed=-1)


def test_render_is_rgb(dcs_data):
    env = camrl.make("dcs", data=dcs_data, seed=3, render_mode="rgb_array")
    obs, _ = env.reset()
    np.testing.assert_array_equal(env.render(), obs[..., ::-1])
    assert camrl.make("dcs", data=dcs_data, seed=3).render() is None
    assert camrl.CHANNEL_ORDER == "BGR"


def test_bad_arguments_raise_with_the_cpp_message(data_dir, tmp_path):
    with pytest.raises(ValueError, match="unknown env"):
        camrl.make("dcs2", data=data_dir)
    with pytest.raises(FileNotFoundError, match="does not exist"):
        camrl.make("dcs", data=tmp_path / "nowhere")
    with pytest.raises(ValueError, match="empty split"):
        camrl.make("dcs", data=tmp_path)
    with pytest.raises(ValueError, match="unknown reward"):
        camrl.make("dcs", data=data_dir, persons=TRAIN, reward="dense")
    with pytest.raises(ValueError, match="e_thres"):
        camrl.make("dcs", data=data_dir, persons=TRAIN, e_thres=0)
    with pytest.raises(ValueError, match="max_continuous_action"):
        camrl.make("ccs-cont", data=data_dir, persons=TRAIN, action_bound=3)
    with pytest.raises(ValueError, match="split"):
        camrl.make("dcs", data=data_dir, split="val")
    with pytest.raises(ValueError, match="persons_test has no effect with split 'train'"):
        camrl.make("dcs", data=data_dir, persons_test="4")
    with pytest.raises(ValueError, match="not both"):
        camrl.make("dcs", data=data_dir, split="test", persons="4", persons_test="4")
    with pytest.raises(ValueError, match="persons"):
        camrl.make("dcs", data=data_dir, persons="0-99")
    with pytest.raises(ValueError, match="data="):
        camrl.make("dcs")
    broken = tmp_path / "broken"
    shutil.copytree(os.path.join(data_dir, "Person01"), broken / "Person01")
    (broken / "Person01" / "person01146+0+0.jpg").write_bytes(b"garbage")
    with pytest.raises(ValueError, match="person01146"):
        camrl.make("dcs", data=broken, persons="1")
    os.remove(broken / "Person01" / "person01146+0+0.txt")
    with pytest.raises(FileNotFoundError, match="person01146.*missing"):
        camrl.make("dcs", data=broken, persons="1")
    ccs_only = camrl.load_data(data_dir, persons=TRAIN, dcs=False)
    with pytest.raises(ValueError, match="without DCS"):
        camrl.make("dcs", data=ccs_only)
    with pytest.raises(ValueError, match="built-in agents"):
        camrl.evaluate("dcs", "dqn", data=ccs_only)
    with pytest.raises(TypeError, match="callable"):
        camrl.evaluate("dcs", 3, data=ccs_only)


def test_python_agent_errors_propagate(data_dir):
    class Boom(Exception):
        pass

    def boom(obs):
        raise Boom("from the agent")

    with pytest.raises(Boom, match="from the agent"):
        camrl.evaluate("dcs", boom, data=data_dir, persons=TRAIN, episodes=3)
    with pytest.raises(ValueError, match="returned action 9"):
        camrl.evaluate("dcs", lambda obs: np.full(len(obs), 9), data=data_dir, persons=TRAIN, episodes=3)
    with pytest.raises(ValueError, match="integer actions"):
        camrl.evaluate("dcs", lambda obs: np.zeros(len(obs)), data=data_dir, persons=TRAIN, episodes=3)
    with pytest.raises(ValueError, match="episodes"):
        camrl.evaluate("dcs", "stay", data=data_dir, persons=TRAIN, episodes=0)


def test_import_needs_no_numpy(data_dir):
    """`import camrl` and make() work in an interpreter without numpy (as the pyenv python3 on
    PATH of the development machines); the first observation says numpy is missing."""
    code = r"""
import sys
class NoNumpy:
    def find_spec(self, name, path=None, target=None):
        if name == "numpy" or name.startswith("numpy.") or name.startswith("gymnasium"):
            raise ImportError("No module named %r (hidden by the test)" % name)
sys.meta_path.insert(0, NoNumpy())
import camrl
assert "numpy" not in sys.modules
env = camrl.make("dcs", data=sys.argv[1], persons="1-3", seed=0)
try:
    env.reset()
except ImportError as e:
    assert "numpy is not installed" in str(e), e
    print("ok")
"""
    p = subprocess.run([sys.executable, "-c", code, data_dir], capture_output=True, text=True,
                       env=dict(os.environ), timeout=60)
    assert p.returncode == 0 and p.stdout.strip() == "ok", p.stderr


def test_gymnasium_is_optional():
    try:
        import gymnasium  # noqa: F401
    except ImportError:
        assert camrl.CamrlEnv.__mro__[1] is object
    else:
        assert issubclass(camrl.CamrlEnv, gymnasium.Env)

"""The vectorised env: env i replays camrl.make(seed=seed + i) step for step (autoreset
included), writes into the same C++-owned buffers every step, and takes batch actions."""

import sys
import threading
import time

import numpy as np
import pytest

import camrl
from conftest import TRAIN


@pytest.fixture(scope="module")
def datas(data_dir):
    return {"dcs": camrl.load_data(data_dir, persons=TRAIN, ccs=False),
            "ccs": camrl.load_data(data_dir, persons=TRAIN, dcs=False)}


def data_for(datas, name):
    return datas["dcs" if name == "dcs" else "ccs"]


def actions_for(name, rng, n):
    if name == "ccs-cont":
        return rng.uniform(-1.2, 1.2, size=(n, 3)).astype(np.float32)  # beyond the bound: clamped
    return rng.integers(0, camrl.num_actions(name), size=n)


@pytest.mark.parametrize("name", ["dcs", "ccs", "ccs-cont"])
def test_vec_env_i_is_the_single_env_of_seed_plus_i(name, datas):
    n, seed = 3, 40
    data = data_for(datas, name)
    vec = camrl.make_vec(name, num_envs=n, data=data, seed=seed, episode_length=7)
    singles = [camrl.make(name, data=data, seed=seed + i, episode_length=7) for i in range(n)]
    obs, infos = vec.reset()
    assert obs.shape == (n, 64, 64, 3) and obs.dtype == np.uint8
    last = [None] * n
    for i, env in enumerate(singles):
        o, info = env.reset()
        np.testing.assert_array_equal(obs[i], o)
        assert infos["error"][i] == np.float32(info["error"])
        last[i] = o
    rng = np.random.default_rng(1)
    ended = 0
    for t in range(20):  # several episodes of 7 steps: autoreset in lock-step with reset()
        acts = actions_for(name, rng, n)
        obs, rewards, terminated, truncated, infos = vec.step(acts)
        for i, env in enumerate(singles):
            o, r, te, tr, info = env.step(acts[i])
            assert rewards[i] == np.float32(r)
            assert (terminated[i], truncated[i]) == (te, tr)
            assert infos["error"][i] == np.float32(info["error"])
            for k in ("tilt_error_deg", "pan_error_deg", "position_error_px", "zoom_error_px"):
                if k in info:
                    assert infos[k][i] == info[k], k
            assert infos["step"][i] == info["step"]
            assert infos["_final_obs"][i] == (te or tr)
            if te or tr:
                ended += 1
                np.testing.assert_array_equal(infos["final_obs"][i], o)
                o, info = env.reset()
            np.testing.assert_array_equal(obs[i], o)
            assert vec.state(i) == env.state
    assert ended == 2 * n


def test_vec_arrays_are_views_of_the_cpp_buffers(datas):
    vec = camrl.make_vec("dcs", num_envs=4, data=datas["dcs"], seed=1)
    obs0, infos0 = vec.reset()
    address = obs0.ctypes.data
    obs1, rewards1, term1, trunc1, infos1 = vec.step(np.zeros(4, np.int64))
    obs2, rewards2, term2, trunc2, infos2 = vec.step([1, 2, 3, 4])
    assert obs0 is obs1 is obs2 and rewards1 is rewards2 and term1 is term2
    assert obs2.ctypes.data == address and not obs2.flags.owndata
    assert infos1["error"] is infos2["error"]
    assert rewards2.dtype == np.float32 and term2.dtype == np.bool_
    # The buffers outlive the env object while a view is held.
    del vec
    assert obs2.sum() > 0


def test_vec_tensors_are_the_frames_minus_the_channel_mean(datas):
    vec = camrl.make_vec("ccs", num_envs=2, data=datas["ccs"], seed=3, tensors=True)
    obs, _ = vec.reset()
    vec.step([5, 6])
    expected = obs.astype(np.float32) - np.array(camrl.CHANNEL_MEAN_BGR, np.float32)
    np.testing.assert_array_equal(vec.tensors, expected)


def test_vec_reset_seed_restarts_the_streams(datas):
    vec = camrl.make_vec("ccs", num_envs=3, data=datas["ccs"], seed=9)
    a = vec.reset(seed=100)[0].copy()
    vec.reset()
    b = vec.reset(seed=100)[0].copy()
    np.testing.assert_array_equal(a, b)
    c = camrl.make("ccs", data=datas["ccs"], seed=102).reset()[0]
    np.testing.assert_array_equal(a[2], c)


def test_vec_bad_actions_raise(datas):
    vec = camrl.make_vec("dcs", num_envs=2, data=datas["dcs"], seed=1)
    with pytest.raises(RuntimeError, match="reset"):
        vec.step([0, 0])
    vec.reset()
    with pytest.raises(ValueError, match=r"shape \(2,\)"):
        vec.step([0, 0, 0])
    with pytest.raises(ValueError, match="5 actions"):
        vec.step([0, 5])
    with pytest.raises(TypeError, match="integer"):
        vec.step(np.array([0.0, 1.0]))
    cont = camrl.make_vec("ccs-cont", num_envs=2, data=datas["ccs"], seed=1)
    cont.reset()
    with pytest.raises(ValueError, match=r"\(2, 3\)"):
        cont.step(np.zeros((2, 2)))
    with pytest.raises(ValueError, match="num_envs"):
        camrl.make_vec("dcs", num_envs=0, data=datas["dcs"])


def test_vec_spaces(datas):
    vec = camrl.make_vec("ccs-cont", num_envs=5, data=datas["ccs"], seed=1)
    assert vec.single_action_space.shape == (3,)
    assert vec.action_space.shape == (5, 3)
    assert vec.single_observation_space.shape == (64, 64, 3)
    assert vec.observation_space.shape == (5, 64, 64, 3)
    vec.reset()
    vec.step(vec.action_space.sample())
    d = camrl.make_vec("dcs", num_envs=5, data=datas["dcs"], seed=1)
    assert d.action_space.shape == (5,) and d.single_action_space.n == 5
    d.reset()
    d.step(d.action_space.sample())


def test_vec_step_releases_the_gil(datas):
    """While the main thread is inside vec.step (C++), another Python thread runs. The switch
    interval is set to 30 s, so the main thread never gives up the GIL between reading the
    counter and stepping: if the step kept the GIL, the counter could not move at all."""
    vec = camrl.make_vec("ccs", num_envs=64, data=datas["ccs"], seed=2, episode_length=1)  # resets every step
    vec.reset()
    acts = np.zeros(64, np.int64)
    stop = threading.Event()
    ticks = [0]

    def spin():
        while not stop.is_set():
            ticks[0] += 1
            time.sleep(1e-4)  # sleeps without the GIL: the main thread takes it back at once

    old = sys.getswitchinterval()
    t = threading.Thread(target=spin)
    t.start()
    try:
        while ticks[0] == 0:
            time.sleep(0.001)
        sys.setswitchinterval(30.0)
        before = ticks[0]
        for _ in range(10):
            vec.step(acts)
        during = ticks[0] - before
    finally:
        sys.setswitchinterval(old)
        stop.set()
        t.join()
    assert during > 0


def test_two_threads_share_one_vec_env_without_harm(datas):
    vec = camrl.make_vec("ccs", num_envs=8, data=datas["ccs"], seed=5)
    vec.reset()
    errors = []

    def worker(k):
        try:
            for j in range(100):
                vec.step(np.full(8, (j + k) % 7))
                if j % 25 == 0:
                    vec.reset(seed=j)
                    vec.state(k)
        except Exception as e:  # pragma: no cover - reported below
            errors.append(e)

    threads = [threading.Thread(target=worker, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    assert vec.state(0)["step"] <= 100

"""The same numbers as the C++: episodes stepped from Python through the evaluation
protocol's initial states give exactly the figures `camrl eval --json` reports."""

import numpy as np
import pytest

import camrl
from conftest import TRAIN, TEST, camrl_eval_json

FIGURES = {
    "dcs": ("tilt_error_deg", "pan_error_deg"),
    "ccs": ("position_error_px", "zoom_error_px"),
    "ccs-cont": ("position_error_px", "zoom_error_px"),
}


def protocol_from_python(name, data, policy, episodes, seed=camrl.DEFAULT_EVAL_SEED, batch=100, split="train",
                         batch_policy=None):
    """env::Evaluate re-done in Python on camrl.make envs: the protocol's episode seeds, episodes
    in lock-step batches of `batch`, sums in the same order, so the doubles come out equal.
    `policy(t, episode, obs)` -> one action, or `batch_policy(obs_batch)` -> the batch's
    actions (a network agent: the same batches as the C++ protocol, so the same floats)."""
    n_envs = min(batch, episodes)
    envs = [camrl.make(name, data=data, seed=0) for _ in range(n_envs)]
    length = envs[0].episode_length
    a, b = FIGURES[name]
    sum_error = sum_reward = sum_final = fig_a = fig_b = 0.0
    initial = []
    for start in range(0, episodes, batch):
        n = min(batch, episodes - start)
        obs = [None] * n
        for i in range(n):
            obs[i], info = envs[i].reset(options={"episode_seed": camrl.eval_episode_seed(seed, start + i)})
            initial.append(info["state"])
        infos = [None] * n
        for t in range(length):
            if batch_policy is not None:
                acts = batch_policy(np.stack(obs))
            else:
                acts = [policy(t, start + i, obs[i]) for i in range(n)]
            for i in range(n):
                obs[i], r, terminated, truncated, infos[i] = envs[i].step(acts[i])
                assert (terminated or truncated) == (t == length - 1)
                sum_error += infos[i]["error"]
                sum_reward += r
        for i in range(n):
            sum_final += infos[i]["error"]
            fig_a += infos[i][a]
            fig_b += infos[i][b]
    return {
        "env": name, "split": split, "episodes": episodes,
        a: fig_a / episodes, b: fig_b / episodes,
        "mean_error": sum_error / (episodes * length),
        "mean_final_error": sum_final / episodes,
        "mean_episode_reward": sum_reward / episodes,
    }, initial


def stay(name):
    zero = np.zeros(3, np.float32) if name == "ccs-cont" else 0
    return lambda t, episode, obs: zero


def fixed_sequence(name):
    """A fixed, state-independent action per (step, episode)."""
    if name == "ccs-cont":
        return lambda t, e, obs: np.array([((7 * t + e) % 9 - 4) / 4.0, ((5 * t + 3 * e) % 7 - 3) / 3.0,
                                           ((3 * t) % 5 - 2) / 2.0], np.float32)
    n = camrl.num_actions(name)
    return lambda t, e, obs: (3 * t + t // 4 + e) % n


def assert_same(python, cpp):
    for k, v in python.items():
        assert cpp[k] == v, "%s: python %r, C++ %r" % (k, v, cpp[k])


@pytest.mark.parametrize("name", ["dcs", "ccs", "ccs-cont"])
def test_stay_from_python_equals_camrl_eval(name, data_dir, camrl_bin):
    data = camrl.load_data(data_dir, persons=TRAIN, dcs=name == "dcs", ccs=name != "dcs")
    episodes = 500 if name == "dcs" else 200  # the paper's 500 for DCS; CCS steps twice as long
    python, _ = protocol_from_python(name, data, stay(name), episodes=episodes)
    cpp = camrl_eval_json(camrl_bin, data_dir, name, "stay", episodes=episodes)
    assert cpp["agent"] == "stay"
    assert_same(python, cpp)
    # camrl.evaluate runs the same C++ protocol in-process: every figure, exactly.
    r = camrl.evaluate(name, "stay", data=data_dir, persons_train=TRAIN, episodes=episodes)
    assert dict(r) == cpp


@pytest.mark.parametrize("name", ["dcs", "ccs", "ccs-cont"])
def test_fixed_sequence_from_python_equals_the_cpp_protocol(name, data_dir):
    data = camrl.load_data(data_dir, persons=TRAIN, dcs=name == "dcs", ccs=name != "dcs")
    episodes, batch = 150, 100  # two batches, the second one partial
    policy = fixed_sequence(name)
    python, initial = protocol_from_python(name, data, policy, episodes, batch=batch)
    length = camrl.make(name, data=data, seed=0).episode_length

    calls = [0]

    def agent(obs):  # the C++ protocol calls it once per step of each batch
        k = calls[0]
        calls[0] += 1
        t, start = k % length, (k // length) * batch
        assert obs.shape == (min(batch, episodes - start), 64, 64, 3) and obs.dtype == np.uint8
        acts = [policy(t, start + i, None) for i in range(obs.shape[0])]
        return np.stack(acts) if name == "ccs-cont" else np.array(acts)

    r = camrl.evaluate(name, agent, data=data, episodes=episodes, batch=batch)
    assert calls[0] == 2 * length
    assert r["agent"] == "python"
    assert_same(python, r)
    assert r.initial_states == initial


@pytest.mark.parametrize("name", ["dcs", "ccs"])
def test_oracle_and_test_split_equal_camrl_eval(name, data_dir, camrl_bin):
    cpp = camrl_eval_json(camrl_bin, data_dir, name, "oracle", split="test", episodes=100)
    r = camrl.evaluate(name, "oracle", data=data_dir, split="test", persons_test=TEST, episodes=100)
    assert dict(r) == cpp
    assert "split test (persons 04)" in r.table


def test_eval_episode_seeds_are_the_protocols(data_dir):
    r = camrl.evaluate("dcs", "stay", data=data_dir, persons=TRAIN, episodes=5, seed=7)
    env = camrl.make("dcs", data=data_dir, persons=TRAIN, seed=0)
    for k in range(5):
        _, info = env.reset(options={"episode_seed": camrl.eval_episode_seed(7, k)})
        assert info["state"] == r.initial_states[k]
        assert r.final_states[k]["tilt"] == info["state"]["tilt"]  # Stay never moves

"""camrl for Python: the camera-drone simulators of Passalis & Tefas 2019 (DCS, CCS, CCS
continuous), their greedy network agents and the paper's evaluation protocol, from the same
C++ that ``build/bin/camrl`` runs.

    import camrl
    env = camrl.make("dcs", data="/path/to/hpid", split="train", reward="hint", seed=0)
    obs, info = env.reset()                   # obs: (64, 64, 3) uint8, BGR
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

    vec = camrl.make_vec("ccs", num_envs=64, data=DIR, seed=0)   # one C++ call per step
    agent = camrl.Agent.load("runs/x/best.ckpt")                 # agent.act(obs)
    print(camrl.evaluate("dcs", agent, data=DIR, split="test"))  # the camrl eval table

Importing needs no numpy; making arrays (reset, step, spaces) does.
"""

from . import _camrl
from ._camrl import Data, eval_episode_seed, isa, pattern_data, synthesize
from ._envs import ENV_NAMES, GYMNASIUM_IDS, CamrlEnv, CamrlVecEnv, load_data, make, make_vec
from ._agents import BUILTIN_AGENTS, DEFAULT_EVAL_SEED, Agent, EvalResult, evaluate
from . import spaces

__version__ = "0.1.0"

CHANNEL_ORDER = "BGR"
CHANNEL_MEAN_BGR = _camrl.CHANNEL_MEAN_BGR


def num_actions(name):
    """5 for dcs, 7 for ccs, 0 for ccs-cont (which takes 3 floats in [-1, 1])."""
    return _camrl.num_discrete_actions(name)


__all__ = [
    "Agent", "BUILTIN_AGENTS", "CHANNEL_MEAN_BGR", "CHANNEL_ORDER", "CamrlEnv", "CamrlVecEnv", "DEFAULT_EVAL_SEED",
    "Data", "ENV_NAMES", "EvalResult", "GYMNASIUM_IDS", "eval_episode_seed", "evaluate", "load_data", "make", "make_vec",
    "isa", "num_actions", "pattern_data", "spaces", "synthesize",
]

"""Greedy agents from camrl checkpoints, and the paper's evaluation protocol."""

import os

from . import _camrl
from . import _envs
from ._envs import _check_name, _need_numpy, _options, _resolve_data, _seed

DEFAULT_EVAL_SEED = _camrl.DEFAULT_EVAL_SEED
BUILTIN_AGENTS = ("stay", "oracle")


class Agent:
    """A greedy agent in C++ (learner/network_agents): the same classes ``camrl eval``
    and the learner's own evaluation use, so a checkpoint acts here exactly as it did there.

    ``act(obs)``: ``obs`` a uint8 BGR frame (64, 64, 3) -> one action (an int, or a float32
    array of 3 for ccs-cont); a batch (N, 64, 64, 3) -> N actions (int64 array, or (N, 3)
    float32). The network runs without the GIL, one call at a time per agent.
    """

    def __init__(self, impl):
        self._impl = impl

    @classmethod
    def load(cls, checkpoint, env=None, network=None):
        """Loads a learner checkpoint (a run's ``best.ckpt`` or ``ckpt-<step>.pb``; DDQN -> a
        Q-network agent, DDPG -> the deterministic actor) or a ``camrl train-pose`` one.
        ``env`` defaults to what the checkpoint fits (DDQN: dcs for 5 outputs, ccs for 7;
        DDPG: ccs-cont; pose: dcs). ``network``: ``"online"``, ``"target"`` or ``"ema"``
        (default: the one the checkpoint names, as ``camrl eval --network``).
        FileNotFoundError for a missing file, ValueError for a corrupt or unfitting one."""
        if env is not None:
            _check_name(env)
        return cls(_camrl.load_agent(os.fspath(checkpoint), env or "", network or ""))

    @classmethod
    def builtin(cls, name, env):
        """``"stay"`` (the paper's Stay baseline) or ``"oracle"`` (reads the true state, so
        it acts only inside :func:`evaluate`)."""
        _check_name(env)
        return cls(_camrl.builtin_agent(name, env))

    @property
    def name(self):
        return self._impl.name

    @property
    def env(self):
        """The env kind the agent acts in."""
        return self._impl.env

    @property
    def checkpoint(self):
        return self._impl.source

    def act(self, obs):
        if not _envs._numpy_ok:
            _need_numpy()
        return self._impl.act(obs)

    __call__ = act

    def __repr__(self):
        return "<camrl.Agent %s for %s from %s>" % (self.name, self.env, self.checkpoint)


class EvalResult(dict):
    """The figures of ``camrl eval --json`` (same keys, same values), plus ``table`` (its
    printed table) and the per-episode ``initial_states`` / ``final_states``."""

    def __init__(self, raw):
        raw = dict(raw)
        self.table = raw.pop("table")
        self.json = raw.pop("json")
        self.initial_states = raw.pop("initial_states")
        self.final_states = raw.pop("final_states")
        super().__init__(raw)

    def __str__(self):
        return self.table


def evaluate(env, agent, data=None, split="train", episodes=500, seed=DEFAULT_EVAL_SEED, *, batch=100,
             reward="hint", e_thres=0.2, a_p=0.5, a_r=0.2, persons=None, persons_train=None,
             persons_test=None, face_centre="box", episode_length=None, name=None):
    """The paper's evaluation protocol (common/env/evaluate.cc, what ``camrl eval`` runs):
    ``episodes`` episodes from fixed initial states (a function of ``seed`` and the episode
    number only), the agent greedy, the figures taken from the final states.

    ``agent``: a :class:`Agent`, ``"stay"`` / ``"oracle"``, an object with ``act(obs)`` or a
    callable ``f(obs) -> actions``, called with a batch of up to ``batch`` observations
    (uint8 BGR, (n, 64, 64, 3), a fresh array) once per step, returning n ints (dcs, ccs)
    or an (n, 3) float array (ccs-cont). Returns an :class:`EvalResult`; the same arguments
    give the same figures as ``camrl eval --env ENV --split SPLIT --episodes N --seed S``.
    An exception the callable raises propagates as it was; Ctrl-C stops a C++ agent's run.
    """
    _check_name(env)
    _need_numpy()
    if isinstance(agent, str):
        if agent not in BUILTIN_AGENTS:
            raise ValueError("agent %r: the built-in agents are %s; load a checkpoint with camrl.Agent.load"
                             % (agent, ", ".join(BUILTIN_AGENTS)))
        agent = Agent.builtin(agent, env)
    if isinstance(agent, Agent):
        impl = agent._impl
    elif callable(getattr(agent, "act", None)):
        impl = agent.act
    elif callable(agent):
        impl = agent
    else:
        raise TypeError("agent: expected a camrl.Agent, 'stay', 'oracle', an object with act(obs) or a callable")
    options = _options(reward, e_thres, a_p, a_r, episode_length, 1.0, False)
    seed = _seed(seed)
    data = _resolve_data(env, data, split, persons, persons_train, persons_test, face_centre)
    label = "%s (persons %s)" % (split, _camrl.format_persons(data.persons))
    raw = _camrl.evaluate(env, data, impl, name or "", options, int(episodes), seed, int(batch), split, label)
    return EvalResult(raw)

"""The simulators in the Gymnasium API: :func:`make` (one env) and :func:`make_vec` (N envs
stepped together in one C++ call, writing into buffers the C++ side owns)."""

import os
import random
import sys

from . import _camrl
from . import spaces as _spaces

try:  # only for isinstance(env, gymnasium.Env) and its wrappers; never required
    import gymnasium as _gymnasium
    _EnvBase = _gymnasium.Env
except Exception:
    _gymnasium = None
    _EnvBase = object

ENV_NAMES = ("dcs", "ccs", "ccs-cont")
_SPLITS = ("train", "test")


_numpy_ok = False


def _need_numpy():
    """numpy is needed from the first observation on; says so clearly when it is missing."""
    global _numpy_ok
    if not _numpy_ok:
        try:
            import numpy  # noqa: F401
        except ImportError as e:
            raise ImportError(
                "camrl: observations are numpy arrays, and numpy is not installed for %s (Python %s); use "
                "/usr/bin/python3 (deploy/setup.sh installs python3-numpy) or install numpy for this interpreter"
                % (sys.executable, sys.version.split()[0])) from e
        _numpy_ok = True


def _persons_text(persons):
    if isinstance(persons, str):
        return persons
    if isinstance(persons, int):
        return str(persons)
    return ",".join(str(int(p)) for p in persons)


def load_data(root, split="train", *, persons=None, persons_train=None, persons_test=None,
              dcs=True, ccs=True, face_centre="box"):
    """Loads the simulator images of one split from an HPID-layout directory, once, to share
    between envs (``make(..., data=camrl.load_data(DIR))``).

    ``persons`` (e.g. ``"01-10"``, ``[1, 2, 3]``) are the split's persons; or, as for
    ``camrl eval``, ``persons_train`` (default ``"01-10"``) with split ``"train"`` and
    ``persons_test`` (default ``"11-15"``) with split ``"test"``; the other split's option is
    a ValueError, as in ``camrl eval``. ``dcs`` / ``ccs`` say which
    images to prepare (DCS face crops, CCS scenes); ``face_centre`` is ``"box"`` or ``"code"``.
    A missing directory raises FileNotFoundError; a directory without those persons, or
    with a bad file, ValueError naming it.
    """
    if split not in _SPLITS:
        raise ValueError("split must be 'train' or 'test', got %r" % (split,))
    # As `camrl eval`: a persons option of the other split is a mistake, not ignored.
    other, other_name = (persons_test, "test") if split == "train" else (persons_train, "train")
    if other is not None:
        raise ValueError("persons_%s has no effect with split %r; give persons_%s" % (other_name, split, split))
    mine = persons_train if split == "train" else persons_test
    if persons is not None and mine is not None:
        raise ValueError("give persons or persons_%s, not both" % split)
    if persons is None:
        persons = mine if mine is not None else ("01-10" if split == "train" else "11-15")
    return _camrl.load_data(os.fspath(root), _persons_text(persons), bool(dcs), bool(ccs), face_centre)


def _check_name(name):
    if name not in ENV_NAMES:
        raise ValueError("unknown env %r (expected one of: %s)" % (name, ", ".join(ENV_NAMES)))


def _resolve_data(name, data, split, persons, persons_train, persons_test, face_centre):
    if isinstance(data, _camrl.Data):
        return data
    if data is None:
        raise ValueError("data=: an HPID-layout directory (`camrl dataset synth --out DIR` or "
                         "camrl.synthesize(DIR) writes the synthetic one) or camrl.load_data(DIR)")
    dcs = name == "dcs"
    return load_data(data, split, persons=persons, persons_train=persons_train, persons_test=persons_test,
                     dcs=dcs, ccs=not dcs, face_centre=face_centre)


def _options(reward, e_thres, a_p, a_r, episode_length, action_bound, round_to_nearest):
    return _camrl.make_options(reward, float(e_thres), float(a_p), float(a_r),
                               0 if episode_length is None else int(episode_length), float(action_bound),
                               bool(round_to_nearest))


def _seed(seed, what="seed"):
    if seed is None:
        return random.SystemRandom().getrandbits(64)
    if isinstance(seed, bool) or not hasattr(seed, "__index__"):
        raise TypeError("%s must be an int, got %r" % (what, seed))
    seed = seed.__index__()
    if seed < 0 or seed >= 1 << 64:
        raise ValueError("%s must be in [0, 2**64), got %d" % (what, seed))
    return seed


def _terminate_at_end(episode_end):
    if episode_end not in ("truncated", "terminated"):
        raise ValueError("episode_end must be 'truncated' (Gymnasium's time limit) or 'terminated' "
                         "(as camrl's learner stores it), got %r" % (episode_end,))
    return episode_end == "terminated"


def _action_space(name, action_bound, seed=None):
    n = _camrl.num_discrete_actions(name)
    if n:
        return _spaces.discrete(n, seed=seed)
    import numpy as np
    dims = _camrl.continuous_action_dims(name)
    return _spaces.box(-action_bound, action_bound, (dims,), np.float32, seed=seed)


def _observation_space(seed=None):
    import numpy as np
    side, ch = _camrl.FRAME_SIDE, _camrl.FRAME_CHANNELS
    return _spaces.box(0, 255, (side, side, ch), np.uint8, seed=seed)


class CamrlEnv(_EnvBase):
    """One simulator (DCS, CCS, CCS continuous) with the Gymnasium ``Env`` API.

    Observation: the 64x64x3 uint8 frame in **BGR** channel order (OpenCV's, what camrl's
    networks and checkpoints take), HWC; ``obs[..., ::-1]`` is RGB, and
    ``render()`` (render_mode ``"rgb_array"``) returns RGB. Each call returns a fresh array.

    Episodes have a fixed length (50 DCS, 100 CCS); the last step reports
    ``truncated=True`` (a time limit), or ``terminated=True`` with
    ``episode_end="terminated"`` (how camrl's learner and the paper's keras-rl treat it).

    ``info``: ``error`` (the paper's e_t in [0, 1]), the evaluation protocol's figures for
    the current state (``tilt_error_deg``/``pan_error_deg`` for DCS,
    ``position_error_px``/``zoom_error_px`` for CCS; the protocol averages them over the final
    states), ``step``, ``episode_seed`` and ``state`` (the true state: subject, tilt, pan, and
    for CCS the window cx, cy, z and the face centre fx, fy).

    ``reset(seed=S)`` restarts the stream of episode seeds (the initial state of an episode is
    a function of its episode seed alone); ``reset(options={"episode_seed": k})`` starts
    exactly the episode of seed ``k``, e.g. ``camrl.eval_episode_seed(seed, i)``, the
    evaluation protocol's episode ``i``.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(self, name, data, *, split="train", reward="hint", seed=None, persons=None,
                 persons_train=None, persons_test=None, episode_length=None, e_thres=0.2, a_p=0.5,
                 a_r=0.2, face_centre="box", action_bound=1.0, round_to_nearest=False,
                 episode_end="truncated", render_mode=None):
        _check_name(name)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError("render_mode must be None or 'rgb_array', got %r" % (render_mode,))
        options = _options(reward, e_thres, a_p, a_r, episode_length, action_bound, round_to_nearest)
        terminate = _terminate_at_end(episode_end)
        seed = _seed(seed)
        self.data = _resolve_data(name, data, split, persons, persons_train, persons_test, face_centre)
        self._env = _camrl.Env(name, self.data, options, seed, terminate)
        self.name = name
        self.render_mode = render_mode
        self.reward_range = (float("-inf"), float("inf"))
        self.spec = None
        self._action_bound = float(action_bound)
        self._action_space = None
        self._observation_space = None

    # Made on first use, so that `import camrl` and make() need no numpy.
    @property
    def action_space(self):
        if self._action_space is None:
            self._action_space = _action_space(self.name, self._action_bound)
        return self._action_space

    @action_space.setter
    def action_space(self, space):
        self._action_space = space

    @property
    def observation_space(self):
        if self._observation_space is None:
            self._observation_space = _observation_space()
        return self._observation_space

    @observation_space.setter
    def observation_space(self, space):
        self._observation_space = space

    @property
    def episode_length(self):
        return self._env.episode_length

    @property
    def state(self):
        """The true state (a dict), as ``info["state"]``."""
        return self._env.state()

    @property
    def unwrapped(self):
        return self

    def reset(self, *, seed=None, options=None):
        episode_seed = None
        if options:
            unknown = set(options) - {"episode_seed"}
            if unknown:
                raise ValueError("reset options: unknown %s (known: episode_seed)" % sorted(unknown))
            if options.get("episode_seed") is not None:
                episode_seed = _seed(options["episode_seed"], "episode_seed")
        if not _numpy_ok:
            _need_numpy()
        if seed is not None:
            seed = _seed(seed)
            if _gymnasium is not None:
                super().reset(seed=seed)  # seeds self.np_random, as Gymnasium's env checker expects
            else:
                self._np_random, self._np_random_seed = None, seed
        return self._env.reset(seed, episode_seed)

    if _gymnasium is None:
        @property
        def np_random(self):
            """A numpy Generator seeded by the last reset(seed=...) (for the caller's own draws;
            the simulator's randomness is its episode seeds)."""
            if getattr(self, "_np_random", None) is None:
                import numpy as np
                self._np_random = np.random.default_rng(getattr(self, "_np_random_seed", None))
            return self._np_random

    def step(self, action):
        return self._env.step(action)

    def render(self):
        if self.render_mode == "rgb_array":
            return self._env.frame(True)
        return None

    def close(self):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def __repr__(self):
        return "<CamrlEnv %s %r>" % (self.name, self.data)

    __str__ = __repr__


class CamrlVecEnv:
    """``num_envs`` copies of one simulator, stepped together in one C++ call with the GIL
    released, with Gymnasium's vector API (same-step autoreset, as Gymnasium 0.29 and
    EnvPool: a step that ends an episode returns the next episode's first observation and
    puts the last one in ``infos["final_obs"]``, valid where ``infos["_final_obs"]``).

    Every array returned (``obs``, ``rewards``, ``terminated``, ``truncated`` and the arrays
    in ``infos``) is a numpy view of a buffer the C++ env owns: no copies; the next
    reset()/step() overwrites it in place. Copy what you keep (``obs.copy()``).

    ``tensors=True`` also fills ``self.tensors``: the frames as float32 minus the channel
    mean (what camrl's networks compute on), in the same step.

    Env ``i`` draws its episodes from the stream of seed ``seed + i``: it replays exactly
    ``camrl.make(name, ..., seed=seed + i)`` given the same actions.
    """

    metadata = {"autoreset_mode": "same-step"}

    def __init__(self, name, data, num_envs, *, split="train", reward="hint", seed=None, persons=None,
                 persons_train=None, persons_test=None, episode_length=None, e_thres=0.2, a_p=0.5,
                 a_r=0.2, face_centre="box", action_bound=1.0, round_to_nearest=False,
                 episode_end="truncated", tensors=False):
        _check_name(name)
        options = _options(reward, e_thres, a_p, a_r, episode_length, action_bound, round_to_nearest)
        terminate = _terminate_at_end(episode_end)
        seed = _seed(seed)
        if isinstance(num_envs, bool) or not hasattr(num_envs, "__index__"):
            raise TypeError("num_envs must be an int, got %r" % (num_envs,))
        self.data = _resolve_data(name, data, split, persons, persons_train, persons_test, face_centre)
        self._vec = _camrl.VecEnv(name, self.data, options, num_envs.__index__(), seed, bool(tensors), terminate)
        self.name = name
        self.num_envs = self._vec.num_envs
        self._action_bound = float(action_bound)
        self._spaces = None
        self._views = None  # made at the first reset (numpy is imported then)
        self.closed = False

    def _make_views(self):
        v = self._vec.views()
        self.obs = v["obs"]
        self.final_obs = v["final_obs"]
        self.tensors = v.get("tensors")
        self.rewards = v["rewards"]
        self.terminated = v["terminated"]
        self.truncated = v["truncated"]
        figures = ("tilt_error_deg", "pan_error_deg") if self.name == "dcs" else ("position_error_px",
                                                                                   "zoom_error_px")
        self._reset_infos = {"error": v["errors"], "step": v["step"], "subject": v["subject"]}
        for k in figures:
            self._reset_infos[k] = v[k]
        self._step_infos = dict(self._reset_infos, final_obs=v["final_obs"], _final_obs=v["done"])
        self._views = v

    def _make_spaces(self):
        single_action = _action_space(self.name, self._action_bound)
        n = _camrl.num_discrete_actions(self.name)
        if n:
            batch_action = _spaces.multi_discrete([n] * self.num_envs)
        else:
            import numpy as np
            batch_action = _spaces.box(-self._action_bound, self._action_bound,
                                       (self.num_envs, _camrl.continuous_action_dims(self.name)), np.float32)
        import numpy as np
        side, ch = _camrl.FRAME_SIDE, _camrl.FRAME_CHANNELS
        self._spaces = (single_action, batch_action, _observation_space(),
                        _spaces.box(0, 255, (self.num_envs, side, side, ch), np.uint8))

    def _space(self, i):
        # Made on first use, as the views are: the spaces need numpy, imported then.
        if self._spaces is None:
            self._make_spaces()
        return self._spaces[i]

    @property
    def single_action_space(self):
        return self._space(0)

    @property
    def action_space(self):
        return self._space(1)

    @property
    def single_observation_space(self):
        return self._space(2)

    @property
    def observation_space(self):
        return self._space(3)

    @property
    def episode_length(self):
        return self._vec.episode_length

    @property
    def unwrapped(self):
        return self

    def state(self, i):
        """The true state of env ``i`` (a dict, as CamrlEnv's ``info["state"]``)."""
        return self._vec.state(i)

    def reset(self, *, seed=None, options=None):
        """Starts a new episode in every env; ``seed`` restarts env i's stream at seed + i."""
        if options:
            raise ValueError("reset options: none are known to the vector env")
        if self._views is None:
            _need_numpy()
            self._make_views()
        self._vec.reset(None if seed is None else _seed(seed))
        return self.obs, dict(self._reset_infos)

    def step(self, actions):
        """``actions``: ``num_envs`` ints (dcs, ccs) or a (num_envs, 3) float array (ccs-cont)."""
        if self._views is None:
            raise RuntimeError("step() before reset(): call reset() first")
        self._vec.step(actions)
        return self.obs, self.rewards, self.terminated, self.truncated, dict(self._step_infos)

    def close(self):
        self.closed = True

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def __repr__(self):
        return "<CamrlVecEnv %s x%d %r>" % (self.name, self.num_envs, self.data)


GYMNASIUM_IDS = {"camrl/DCS-v0": "dcs", "camrl/CCS-v0": "ccs", "camrl/CCSCont-v0": "ccs-cont"}


def _register_with_gymnasium():
    """With gymnasium importable: gymnasium.make("camrl/DCS-v0", data=DIR, ...) and the rest."""
    if _gymnasium is None:
        return
    try:
        for gym_id, name in GYMNASIUM_IDS.items():
            if gym_id not in _gymnasium.registry:
                _gymnasium.register(id=gym_id, entry_point="camrl._envs:CamrlEnv", kwargs={"name": name})
    except Exception:  # another gymnasium API: the envs still work without the registry
        pass


_register_with_gymnasium()


def make(name, data=None, split="train", reward="hint", seed=None, **kwargs):
    """One environment: ``name`` is ``"dcs"``, ``"ccs"`` or ``"ccs-cont"``; ``data`` an
    HPID-layout directory (or a :func:`load_data` result); see :class:`CamrlEnv` for the rest
    (persons, episode_length, e_thres, a_p, a_r, face_centre, action_bound, episode_end,
    render_mode)."""
    return CamrlEnv(name, data, split=split, reward=reward, seed=seed, **kwargs)


def make_vec(name, num_envs=8, data=None, split="train", reward="hint", seed=None, **kwargs):
    """``num_envs`` environments stepped together (see :class:`CamrlVecEnv`)."""
    return CamrlVecEnv(name, data, num_envs, split=split, reward=reward, seed=seed, **kwargs)

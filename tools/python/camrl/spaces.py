"""Action and observation spaces described as Gymnasium describes them.

When ``gymnasium`` is importable, :func:`discrete`, :func:`box` and :func:`multi_discrete`
return its own classes; otherwise these small stand-ins, with the same attributes
(``n``/``start``, ``low``/``high``/``shape``/``dtype``, ``nvec``) and ``sample()``,
``contains()``, ``seed()``. numpy is imported when a space is made, not before.
"""

import importlib


def _gym_spaces():
    try:
        return importlib.import_module("gymnasium.spaces")
    except Exception:  # absent or broken: the stand-ins below serve
        return None


def _np():
    import numpy
    return numpy


class Space:
    """What every stand-in space has: shape, dtype, a seedable ``np_random``."""

    def __init__(self, shape, dtype, seed=None):
        self.shape = tuple(shape)
        self.dtype = _np().dtype(dtype)
        self._np_random = None
        if seed is not None:
            self.seed(seed)

    @property
    def np_random(self):
        if self._np_random is None:
            self.seed()
        return self._np_random

    def seed(self, seed=None):
        self._np_random = _np().random.default_rng(seed)
        return [seed]

    def __contains__(self, x):
        return self.contains(x)


class Discrete(Space):
    """{start, ..., start + n - 1}, as ``gymnasium.spaces.Discrete``."""

    def __init__(self, n, seed=None, start=0):
        if int(n) < 1:
            raise ValueError("Discrete needs n >= 1, got %r" % (n,))
        self.n = _np().int64(n)
        self.start = _np().int64(start)
        super().__init__((), _np().int64, seed)

    def sample(self, mask=None):
        if mask is not None:
            choices = _np().flatnonzero(_np().asarray(mask, dtype=_np().int8))
            if choices.size == 0:
                return self.start
            return self.start + _np().int64(self.np_random.choice(choices))
        return self.start + _np().int64(self.np_random.integers(self.n))

    def contains(self, x):
        np = _np()
        if isinstance(x, (int, np.integer)) and not isinstance(x, bool):
            v = int(x)
        elif isinstance(x, np.ndarray) and x.shape == () and x.dtype.kind in "iu":
            v = int(x)
        else:
            return False
        return int(self.start) <= v < int(self.start + self.n)

    def __repr__(self):
        return "Discrete(%d)" % self.n if self.start == 0 else "Discrete(%d, start=%d)" % (self.n, self.start)

    def __eq__(self, other):
        return isinstance(other, Discrete) and self.n == other.n and self.start == other.start


class MultiDiscrete(Space):
    """Independent discrete values, as ``gymnasium.spaces.MultiDiscrete`` (a batch of actions)."""

    def __init__(self, nvec, dtype="int64", seed=None):
        self.nvec = _np().asarray(nvec, dtype=dtype)
        super().__init__(self.nvec.shape, dtype, seed)

    def sample(self, mask=None):
        return (self.np_random.random(self.nvec.shape) * self.nvec).astype(self.dtype)

    def contains(self, x):
        np = _np()
        x = np.asarray(x)
        return (x.shape == self.shape and x.dtype.kind in "iu"
                and bool(np.all(x >= 0)) and bool(np.all(x < self.nvec)))

    def __repr__(self):
        return "MultiDiscrete(%s)" % (self.nvec,)

    def __eq__(self, other):
        return isinstance(other, MultiDiscrete) and _np().array_equal(self.nvec, other.nvec)


class Box(Space):
    """A box in R^n (or in the integers for an integer dtype), as ``gymnasium.spaces.Box``."""

    def __init__(self, low, high, shape=None, dtype="float32", seed=None):
        np = _np()
        dtype = np.dtype(dtype)
        if shape is None:
            shape = np.broadcast(np.asarray(low), np.asarray(high)).shape
        shape = tuple(int(s) for s in shape)
        self.low = np.full(shape, low, dtype=dtype) if np.isscalar(low) else np.asarray(low, dtype=dtype)
        self.high = np.full(shape, high, dtype=dtype) if np.isscalar(high) else np.asarray(high, dtype=dtype)
        if self.low.shape != shape or self.high.shape != shape:
            raise ValueError("Box: low %s / high %s do not match shape %s" % (self.low.shape, self.high.shape, shape))
        super().__init__(shape, dtype, seed)

    def sample(self, mask=None):
        np = _np()
        if self.dtype.kind in "iu":
            return self.np_random.integers(self.low.astype(np.int64), self.high.astype(np.int64) + 1,
                                           size=self.shape).astype(self.dtype)
        return self.np_random.uniform(self.low, self.high, size=self.shape).astype(self.dtype)

    def contains(self, x):
        np = _np()
        if not isinstance(x, np.ndarray):
            try:
                x = np.asarray(x, dtype=self.dtype)
            except (ValueError, TypeError):
                return False
        return (x.shape == self.shape and np.can_cast(x.dtype, self.dtype)
                and bool(np.all(x >= self.low)) and bool(np.all(x <= self.high)))

    def __repr__(self):
        lo, hi = self.low.min(), self.high.max()
        if (self.low == lo).all() and (self.high == hi).all():
            return "Box(%s, %s, %s, %s)" % (lo, hi, self.shape, self.dtype)
        return "Box(%s, %s, %s, %s)" % (self.low, self.high, self.shape, self.dtype)

    def __eq__(self, other):
        np = _np()
        return (isinstance(other, Box) and self.shape == other.shape and self.dtype == other.dtype
                and np.array_equal(self.low, other.low) and np.array_equal(self.high, other.high))


def discrete(n, seed=None):
    gym = _gym_spaces()
    return gym.Discrete(n, seed=seed) if gym else Discrete(n, seed=seed)


def multi_discrete(nvec, seed=None):
    gym = _gym_spaces()
    return gym.MultiDiscrete(nvec, seed=seed) if gym else MultiDiscrete(nvec, seed=seed)


def box(low, high, shape, dtype, seed=None):
    gym = _gym_spaces()
    return gym.Box(low, high, shape, dtype, seed=seed) if gym else Box(low, high, shape, dtype, seed=seed)

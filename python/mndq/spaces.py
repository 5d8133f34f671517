"""The spaces of mndq's environments, as plain objects with Gymnasium's attributes.

Gymnasium is not packaged for Debian, so mndq does not depend on it; these carry what code
written for it reads (n, shape, dtype, low, high, sample(), contains(), seed()).
"""
import numpy as np


class Discrete:
    """Actions 0 … n-1 (gymnasium.spaces.Discrete)."""

    def __init__(self, n, seed=None):
        self.n = int(n)
        self.shape = ()
        self.dtype = np.dtype(np.int64)
        self.start = 0
        self.seed(seed)

    def seed(self, seed=None):
        self.np_random = np.random.default_rng(seed)
        return [seed]

    def sample(self):
        return int(self.np_random.integers(self.n))

    def contains(self, x):
        """An int (numpy's, or a 0-d integer array, too; not a bool or a float) in range."""
        if isinstance(x, np.ndarray) and x.shape == () and np.issubdtype(x.dtype, np.integer):
            x = int(x)
        if isinstance(x, bool) or not isinstance(x, (int, np.integer)):
            return False
        return 0 <= int(x) < self.n

    __contains__ = contains

    def __repr__(self):
        return f"Discrete({self.n})"

    def __eq__(self, other):
        return isinstance(other, Discrete) and other.n == self.n


class MultiDiscrete:
    """One Discrete(nvec[i]) per sub-environment (gymnasium.spaces.MultiDiscrete)."""

    def __init__(self, nvec, seed=None):
        self.nvec = np.asarray(nvec, dtype=np.int64)
        self.shape = self.nvec.shape
        self.dtype = np.dtype(np.int64)
        self.seed(seed)

    def seed(self, seed=None):
        self.np_random = np.random.default_rng(seed)
        return [seed]

    def sample(self):
        return self.np_random.integers(self.nvec).astype(np.int64)

    def contains(self, x):
        x = np.asarray(x)
        return (x.shape == self.shape and np.issubdtype(x.dtype, np.integer)
                and bool(np.all((x >= 0) & (x < self.nvec))))

    __contains__ = contains

    def __repr__(self):
        return f"MultiDiscrete({self.nvec.tolist()})"


class Box:
    """Integer or real arrays between low and high (gymnasium.spaces.Box); `names` labels the
    last axis (mndq.OBS_FIELDS for the observations)."""

    def __init__(self, low, high, dtype=np.int32, names=None, seed=None):
        self.dtype = np.dtype(dtype)
        self.low = np.asarray(low, dtype=self.dtype)
        self.high = np.asarray(high, dtype=self.dtype)
        if self.low.shape != self.high.shape:
            raise ValueError(f"Box: low {self.low.shape} and high {self.high.shape} differ")
        self.shape = self.low.shape
        self.names = tuple(names) if names is not None else None
        self.seed(seed)

    def seed(self, seed=None):
        self.np_random = np.random.default_rng(seed)
        return [seed]

    def sample(self):
        if np.issubdtype(self.dtype, np.integer):
            return self.np_random.integers(self.low, self.high, endpoint=True).astype(self.dtype)
        return self.np_random.uniform(self.low, self.high).astype(self.dtype)

    def contains(self, x):
        """Of a dtype that casts safely to the box's, of its shape, within its bounds."""
        if not isinstance(x, np.ndarray):
            x = np.asarray(x, dtype=self.dtype)
        return bool(np.can_cast(x.dtype, self.dtype) and x.shape == self.shape
                    and np.all(x >= self.low) and np.all(x <= self.high))

    __contains__ = contains

    def __repr__(self):
        return f"Box({self.low.tolist()}, {self.high.tolist()}, {self.shape}, {self.dtype})"

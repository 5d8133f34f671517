"""A pure-Python twin of mndq::GridWorld, step for step.

Mirrors common/env/grid_world.cc with the pieces it stands on: the map format and its checks
(common/env/map.cc), ResolveParams (common/env/params.cc), the distance fields and the line of
sight of the terrain (common/env/distance_field.cc, terrain.cc), the tracking patrolman's bounded
search (common/env/path_search.cc), the random stream (common/util/random.h: xoshiro256** seeded
by std::seed_seq), the robot's observation (Observer in common/agent/policy.cc, with the risk
state of common/agent/risk_state.cc) and the task reward (RewardsFor in common/agent/rewards.cc).
For one map, parameters, seed and action sequence it gives what the C++ binding mndq.GridWorld
gives: the same observations, rewards and events. numpy builds only the returned observation.

  env = PureGridWorld("deploy/maps/scene2_20x20.txt", patrolman="scripted")
  obs, info = env.reset(seed=1)
  obs, reward, terminated, truncated, info = env.step(2)  # N S E W O = 0 1 2 3 4

obs (int32, 8): [cell, x, y, collected, risk, seen, dx, dy]; see PureGridWorld.
"""
import math
import os

import numpy as np

# common/env/events.h. y grows downward (row index): N is y - 1.
NORTH, SOUTH, EAST, WEST, STAY = 0, 1, 2, 3, 4
NUM_ACTIONS = 5
NUM_MOVE_ACTIONS = 4
ACTION_DX = (0, 0, 1, -1, 0)
ACTION_DY = (-1, 1, 0, 0, 0)

# common/env/map.h, params.h, distance_field.h.
MAX_MAP_CELLS = 1 << 16
MAX_PATROLMEN = 16
MAX_SENSE_RADIUS = 128
UNREACHABLE = 0xFFFF

# common/env/patrolman.h.
NO_BEHAVIOUR, PATROL, TRACK = -1, 0, 1
NUM_PATROL_BEHAVIOURS = 2
PATROL_BEHAVIOUR_NAMES = ("patrol", "track")

# common/util/random.h: Stream::kEvaluationEnvironment, what RunSetup::EvaluateWith seeds with.
STREAM_EVALUATION_ENVIRONMENT = 4

_M32 = 0xFFFFFFFF
_M64 = 0xFFFFFFFFFFFFFFFF


# ---------------------------------------------------------------------------------------------
# Random stream (common/util/random.h)


def seed_seq_generate(seeds, n):
    """std::seed_seq{seeds...}.generate(out, out + n), as [rand.util.seedseq] specifies it."""
    v = [x & _M32 for x in seeds]
    s = len(v)
    b = [0x8B8B8B8B] * n
    if n >= 623:
        t = 11
    elif n >= 68:
        t = 7
    elif n >= 39:
        t = 5
    elif n >= 7:
        t = 3
    else:
        t = (n - 1) // 2
    p = (n - t) // 2
    q = p + t
    m = max(s + 1, n)
    for k in range(m):
        x = b[k % n] ^ b[(k + p) % n] ^ b[(k - 1) % n]
        r1 = (1664525 * (x ^ (x >> 27))) & _M32
        if k == 0:
            r2 = r1 + s
        elif k <= s:
            r2 = r1 + k % n + v[k - 1]
        else:
            r2 = r1 + k % n
        r2 &= _M32
        b[(k + p) % n] = (b[(k + p) % n] + r1) & _M32
        b[(k + q) % n] = (b[(k + q) % n] + r2) & _M32
        b[k % n] = r2
    for k in range(m, m + n):
        x = (b[k % n] + b[(k + p) % n] + b[(k - 1) % n]) & _M32
        r3 = (1566083941 * (x ^ (x >> 27))) & _M32
        r4 = (r3 - k % n) & _M32
        b[(k + p) % n] ^= r3
        b[(k + q) % n] ^= r4
        b[k % n] = r4
    return b


class Rng:
    """xoshiro256** with its state filled by std::seed_seq from (seed, owner, stream)."""

    def __init__(self, seed, owner, stream):
        seed &= _M64
        words = seed_seq_generate([seed & _M32, seed >> 32, owner, stream], 8)
        self._s = [(words[2 * i] << 32) | words[2 * i + 1] for i in range(4)]
        if not any(self._s):
            self._s[0] = 1  # the one state xoshiro must avoid

    def next(self):
        s0, s1, s2, s3 = self._s
        x = (s1 * 5) & _M64
        result = ((((x << 7) | (x >> 57)) & _M64) * 9) & _M64
        t = (s1 << 17) & _M64
        s2 ^= s0
        s3 ^= s1
        s1 ^= s2
        s0 ^= s3
        s2 ^= t
        s3 = ((s3 << 45) | (s3 >> 19)) & _M64
        self._s = [s0, s1, s2, s3]
        return result

    def uniform_int(self, n):
        """Uniform in [0, n), n > 0 (Lemire's multiply-shift)."""
        return (self.next() * n) >> 64

    def uniform(self):
        """Uniform in [0, 1) with 53 random bits."""
        return (self.next() >> 11) * (1.0 / (1 << 53))

    def bernoulli(self, p):
        return self.uniform() < p


# ---------------------------------------------------------------------------------------------
# The map (common/env/map.cc)

_MAP_CHARS = frozenset("#.REPabcdefghijklmnopqrstuvwxyz")


class GridMap:
    """A W×H grid: obstacle[y·W + x] is 1 for an obstacle. Cells are (x, y) tuples."""

    def __init__(self):
        self.width = 0
        self.height = 0
        self.obstacle = []
        self.robot_start = (0, 0)
        self.exit = (0, 0)
        self.patrol_starts = []  # reading order; the exit alone when targets but no `P`
        self.targets = []  # alphabetical order of their letters
        self.target_letters = []
        self.source = ""

    def num_cells(self):
        return self.width * self.height

    def index(self, cell):
        return cell[1] * self.width + cell[0]

    def cell_at(self, index):
        return (index % self.width, index // self.width)

    def in_bounds(self, x, y):
        return 0 <= x < self.width and 0 <= y < self.height

    def is_free(self, x, y):
        return self.in_bounds(x, y) and not self.obstacle[y * self.width + x]


def _map_error(source, line, column, what):
    return ValueError(f"{source}:{line}:{column}: {what}")


def _reachable(m, start):
    """Cells reachable from `start` through free cells (4-neighbourhood)."""
    seen = [0] * m.num_cells()
    seen[m.index(start)] = 1
    queue = [start]
    for x, y in queue:
        for d in range(4):
            nx, ny = x + ACTION_DX[d], y + ACTION_DY[d]
            if m.is_free(nx, ny) and not seen[ny * m.width + nx]:
                seen[ny * m.width + nx] = 1
                queue.append((nx, ny))
    return seen


def parse_map(text, source):
    """ParseMap: `text` a str (or bytes, read as Latin-1); errors `source:line:column: what`."""
    if isinstance(text, bytes):
        text = text.decode("latin-1")
    if text.startswith("\xef\xbb\xbf"):  # a UTF-8 byte-order mark, read as Latin-1
        text = text[3:]
    elif text.startswith("\ufeff"):  # the same mark, decoded
        text = text[1:]
    rows, row_lines = [], []
    for line_no, line in enumerate(text.split("\n"), start=1):
        if line.endswith("\r"):
            line = line[:-1]
        if line.startswith(";"):
            continue
        if not line.strip(" \t"):
            continue
        # Characters first: a stray one (a trailing blank, say) is named where it stands.
        for column, ch in enumerate(line):
            if ch in _MAP_CHARS:
                continue
            shown = f"'{ch}'" if 0x20 <= ord(ch) < 0x7F else f"byte {ord(ch) & 0xFF}"
            raise _map_error(source, line_no, column + 1,
                             f"unknown character {shown} (expected # . R E P or a target a-z)")
        if rows and len(line) != len(rows[0]):
            raise _map_error(source, line_no, min(len(line), len(rows[0])) + 1,
                             f"ragged row: {len(line)} cells, but the first row has {len(rows[0])}")
        rows.append(line)
        row_lines.append(line_no)
    if not rows:
        raise _map_error(source, 1, 1, "map has no rows")

    m = GridMap()
    m.source = source
    m.width, m.height = len(rows[0]), len(rows)
    if m.num_cells() > MAX_MAP_CELLS:
        raise _map_error(source, row_lines[0], 1,
                         f"map is {m.width}x{m.height}, more than {MAX_MAP_CELLS} cells")
    m.obstacle = [0] * m.num_cells()
    robot = exit_ = None  # (cell, line, column)
    patrols = []
    targets = [None] * 26

    def place(slot, here, what):
        if slot is not None:
            raise _map_error(source, here[1], here[2],
                             f"duplicate {what} (first at {slot[1]}:{slot[2]})")
        return here

    for y, row in enumerate(rows):
        for x, ch in enumerate(row):
            here = ((x, y), row_lines[y], x + 1)
            if ch == "#":
                m.obstacle[y * m.width + x] = 1
            elif ch == ".":
                pass
            elif ch == "R":
                robot = place(robot, here, "robot start 'R'")
            elif ch == "E":
                exit_ = place(exit_, here, "exit 'E'")
            elif ch == "P":
                if len(patrols) == MAX_PATROLMEN:
                    raise _map_error(source, here[1], here[2],
                                     f"more than {MAX_PATROLMEN} patrolmen 'P'")
                patrols.append(here)
            else:
                t = ord(ch) - ord("a")
                targets[t] = place(targets[t], here, f"target '{ch}'")
    if robot is None:
        raise _map_error(source, row_lines[0], 1, "map has no robot start 'R'")
    if exit_ is None:
        raise _map_error(source, row_lines[0], 1, "map has no exit 'E'")

    m.robot_start = robot[0]
    m.exit = exit_[0]
    for t, located in enumerate(targets):
        if located is not None:
            m.targets.append(located[0])
            m.target_letters.append(chr(ord("a") + t))
    m.patrol_starts = [p[0] for p in patrols]
    if not patrols and m.targets:
        m.patrol_starts.append(exit_[0])

    reach = _reachable(m, m.robot_start)
    checks = [(located, f"target '{chr(ord('a') + t)}'")
              for t, located in enumerate(targets) if located is not None]
    checks.append((exit_, "exit 'E'"))
    checks += [(p, "patrolman start 'P'") for p in patrols]
    for located, what in checks:
        if not reach[m.index(located[0])]:
            raise _map_error(source, located[1], located[2],
                             f"{what} cannot be reached from the robot start")
    return m


def load_map_file(path):
    """LoadMapFile: reads and parses a map file (ValueError for a folder or a bad map)."""
    path = os.fspath(path)
    if os.path.isdir(path):
        raise ValueError(f"{path}: is a folder, not a file")
    with open(path, "rb") as f:
        return parse_map(f.read(), path)


# ---------------------------------------------------------------------------------------------
# Parameters (common/env/params.{h,cc})

_PARAM_CHECKS = (
    # name, check, rule (ValidateParams's, for the parameters the world reads)
    ("observation_radius", lambda v: 0 <= v <= MAX_SENSE_RADIUS,
     f"must be a number in [0, {MAX_SENSE_RADIUS}]"),
    ("sensing_range", lambda v: -1 <= v <= MAX_SENSE_RADIUS,
     f"must be in [0, {MAX_SENSE_RADIUS}] (or -1: the observation radius)"),
    ("theta_bins", lambda v: 1 <= v <= 360, "must be in [1, 360]"),
    ("p_track", lambda v: 0 <= v <= 1, "must be in [0, 1]"),
    ("patrol_epsilon", lambda v: 0 <= v <= 1, "must be in [0, 1]"),
    ("bump_reward", math.isfinite, "must be finite"),
    ("collision_reward", math.isfinite, "must be finite"),
    ("target_reward", math.isfinite, "must be finite"),
    ("exit_reward", math.isfinite, "must be finite"),
    ("step_reward", math.isfinite, "must be finite"),
    ("max_steps", lambda v: v >= 0, "must be >= 0 (0: 4·W·H)"),
)


def validate_params(params):
    """ValidateParams for the world's parameters: ValueError "--name=value: rule"."""
    for name, check, rule in _PARAM_CHECKS:
        v = params[name]
        if not check(v):
            raise ValueError(f"--{name}={float(v):g}: {rule}")


def resolve_params(params, m):
    """ResolveParams: sensing_range -1 -> floor(r_o); max_steps 0 -> 4·W·H."""
    params = dict(params)
    if params["sensing_range"] < 0:
        params["sensing_range"] = int(math.floor(params["observation_radius"]))
    if params["max_steps"] == 0:
        params["max_steps"] = 4 * m.width * m.height
    return params


# ---------------------------------------------------------------------------------------------
# Geometry (common/env/distance_field.cc, terrain.cc, path_search.cc)


def _free_neighbours(m):
    """Each cell's free 4-neighbours in N, S, E, W order (the tie order of every search)."""
    w, h = m.width, m.height
    out = []
    for c in range(m.num_cells()):
        x, y = c % w, c // w
        n = []
        if y > 0 and not m.obstacle[c - w]:
            n.append(c - w)
        if y + 1 < h and not m.obstacle[c + w]:
            n.append(c + w)
        if x + 1 < w and not m.obstacle[c + 1]:
            n.append(c + 1)
        if x > 0 and not m.obstacle[c - 1]:
            n.append(c - 1)
        out.append(tuple(n))
    return out


class DistanceField:
    """Shortest 4-connected path lengths from a set of source cells: one breadth-first search."""

    def __init__(self, m, sources, neighbours):
        self._neighbours = neighbours
        self.dist = dist = [UNREACHABLE] * m.num_cells()
        queue = []
        for s in sources:
            if m.obstacle[s] or dist[s] == 0:
                continue
            dist[s] = 0
            queue.append(s)
        for c in queue:  # the list grows while it is walked: a FIFO
            d = dist[c] + 1
            for n in neighbours[c]:
                if dist[n] == UNREACHABLE:
                    dist[n] = d
                    queue.append(n)

    def step_toward(self, frm):
        """The neighbour one step nearer the sources (ties: N, S, E, W); `frm` at a source or
        cut off. Obstacles are never nearer (their distance is UNREACHABLE), so only the free
        neighbours are looked at."""
        dist = self.dist
        best = frm
        best_dist = dist[frm]
        if best_dist == 0 or best_dist == UNREACHABLE:
            return frm
        for n in self._neighbours[frm]:
            if dist[n] < best_dist:
                best_dist = dist[n]
                best = n
        return best


def _bresenham_line(dx, dy):
    """The cells of the Bresenham line from (0, 0) to (dx, dy), as offsets. The line from a to
    b depends only on b − a (terrain.cc's BresenhamClear uses differences and signs only), so
    it is traced once per offset."""
    x = y = 0
    adx, ady = abs(dx), -abs(dy)
    sx = 1 if 0 < dx else -1
    sy = 1 if 0 < dy else -1
    err = adx + ady
    out = []
    while True:
        out.append((x, y))
        if x == dx and y == dy:
            return out
        e2 = 2 * err
        if e2 >= ady:
            err += ady
            x += sx
        if e2 <= adx:
            err += adx
            y += sy


# Largest (cells × window²) for which the sight bitmap is built up front; beyond it each query
# checks its line (the same answers). The C++ budget is 64 MB of bits (kMaxSightBitmapBytes);
# Python builds the bitmap some hundred times slower, so its budget is in pairs, set to keep
# construction under about a second.
MAX_SIGHT_BITMAP_PAIRS = 1 << 21


class Terrain:
    """What the environment knows of the map's geometry: a distance field per target and line of
    sight between cells up to `sight_radius` apart (both Bresenham lines, a→b and b→a, cross
    only free cells)."""

    def __init__(self, m, sight_radius):
        self.map = m
        self.neighbours = _free_neighbours(m)
        self.radius = r = max(0, min(sight_radius, max(m.width, m.height)))
        self.window = window = 2 * r + 1
        self.targets = [DistanceField(m, [m.index(t)], self.neighbours) for t in m.targets]
        # Per window offset bit, filled on first use: the cell-index deltas of both lines (a→b,
        # and b→a from b). A line stays within the box of its ends, so with both ends on the map
        # every cell of it is.
        self._lines = {}
        self._sight = None
        if m.num_cells() * window * window <= MAX_SIGHT_BITMAP_PAIRS:
            self._sight = self._build_sight()

    def _trace(self, a, bx, by, bit):
        """Both lines from cell a to (bx, by) (on the map) cross only free cells."""
        obstacle = self.map.obstacle
        if obstacle[by * self.map.width + bx]:
            return False
        deltas = self._lines.get(bit)
        if deltas is None:
            deltas = self._lines[bit] = self._line_deltas(bx - a % self.map.width,
                                                          by - a // self.map.width)
        for d in deltas:
            if obstacle[a + d]:
                return False
        return True

    def _line_deltas(self, dx, dy):
        w = self.map.width
        cells = set(_bresenham_line(dx, dy))
        cells.update((dx + x, dy + y) for x, y in _bresenham_line(-dx, -dy))
        return tuple(y * w + x for x, y in cells)

    def _build_sight(self):
        """The bitmap: one int per cell, bit (dy + r)·window + (dx + r) set for clear sight."""
        m, r, window = self.map, self.radius, self.window
        w, h = m.width, m.height
        sight = [0] * m.num_cells()
        for a in range(m.num_cells()):
            if m.obstacle[a]:
                continue
            ax, ay = a % w, a // w
            bits = 0
            for dy in range(max(-r, -ay), min(r, h - 1 - ay) + 1):
                for dx in range(max(-r, -ax), min(r, w - 1 - ax) + 1):
                    bit = (dy + r) * window + dx + r
                    if self._trace(a, ax + dx, ay + dy, bit):
                        bits |= 1 << bit
            sight[a] = bits
        return sight

    def line_of_sight(self, a, b):
        """Clear line of sight; False for cells further apart than the radius on either axis."""
        w = self.map.width
        dx = b % w - a % w
        dy = b // w - a // w
        r = self.radius
        if dx > r or -dx > r or dy > r or -dy > r:
            return False
        bit = (dy + r) * self.window + dx + r
        if self._sight is not None:
            return self._sight[a] >> bit & 1 == 1
        return self._trace(a, b % w, b // w, bit)


class PathSearch:
    """The tracking patrolman's bounded breadth-first search (path_search.cc): the first step of
    a shortest path from `frm` to `to` among paths of at most `limit` steps (ties: N, S, E, W).
    The C++ searches a window of (2·limit + 1)² cells around `to`; every path of at most limit
    steps stays inside it, so searching the map with the same limit gives the same answers."""

    def __init__(self, m, neighbours, limit):
        self.limit = max(0, min(limit, m.num_cells()))
        self._map = m
        self._neighbours = neighbours
        self._search = 0
        self._stamp = [0] * m.num_cells()  # the search that labelled a cell
        self._dist = [0] * m.num_cells()

    def _search_from(self, frm, to):
        """Breadth-first from `to` until `frm` is labelled: its distance, or -1."""
        m = self._map
        w = m.width
        self._search += 1
        search = self._search
        if abs(frm % w - to % w) > self.limit or abs(frm // w - to // w) > self.limit:
            return -1  # outside the C++ window: further than the limit
        if m.obstacle[frm] or m.obstacle[to]:
            return -1
        stamp, dist, neighbours, limit = self._stamp, self._dist, self._neighbours, self.limit
        stamp[to] = search
        dist[to] = 0
        if frm == to:
            return 0
        queue = [to]
        for c in queue:
            d = dist[c]
            if d == limit:
                break  # every later cell is at the limit too
            for n in neighbours[c]:
                if stamp[n] == search:
                    continue
                stamp[n] = search
                dist[n] = d + 1
                # Every cell at distance d is labelled by now: `frm`'s nearer neighbours are known.
                if n == frm:
                    return d + 1
                queue.append(n)
        return -1

    def distance(self, frm, to):
        return self._search_from(frm, to)

    def step_toward(self, frm, to):
        """The first step from `frm` toward `to`; `frm` when there, or no path within the limit."""
        d = self._search_from(frm, to)
        if d <= 0:
            return frm
        search = self._search
        for n in self._neighbours[frm]:
            if self._stamp[n] == search and self._dist[n] == d - 1:
                return n
        return frm


# ---------------------------------------------------------------------------------------------
# States (common/agent/risk_state.cc, common/env/patrolman.h)


def orientation(dx, dy):
    """Eq. (8), all eight branches; in [0, 2π)."""
    slope = math.atan(dy / dx) if dx != 0 else 0.0
    if dy == 0 and dx >= 0:
        return 0.0
    if dy > 0 and dx > 0:
        return slope
    if dy > 0 and dx == 0:
        return math.pi / 2
    if dy > 0 and dx < 0:
        return math.pi + slope
    if dy == 0 and dx < 0:
        return math.pi
    if dy < 0 and dx < 0:
        return math.pi + slope
    if dy < 0 and dx == 0:
        return 3 * math.pi / 2
    return 2 * math.pi + slope  # dy < 0, dx > 0


def theta_bin(theta, bins):
    """Sector of θ: floor((θ + w/2) / w) mod bins with w = 2π / bins."""
    width = 2 * math.pi / bins
    return int(math.floor((theta + width / 2) / width)) % bins


class RiskStates:
    """S_e = (θ, d): 0 when not seen; else 1 + θ_bin·(d_max + 1) + d, d Manhattan."""

    def __init__(self, sensing_range, theta_bins):
        self.d_max = d = sensing_range
        self.bins = theta_bins
        side = 2 * d + 1
        self._bin_of_offset = [0] * (side * side)
        for dy in range(-d, d + 1):
            for dx in range(-d, d + 1):
                self._bin_of_offset[(dy + d) * side + dx + d] = theta_bin(orientation(dx, dy),
                                                                          theta_bins)

    def count(self):
        return 1 + self.bins * (self.d_max + 1)

    def encode(self, dx, dy):
        d_max = self.d_max
        d = abs(dx) + abs(dy)
        if d > d_max:
            return 0
        theta = self._bin_of_offset[(dy + d_max) * (2 * d_max + 1) + dx + d_max]
        return 1 + theta * (d_max + 1) + d


class PatrolStates:
    """The patrolman's states: 0 (robot not seen), then one per offset robot − patrolman with
    |dx|, |dy| <= floor(r_o)."""

    def __init__(self, observation_radius):
        self.radius = int(observation_radius)

    def count(self):
        return 1 + (2 * self.radius + 1) ** 2

    def encode(self, dx, dy):
        r = self.radius
        return 1 + (dy + r) * (2 * r + 1) + (dx + r)


# ---------------------------------------------------------------------------------------------
# The world (common/env/grid_world.cc)


class PureGridWorld:
    """mndq::GridWorld in Python, with the C++ binding's interface (Gymnasium-style).

    A step: robot and patrolmen move at once. The robot moves (into an obstacle or off the map:
    a bump, it stays). Each patrolman, if it saw the robot at the start of the step (Euclidean
    distance <= r_o, line of sight), chooses to track it (one step along a shortest path to
    the robot's old cell) or to patrol (one step toward its current target, the targets in
    alphabetical order, over and over; patrolman i of n starts at target floor(i·T/n)); learned:
    greedy on the shared table Q_p (ε-random with patrol_epsilon, ties at random), scripted:
    track with probability p_track. Caught: on one cell with a patrolman after the step, or
    swapped cells with one. Entering an uncollected target collects it; entering the exit with
    all collected is success. The episode ends on success or after max_steps (being caught does
    not end it).

    obs: int32 [cell, x, y, collected, risk, seen, dx, dy]: cell = y·W + x of the robot,
    collected the bitmask of collected targets (bit i: target i, alphabetical), risk the risk
    state S_e of the sensed patrolman (0 when not seen), seen 1 when the robot's sensor sees a
    patrolman (the nearest, Manhattan, within d_max with line of sight; ties: map order), dx, dy
    its offset patrol − robot (0, 0 when not seen).
    """

    def __init__(self, map_path, observation_radius=5.0, sensing_range=-1, theta_bins=8,
                 patrolman="learned", p_track=0.8, patrol_epsilon=0.1, bump_reward=-10.0,
                 collision_reward=-10.0, target_reward=1.0, exit_reward=1.0, step_reward=0.0,
                 max_steps=0, stay_action=True):
        if patrolman not in ("learned", "scripted"):
            raise ValueError(f"--patrolman={patrolman}: must be learned or scripted")
        params = dict(observation_radius=float(observation_radius),
                      sensing_range=_as_int("sensing_range", sensing_range),
                      theta_bins=_as_int("theta_bins", theta_bins), p_track=float(p_track),
                      patrol_epsilon=float(patrol_epsilon), bump_reward=float(bump_reward),
                      collision_reward=float(collision_reward),
                      target_reward=float(target_reward), exit_reward=float(exit_reward),
                      step_reward=float(step_reward), max_steps=_as_int("max_steps", max_steps))
        validate_params(params)
        m = load_map_file(map_path)
        p = resolve_params(params, m)
        self.map = m
        self.params = p
        self.scripted = patrolman == "scripted"
        self.num_actions = NUM_ACTIONS if stay_action else NUM_MOVE_ACTIONS

        # MakeTerrain: sight as far as the patrolman sees and the robot senses.
        r_o = p["observation_radius"]
        self._terrain = Terrain(m, max(int(math.ceil(r_o)), p["sensing_range"]))
        self._r_o_squared = r_o * r_o
        self._track_search = PathSearch(m, self._terrain.neighbours, 4 * int(math.ceil(r_o)))
        self._risk_states = RiskStates(p["sensing_range"], p["theta_bins"])
        self.patrol_states = PatrolStates(r_o)
        self._patrol_values = [0.0] * (self.patrol_states.count() * NUM_PATROL_BEHAVIOURS)
        self._target_cells = [m.index(t) for t in m.targets]
        self._exit_cell = m.index(m.exit)
        self._all_targets = (1 << len(m.targets)) - 1
        self._rng = None  # seeded by the first reset (from os.urandom without a seed)
        self._reset_world()

    # -- the binding's interface --------------------------------------------------------------

    def set_patrol_values(self, q):
        """The learned patrolman's table Q_p, [s_p][b] (b 0 patrol, 1 track), copied."""
        if isinstance(q, np.ndarray):
            q = q.ravel()  # [s_p][b] as a table: its values in order, as the binding takes them
        q = [float(v) for v in q]
        if len(q) != len(self._patrol_values):
            raise ValueError(f"patrol values: {len(q)} given, {len(self._patrol_values)} expected "
                             f"({self.patrol_states.count()} states x {NUM_PATROL_BEHAVIOURS})")
        self._patrol_values = q

    def reset(self, seed=None, options=None):
        """A new episode. With `seed`, the stream becomes Rng(seed, 0, kEvaluationEnvironment)
        (RunSetup::EvaluateWith); without, it continues (the first time: seeded from
        os.urandom)."""
        del options  # accepted for the Gymnasium signature; nothing reads it
        if seed is not None:
            self._rng = Rng(_as_seed(seed), 0, STREAM_EVALUATION_ENVIRONMENT)
        elif self._rng is None:
            self._rng = Rng(int.from_bytes(os.urandom(8), "little"), 0,
                            STREAM_EVALUATION_ENVIRONMENT)
        self._reset_world()
        info = self._info(False, False, False, -1, False, False, False, False)
        return self._obs_array(), info

    def step(self, action):
        """One step: (obs, reward, terminated = success, truncated = timeout, info). ValueError
        before the first reset or for an action out of range; RuntimeError once the episode
        has ended."""
        if self._rng is None:
            raise ValueError("step() before reset(): call reset() first")
        if self._done:
            raise RuntimeError("step() after the episode ended: call reset()")
        action = int(action)
        if not 0 <= action < self.num_actions:
            raise ValueError(f"action {action}: must be in [0, {self.num_actions})")
        m = self.map
        w = m.width
        obstacle = m.obstacle
        self._steps += 1
        bump = caught = collected = entered_exit = success = timeout = False
        entered_target = -1

        old_robot = robot = self._robot
        tx = old_robot % w + ACTION_DX[action]
        ty = old_robot // w + ACTION_DY[action]
        if 0 <= tx < w and 0 <= ty < m.height and not obstacle[ty * w + tx]:
            robot = ty * w + tx
        else:
            bump = True
        self._robot = robot

        decision = (0, NO_BEHAVIOUR, 0)
        reported = -1  # the patrolman whose decision `decision` holds
        reported_distance = 0
        patrols = self._patrols
        targets = self._target_cells
        for i, old_patrol in enumerate(patrols):
            # Both move at once: the patrolman acts on where the robot was.
            state, behaviour = 0, NO_BEHAVIOUR
            if self._patrol_sees_robot(old_patrol, old_robot):
                state, behaviour = self._decide(old_patrol, old_robot)
            patrol = old_patrol
            if behaviour == TRACK:
                patrol = self._track_search.step_toward(old_patrol, old_robot)
            elif targets:
                target = self._patrol_targets[i]
                if old_patrol == targets[target]:
                    target = (target + 1) % len(targets)
                    self._patrol_targets[i] = target
                patrol = self._terrain.targets[target].step_toward(old_patrol)
            patrols[i] = patrol
            if robot == patrol or (robot == old_patrol and patrol == old_robot):
                caught = True
            if state == 0:
                continue
            # The decision reported: the seeing patrolman nearest the robot's old cell.
            distance = (abs(old_robot % w - old_patrol % w) +
                        abs(old_robot // w - old_patrol // w))
            if reported >= 0 and distance >= reported_distance:
                continue
            next_state = 0
            if self._patrol_sees_robot(patrol, robot):
                next_state = self.patrol_states.encode(robot % w - patrol % w,
                                                       robot // w - patrol // w)
            decision = (state, behaviour, next_state)
            reported = i
            reported_distance = distance
        self._patrol_decision = decision

        if robot != old_robot:
            for t, cell in enumerate(targets):
                if robot != cell:
                    continue
                entered_target = t
                collected = not (self._collected >> t & 1)
                self._collected |= 1 << t
            if robot == self._exit_cell:
                entered_exit = True
                success = self._collected == self._all_targets
        if not success and self._steps >= self.params["max_steps"]:
            timeout = True
        self._done = success or timeout

        # The robot's view (Observer::Observe, ::Approached) and the task reward (RewardsFor).
        before = self._obs
        self._obs = after = self._observe()
        approached = False
        if before[5] and after[5]:
            # The patrolman's new position relative to the robot's old cell.
            dx = after[1] + after[6] - before[1]
            dy = after[2] + after[7] - before[2]
            approached = abs(dx) + abs(dy) < abs(before[6]) + abs(before[7])
        p = self.params
        reward = (p["step_reward"] + (p["bump_reward"] if bump else 0.0) +
                  (p["collision_reward"] if caught else 0.0) +
                  (p["target_reward"] if collected else 0.0) +
                  (p["exit_reward"] if success else 0.0))
        info = self._info(bump, caught, collected, entered_target, entered_exit, success, timeout,
                          approached)
        return self._obs_array(), reward, success, timeout, info

    # -- internals ----------------------------------------------------------------------------

    def _reset_world(self):
        m = self.map
        self._robot = m.index(m.robot_start)
        n = len(m.patrol_starts)
        targets = len(self._target_cells)
        self._patrols = [m.index(c) for c in m.patrol_starts]
        self._patrol_targets = [0 if targets == 0 else i * targets // n for i in range(n)]
        self._patrol_decision = (0, NO_BEHAVIOUR, 0)
        self._collected = 0
        self._steps = 0
        self._done = False
        self._obs = self._observe()

    def _patrol_sees_robot(self, patrol, robot):
        """A patrolman at `patrol` sees a robot at `robot`: within r_o, line of sight."""
        w = self.map.width
        dx = robot % w - patrol % w
        dy = robot // w - patrol // w
        if dx * dx + dy * dy > self._r_o_squared:
            return False
        return self._terrain.line_of_sight(patrol, robot)

    def _decide(self, patrol, robot):
        """A patrolman's (state, behaviour) when it sees the robot; draws as the C++ does."""
        w = self.map.width
        state = self.patrol_states.encode(robot % w - patrol % w, robot // w - patrol // w)
        p, rng = self.params, self._rng
        if self.scripted:
            track = rng.bernoulli(p["p_track"])
        elif p["patrol_epsilon"] > 0 and rng.uniform() < p["patrol_epsilon"]:
            track = rng.bernoulli(0.5)
        else:
            q_patrol = self._patrol_values[state * NUM_PATROL_BEHAVIOURS + PATROL]
            q_track = self._patrol_values[state * NUM_PATROL_BEHAVIOURS + TRACK]
            track = q_track > q_patrol or (q_track == q_patrol and rng.bernoulli(0.5))
        return state, TRACK if track else PATROL

    def _sense_patrol(self):
        """The robot's sensor (GridWorld::SensePatrol): (dx, dy) patrol − robot of the nearest
        patrolman (Manhattan; ties: map order) within d_max with line of sight, or None."""
        w = self.map.width
        robot = self._robot
        rx, ry = robot % w, robot // w
        d_max = self.params["sensing_range"]
        best = d_max + 1
        seen = None
        for p in self._patrols:
            ox = p % w - rx
            oy = p // w - ry
            d = abs(ox) + abs(oy)
            if d >= best or not self._terrain.line_of_sight(robot, p):
                continue
            best = d
            seen = (ox, oy)
        return seen if best <= d_max else None

    def _observe(self):
        """Observer::Observe with risk monitoring: (cell, x, y, mask, risk, seen, dx, dy)."""
        w = self.map.width
        robot = self._robot
        offset = self._sense_patrol()
        if offset is None:
            return (robot, robot % w, robot // w, self._collected, 0, 0, 0, 0)
        dx, dy = offset
        return (robot, robot % w, robot // w, self._collected, self._risk_states.encode(dx, dy), 1,
                dx, dy)

    def _obs_array(self):
        return np.array(self._obs, dtype=np.int32)

    def _info(self, bump, caught, collected, entered_target, entered_exit, success, timeout,
              approached):
        m = self.map
        w = m.width
        state, behaviour, next_state = self._patrol_decision
        return {
            "bump": bump,
            "caught": caught,
            "collected": collected,
            "exit": entered_exit,
            "success": success,
            "timeout": timeout,
            "approached": approached,
            "target": m.target_letters[entered_target] if entered_target >= 0 else None,
            "steps": self._steps,
            "state": {
                "robot": (self._robot % w, self._robot // w),
                "patrols": [(p % w, p // w) for p in self._patrols],
                "collected": self._collected,
                "patrol_decision": (state, PATROL_BEHAVIOUR_NAMES[behaviour]
                                    if behaviour >= 0 else None, next_state),
            },
        }


def _as_int(name, value):
    if isinstance(value, bool) or int(value) != value:
        raise ValueError(f"--{name}={value}: must be an integer")
    return int(value)


def _as_seed(seed):
    seed = int(seed)
    if not 0 <= seed < 1 << 64:
        raise ValueError(f"seed {seed}: must be in [0, 2^64)")
    return seed

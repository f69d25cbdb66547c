"""LetterWorld: the paper's 7x7 toroidal grid with 12 letters, each on two squares.

The agent starts at the top-left corner and moves along the four cardinal directions, wrapping
around the edges. It observes the whole grid egocentrically (the agent's square is the centre):
one channel per letter plus one for the agent. The event of a step is the letter under the agent.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import lru_cache
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..errors import UserError
from . import render as draw

LETTERS = tuple("abcdefghijkl")
MOVES = np.array([(-1, 0), (0, 1), (1, 0), (0, -1)], dtype=np.int64)  # up, right, down, left
ACTION_NAMES = ("up", "right", "down", "left")
MAP_MODES = ("fixed", "fresh", "random")
EMPTY = -1


def _with_neighbours(mask: np.ndarray) -> np.ndarray:
    """A batch of boolean grids, each square or'ed with its four neighbours on the torus."""
    return (mask | np.roll(mask, 1, 1) | np.roll(mask, -1, 1)
            | np.roll(mask, 1, 2) | np.roll(mask, -1, 2))


def _flood_reach(empty: np.ndarray, start: tuple[int, int]) -> np.ndarray:
    """Squares reachable from ``start`` through empty squares on the torus, for a batch of maps."""
    reach = np.zeros_like(empty)
    reach[:, start[0], start[1]] = True
    while True:
        grown = _with_neighbours(reach)
        grown &= empty
        if (grown == reach).all():
            return reach
        reach = grown


def valid_maps(grids: np.ndarray, start: tuple[int, int] = (0, 0)) -> np.ndarray:
    """Which maps are valid: every empty square reachable from the start without stepping on a
    letter, and every letter square next to such a reachable square (so each letter can be
    reached without stepping on another letter first)."""
    empty = grids == EMPTY
    reach = _flood_reach(empty, start)
    near = _with_neighbours(reach)
    flat = lambda a: a.reshape(len(a), -1)  # noqa: E731
    return (flat(reach) == flat(empty)).all(1) & (flat(near) | flat(empty)).all(1)


def _check_fits(size: int, n_letters: int, copies: int) -> None:
    """Error unless the letters leave at least the start square empty."""
    if n_letters * copies >= size * size:
        raise UserError(f"{n_letters} letters x {copies} copies do not fit on a {size}x{size} grid "
                         f"(at most {size * size - 1} letter squares)")


def uniform_map(
    rng: np.random.Generator,
    size: int,
    n_letters: int,
    copies: int,
    start: tuple[int, int] = (0, 0),
    batch: int = 64,
    max_batches: int = 2000,
) -> np.ndarray:
    """A map drawn uniformly among valid ones, by rejection (slow: ~1% of 7x7 layouts are valid)."""
    _check_fits(size, n_letters, copies)
    cells = size * size
    placed = n_letters * copies
    start_index = start[0] * size + start[1]
    free = np.array([i for i in range(cells) if i != start_index])
    labels = np.repeat(np.arange(n_letters, dtype=np.int8), copies)
    for _ in range(max_batches):
        order = np.argsort(rng.random((batch, cells - 1)), axis=1)[:, :placed]
        grids = np.full((batch, cells), EMPTY, dtype=np.int8)
        np.put_along_axis(grids, free[order], labels[None, :], axis=1)
        boards = grids.reshape(batch, size, size)
        ok = np.flatnonzero(valid_maps(boards, start))
        if ok.size:
            return boards[ok[0]].copy()
    raise UserError(
        f"could not place {placed} letters on a {size}x{size} grid so that every square "
        f"stays reachable; use fewer letters or copies"
    )


# --- fast map generation: letters placed one at a time, keeping the map valid ----------------
# Squares are indexed r*size+c; a set of squares is a Python int bitboard (bit i = square i).
_RING = (
    (-1, 0),
    (-1, 1),
    (0, 1),
    (1, 1),
    (1, 0),
    (1, -1),
    (0, -1),
    (-1, -1),
)  # N NE E SE S SW W NW


def _ring_keeps_connected(pattern: int) -> bool:
    """For the 8 squares around a square (bit k = ``_RING[k]`` is empty): whether its empty
    4-neighbours (bits 0, 2, 4, 6) exist and are all joined through empty ring squares, so that
    turning the square into a letter cannot disconnect the empty region."""
    if pattern == 0xFF:
        return True
    first_gap = next(k for k in range(8) if not pattern >> k & 1)
    arcs, in_arc, has_orth = 0, False, False
    for j in range(1, 9):
        k = (first_gap + j) % 8
        if pattern >> k & 1:
            in_arc, has_orth = True, has_orth or k % 2 == 0
        elif in_arc:
            arcs += has_orth
            in_arc = has_orth = False
    return arcs == 1


class _Torus:
    """Neighbour tables and bitboard masks of the ``size x size`` torus."""

    def __init__(self, size: int) -> None:
        n = self.size = size
        self.cells = cells = n * n
        ring = [
            tuple((s // n + dr) % n * n + (s % n + dc) % n for dr, dc in _RING)
            for s in range(cells)
        ]
        self.orth = [tuple(sorted({ring[s][k] for k in (0, 2, 4, 6)})) for s in range(cells)]
        self.orth_mask = [sum(1 << u for u in o) for o in self.orth]
        self.ring_mask = [sum(1 << u for u in set(r)) for r in ring]
        # per square: {its ring's empty squares (bitboard): safe by the local test}; for n < 3
        # the ring squares are not distinct, so the local test is off (always the global one)
        self.locally_safe = [
            {
                sum(1 << ring[s][k] for k in range(8) if p >> k & 1): n >= 3
                and _ring_keeps_connected(p)
                for p in range(256)
            }
            for s in range(cells)
        ]
        self.full = (1 << cells) - 1
        col0 = sum(1 << (r * n) for r in range(n))
        self.col0, self.coln = col0, col0 << (n - 1)
        self.not_col0, self.not_coln = self.full & ~col0, self.full & ~(col0 << (n - 1))

    @lru_cache(maxsize=4)  # noqa: B019 - one instance per map size, alive for the process
    def others(self, start: int) -> np.ndarray:
        """Every square but ``start``, in index order."""
        return np.array([i for i in range(self.cells) if i != start])

    def joined(self, empty: int, seed: int, targets: int) -> bool:
        """Whether flooding ``empty`` from square ``seed`` (a bit) reaches all of ``targets``."""
        n, full, last, m = self.size, self.full, self.size * (self.size - 1), self.size - 1
        col0, coln, ncol0, ncoln = self.col0, self.coln, self.not_col0, self.not_coln
        reach = seed
        while True:
            grown = (
                reach
                | (((reach << n) | (reach << last)) & full)
                | (reach >> n)
                | (reach >> last)
                | ((reach << 1) & ncol0)
                | ((reach >> 1) & ncoln)
                | ((reach >> m) & col0)
                | ((reach << m) & coln)
            ) & empty
            if grown & targets == targets:
                return True
            if grown == reach:
                return False
            reach = grown


@lru_cache(maxsize=8)
def _torus(size: int) -> _Torus:
    """The (cached) tables of one board size."""
    return _Torus(size)


def _place_letters(t: _Torus, order: list[int], count: int) -> list[int] | None:
    """Turn ``count`` squares into letters, visiting ``order`` repeatedly; None if stuck.

    A square becomes a letter only if the map stays valid: it is not the last empty neighbour of
    a letter (``blocked``) and removing it keeps the empty region connected. The first pass
    accepts only squares whose 3x3 surroundings prove that (a table look-up); later passes also
    those that a flood fill over the whole board proves it for.
    """
    orth, orth_mask, ring_mask, locally_safe, joined = (
        t.orth,
        t.orth_mask,
        t.ring_mask,
        t.locally_safe,
        t.joined,
    )
    free_nb = [len(o) for o in orth]  # empty 4-neighbours of each square
    blocked = [False] * t.cells
    empty = t.full
    placed: list[int] = []
    left, todo, use_flood = count, order, False
    while True:
        skipped: list[int] = []
        skip = skipped.append
        for s in todo:
            if blocked[s]:
                skip(s)
                continue
            if not locally_safe[s][empty & ring_mask[s]]:
                if not use_flood:
                    skip(s)
                    continue
                rest = empty ^ (1 << s)
                around = rest & orth_mask[s]
                if not joined(rest, around & -around, around):
                    skip(s)
                    continue
            placed.append(s)
            left -= 1
            if not left:
                return placed
            empty ^= 1 << s
            for u in orth[s]:
                k = free_nb[u] = free_nb[u] - 1
                if k == 1 and not empty >> u & 1:  # letter u has one empty neighbour left
                    blocked[(empty & orth_mask[u]).bit_length() - 1] = True
            if free_nb[s] == 1:
                blocked[(empty & orth_mask[s]).bit_length() - 1] = True
        if use_flood and len(skipped) == len(todo):
            return None
        use_flood, todo = True, skipped


def generate_map(rng: np.random.Generator, size: int, n_letters: int, copies: int,
                 start: tuple[int, int] = (0, 0), max_tries: int = 200) -> np.ndarray:
    """A random valid map, ``(size, size)`` int8 (letter index or -1 for empty); ~60 us for 7x7.

    Letter squares are chosen one at a time in a random order, each only where the map stays
    valid (see ``valid_maps``), then the letters are shuffled over them. This is not uniform over
    valid maps (``uniform_map`` is, ~20x slower); see docs/environments.md.
    """
    _check_fits(size, n_letters, copies)
    t = _torus(size)
    start_index = start[0] * size + start[1]
    squares = t.others(start_index)
    count = n_letters * copies
    for _ in range(max_tries):
        placed = _place_letters(t, squares[rng.permutation(t.cells - 1)].tolist(), count)
        if placed is not None:
            grid = [EMPTY] * t.cells
            for s, letter in zip(placed, (rng.permutation(count) % n_letters).tolist()):
                grid[s] = letter
            return np.array(grid, dtype=np.int8).reshape(size, size)
    raise UserError(f"could not place {count} letters on a {size}x{size} grid so that every square "
                     f"stays reachable; use fewer letters or copies")


def check_world(size: Any, letters: Sequence[str] | str,
                copies: Any) -> tuple[int, tuple[str, ...], int]:
    """The grid side, letters and copies of a LetterWorld, checked: a UserError names the
    argument that is wrong."""
    if isinstance(size, bool) or not isinstance(size, (int, np.integer)) or size < 2:
        raise UserError(f"size must be an integer >= 2, got {size!r}")
    letters = tuple(letters)
    if len(set(letters)) != len(letters) or not letters:
        raise UserError(f"letters must be distinct and non-empty, got {letters!r}")
    if isinstance(copies, bool) or not isinstance(copies, (int, np.integer)) or copies < 1:
        raise UserError(f"copies must be an integer >= 1, got {copies!r}")
    return int(size), letters, int(copies)


def check_exclusions(map_mode: str, exclude_maps: Sequence[np.ndarray] | None,
                     size: int) -> tuple[np.ndarray, ...]:
    """``exclude_maps`` as a tuple of ``(size, size)`` int8 grids; only for per-episode maps."""
    if not exclude_maps:
        return ()
    if map_mode == "fixed":
        raise UserError("exclude_maps needs map_mode 'fresh' or 'random' (maps drawn per episode), "
                         "not 'fixed'")
    grids = tuple(np.asarray(g, dtype=np.int8) for g in exclude_maps)
    for g in grids:
        if g.shape != (size, size):
            raise UserError(
                f"exclude_maps holds a map of shape {g.shape}; maps are ({size}, {size})"
            )
    return grids


def checked_map(grid: np.ndarray, size: int, n_letters: int,
                start: tuple[int, int] = (0, 0)) -> np.ndarray:
    """A copy of ``grid`` as int8, or a ValueError saying why it is not a valid map."""
    grid = np.asarray(grid, dtype=np.int8)
    if grid.shape != (size, size) or grid.max() >= n_letters or grid.min() < EMPTY:
        raise UserError(f"a map must be a {size}x{size} array of letter indices "
                         f"0..{n_letters - 1} or -1, got shape {grid.shape}")
    if not valid_maps(grid[None], start)[0] or grid[start] != EMPTY:
        raise UserError("invalid map: some square cannot be reached from the start without "
                         "stepping on a letter")
    return grid.copy()


def pinned_grid(map_seed: int | None, pinned_map: np.ndarray | None, size: int, n_letters: int,
                copies: int, start: tuple[int, int] = (0, 0)) -> np.ndarray | None:
    """The map every episode plays on: ``pinned_map`` (checked), else ``map_seed``'s uniform
    draw, else None (maps come from the map mode)."""
    if pinned_map is not None:
        if map_seed is not None:
            raise UserError("give map_seed or pinned_map, not both")
        return checked_map(pinned_map, size, n_letters, start)
    if map_seed is not None:
        return uniform_map(np.random.default_rng(map_seed), size, n_letters, copies, start)
    return None


def draw_map(rng: np.random.Generator, size: int, n_letters: int, copies: int,
             exclude: tuple[np.ndarray, ...] = (), start: tuple[int, int] = (0, 0)) -> np.ndarray:
    """A random valid map that is none of ``exclude`` (redrawn until it differs from them all)."""
    while True:
        grid = generate_map(rng, size, n_letters, copies, start)
        if not any(np.array_equal(grid, g) for g in exclude):
            return grid


def onehot_squares(grid: np.ndarray, n_letters: int) -> np.ndarray:
    """The map as ``(cells, n_letters + 1)`` float32 rows, one per square (agent channel zero)."""
    flat = grid.reshape(-1)
    rows = np.zeros((flat.size, n_letters + 1), dtype=np.float32)
    letters = np.flatnonzero(flat >= 0)
    rows[letters, flat[letters]] = 1.0
    return rows


@lru_cache(maxsize=8)
def view_index(size: int) -> np.ndarray:
    """``(cells, size, size)``: for each agent square, the square seen at each position of the
    egocentric view (the agent's square at the centre)."""
    centre = size // 2
    pr, pc = np.divmod(np.arange(size * size), size)
    vr = (pr[:, None] + np.arange(size)[None, :] - centre) % size
    vc = (pc[:, None] + np.arange(size)[None, :] - centre) % size
    index = vr[:, :, None] * size + vc[:, None, :]
    index.setflags(write=False)
    return index


def egocentric(rows: np.ndarray, agent: int, size: int) -> np.ndarray:
    """The egocentric observation ``(size, size, C)`` of one map's one-hot ``rows`` (cells, C)."""
    obs = rows.take(view_index(size)[agent], axis=0)
    obs[size // 2, size // 2, -1] = 1.0
    return obs


def all_views(rows: np.ndarray, size: int) -> np.ndarray:
    """The observations ``(cells, size, size, C)`` of one map for every agent square."""
    views = rows.take(view_index(size), axis=0)
    views[:, size // 2, size // 2, -1] = 1.0
    return views


def egocentric_batch(rows: np.ndarray, agents: np.ndarray, size: int) -> np.ndarray:
    """The observations ``(N, size, size, C)`` of N maps' one-hot ``rows`` (N, cells, C), with
    the agents on squares ``agents`` (N,), gathered in one ``np.take``."""
    n, cells, channels = rows.shape
    index = (np.arange(n) * cells)[:, None, None] + view_index(size)[agents]
    obs = np.take(rows.reshape(n * cells, channels), index, axis=0)
    obs[:, size // 2, size // 2, -1] = 1.0
    return obs


class LetterWorld(gym.Env):
    """The bare LetterWorld (no task, no reward): use ``TaskableEnv`` or ``gym.make`` for tasks.

    ## Description
    A 7x7 toroidal grid with two copies of each of 12 letters (Section 5.1.1); being on a
    letter makes that proposition true. ``gym.make("ltlrl/LetterWorld-v0")`` wraps it in a
    ``TaskableEnv`` with the Avoidance tasks.

    ## Action space
    ``Discrete(4)``: up, right, down, left (the grid wraps around).

    ## Observation space
    ``Box(0, 1, (size, size, P + 1))``: the grid centred on the agent, one channel per letter
    and one for the agent's own square.

    ## Rewards
    Always 0 here; the Taskable env adds +1 / -1 when the task is satisfied / falsified.

    ## Starting state
    The agent on square (0, 0), which holds no letter; the map as ``map_mode`` says.

    ## Episode end
    Never by itself; the Taskable env ends it with the task or after 76 steps.

    ## Arguments
    ``size``, ``letters``, ``copies``, ``map_mode``, ``map_seed``, ``pinned_map``,
    ``exclude_maps``, ``render_mode``; the maps:

    ``map_mode="fixed"``: the map is drawn uniformly among valid maps (``uniform_map``) from the
    seed of a seeded ``reset`` and kept across unseeded resets, as in the authors' runs (the
    vector env shares sub-env 0's map with all sub-envs: one map per run); ``map_seed`` or
    ``pinned_map`` (the map itself) fix it for every episode and seed;
    ``map_mode="random"``: a new map every episode (as in DeepLTL's LetterWorld);
    ``map_mode="fresh"``: a new map every episode that is none of ``exclude_maps`` (the training
    maps), to measure generalisation to unseen maps.

    ## Example
    >>> env = LetterWorld()
    >>> obs, _ = env.reset(seed=0)
    >>> obs.shape, env.action_space, env.events()
    ((7, 7, 13), Discrete(4), frozenset())
    """

    metadata = {"render_modes": ["rgb_array", "ansi"], "render_fps": 4}
    event_letters = "one-hot"
    """At most one proposition is true at a time (the automata of its tasks need no more)."""

    def __init__(self, size: int = 7, letters: Sequence[str] | str = LETTERS, copies: int = 2,
                 map_mode: str = "fixed", map_seed: int | None = None,
                 render_mode: str | None = None,
                 exclude_maps: Sequence[np.ndarray] | None = None,
                 pinned_map: np.ndarray | None = None) -> None:
        if map_mode not in MAP_MODES:
            raise UserError(f"unknown map_mode {map_mode!r}; allowed: {list(MAP_MODES)}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise UserError(
                f"unknown render_mode {render_mode!r}; allowed: {self.metadata['render_modes']}"
            )
        self.size, letters, self.copies = check_world(size, letters, copies)
        self.map_mode, self.map_seed = map_mode, map_seed
        self.exclude_maps = check_exclusions(map_mode, exclude_maps, self.size)
        self.propositions: tuple[str, ...] = letters
        self.render_mode = render_mode
        n = len(letters)
        self.observation_space = spaces.Box(0.0, 1.0, (self.size, self.size, n + 1), np.float32)
        self.action_space = spaces.Discrete(4)
        self.start = (0, 0)
        self._event_sets = tuple(frozenset((p,)) for p in letters) + (frozenset(),)
        self.grid: np.ndarray | None = None
        self._rows: np.ndarray | None = None
        self._views: np.ndarray | None = None
        self._flat: np.ndarray | None = None
        self.pos = 0
        pinned = pinned_grid(map_seed, pinned_map, self.size, n, self.copies, self.start)
        self._pinned = pinned is not None
        if pinned is not None:
            self._set_map(pinned)

    # --- map ---------------------------------------------------------------------------------
    def _set_map(self, grid: np.ndarray) -> None:
        """Install a map: its one-hot rows, and for a map that stays (fixed mode) all its views,
        which are faster to copy per step than to gather (fresh maps: cheaper to gather)."""
        self.grid = grid
        self._flat = grid.reshape(-1).astype(np.int64)
        self._rows = onehot_squares(grid, len(self.propositions))
        keep = self.map_mode == "fixed" or self._pinned
        self._views = all_views(self._rows, self.size) if keep else None

    def new_map(self) -> np.ndarray:
        """Draw a valid map from the env's generator: a map that stays (fixed mode) uniformly
        among valid maps, as the authors did; maps drawn per episode with the fast generator,
        none of ``exclude_maps``."""
        if self.map_mode == "fixed":
            return uniform_map(
                self.np_random, self.size, len(self.propositions), self.copies, self.start
            )
        return draw_map(self.np_random, self.size, len(self.propositions), self.copies,
                        self.exclude_maps, self.start)

    def set_map(self, grid: np.ndarray) -> None:
        """Use a given map (``int`` letter indices, -1 empty); it must be valid."""
        self._set_map(checked_map(grid, self.size, len(self.propositions), self.start))

    # --- gymnasium API -----------------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: dict | None = None
    ) -> tuple[np.ndarray, dict]:
        """Put the agent at the start corner; draw a map as the map mode says."""
        if options:
            raise UserError(f"unknown reset options {sorted(options)}; LetterWorld takes none "
                             "(the Taskable wrapper takes 'task')")
        super().reset(seed=seed)
        fixed_map = self.map_mode == "fixed"
        if not self._pinned and (not fixed_map or seed is not None or self.grid is None):
            self._set_map(self.new_map())
        self.pos = self.start[0] * self.size + self.start[1]
        return self._observe(), {}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict]:
        """Move one square (wrapping around the edges)."""
        try:
            a = int(action)
        except (TypeError, ValueError):
            a = -1
        if not 0 <= a < 4 or (not isinstance(action, (int, np.integer)) and np.ndim(action) != 0):
            raise ValueError(f"action {action!r} is outside the action space Discrete(4) "
                             f"({', '.join(f'{i}={n}' for i, n in enumerate(ACTION_NAMES))})")
        r, c = divmod(self.pos, self.size)
        dr, dc = MOVES[a]
        self.pos = ((r + dr) % self.size) * self.size + (c + dc) % self.size
        return self._observe(), 0.0, False, False, {}

    def _observe(self) -> np.ndarray:
        """The egocentric observation of the agent's square."""
        if self._views is not None:
            return self._views[self.pos].copy()
        assert self._rows is not None, "reset() installs a map first"
        return egocentric(self._rows, self.pos, self.size)

    def event_index(self) -> int:
        """Index of the letter under the agent, or ``len(propositions)`` for none."""
        assert self._flat is not None, "reset() installs a map first"
        k = self._flat[self.pos]
        return len(self.propositions) if k < 0 else int(k)

    def events(self) -> frozenset[str]:
        """The labelling function: the letter under the agent (as a set)."""
        assert self._flat is not None, "reset() installs a map first"
        return self._event_sets[self._flat[self.pos]]

    def _installed_grid(self) -> np.ndarray:
        assert self.grid is not None, "reset() installs a map first"
        return self.grid

    @property
    def agent(self) -> tuple[int, int]:
        """The agent's (row, column)."""
        return divmod(self.pos, self.size)

    def render(self) -> np.ndarray | str | None:
        """The grid as a picture (letters and the agent) or as text."""
        if self.render_mode == "ansi":
            return self.render_ansi()
        if self.render_mode == "rgb_array":
            return self.render_rgb()
        return None

    def render_ansi(self) -> str:
        """Text map: letters, ``.`` for empty, the agent's square in brackets."""
        ar, ac = self.agent
        grid = self._installed_grid()
        lines = []
        for r in range(self.size):
            row = []
            for c in range(self.size):
                k = grid[r, c]
                ch = self.propositions[k] if k >= 0 else "."
                row.append(f"[{ch}]" if (r, c) == (ar, ac) else f" {ch} ")
            lines.append("".join(row))
        return "\n".join(lines)

    def render_rgb(self, cell: int = 40) -> np.ndarray:
        """Picture of the (absolute, not egocentric) map with letters and the agent."""
        grid = self._installed_grid()
        img, d = draw.grid_canvas(self.size, self.size, cell)
        for r in range(self.size):
            for c in range(self.size):
                k = grid[r, c]
                if k >= 0:
                    draw.fill_cell(d, r, c, cell, draw.LIGHT)
                    draw.letter_cell(d, r, c, cell, self.propositions[k])
        draw.agent_marker(d, *self.agent, cell)
        return draw.to_array(img)

"""The locking-door world of the paper's Section 3.4: two rooms, doors that lock on entry.

Each room holds a blue square and one of red/green (which room gets which is random each
episode). A door locks behind the agent as soon as it steps from the door into a room, so only
one room can be visited. Tasks: ``F(blue & F green)`` or ``F(blue & F red)`` with equal chance;
a myopic agent that just heads for blue succeeds half the time.

Layout (``#`` wall, ``D`` door, ``S`` start, ``B`` blue, ``X``/``Y`` red or green)::

    ###########
    #B..#.#..B#
    #...D.D...#
    #X..#S#..Y#
    ###########
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..errors import UserError
from . import render as draw

LAYOUT = (
    "###########",
    "#B..#.#..B#",
    "#...D.D...#",
    "#X..#S#..Y#",
    "###########",
)
PROPOSITIONS = ("blue", "green", "red")
CHANNELS = ("wall", "door", "locked", "blue", "green", "red", "agent")
MOVES = ((-1, 0), (0, 1), (1, 0), (0, -1))  # up, right, down, left
ACTION_NAMES = ("up", "right", "down", "left")
TASKS = ("F(blue & F green)", "F(blue & F red)")


def default_tasks():
    """The two tasks of the paper's figure, as ltlcore formulas."""
    from ltlcore.formula import And, Atom, Eventually

    blue, green, red = Atom("blue"), Atom("green"), Atom("red")
    return (Eventually(And(blue, Eventually(green))), Eventually(And(blue, Eventually(red))))


class LockingDoors(gym.Env):
    """The bare locking-door grid world (no task, no reward).

    ## Description
    The grid of the paper's Section 3.4 figure: a start room between two rooms behind doors
    that lock once passed, with blue, green and red squares. ``F(blue & F green)`` and
    ``F(blue & F red)`` need the agent to pick the blue room that leads on to the right colour,
    which a policy without the task cannot know. ``gym.make("ltlrl/Doors-v0")`` wraps it in a
    ``TaskableEnv`` with those two tasks.

    ## Action space
    ``Discrete(4)``: up, right, down, left.

    ## Observation space
    ``Box(0, 1, (5, 11, 7))``: one channel each for walls, doors, locked doors, the three
    colours and the agent.

    ## Rewards
    Always 0 here; the Taskable env adds +1 / -1 when the task is satisfied / falsified.

    ## Starting state
    The agent on the start square ``S``, every door open.

    ## Episode end
    Never by itself; the Taskable env ends it with the task or after 50 steps.

    ## Arguments
    ``render_mode`` (``rgb_array``, ``ansi``).

    ## Example
    >>> env = LockingDoors()
    >>> obs, _ = env.reset(seed=0)
    >>> obs.shape, env.propositions, env.events()
    ((5, 11, 7), ('blue', 'green', 'red'), frozenset())
    """

    metadata = {"render_modes": ["rgb_array", "ansi"], "render_fps": 4}
    event_letters = "one-hot"
    """At most one proposition is true at a time (the automata of its tasks need no more)."""

    def __init__(self, render_mode: str | None = None) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise UserError(
                f"unknown render_mode {render_mode!r}; allowed: {self.metadata['render_modes']}"
            )
        self.render_mode = render_mode
        self.propositions: tuple[str, ...] = PROPOSITIONS
        self.height, self.width = len(LAYOUT), len(LAYOUT[0])
        self.observation_space = spaces.Box(
            0.0, 1.0, (self.height, self.width, len(CHANNELS)), np.float32
        )
        self.action_space = spaces.Discrete(4)
        cells = {(r, c): ch for r, row in enumerate(LAYOUT) for c, ch in enumerate(row)}
        self.walls = {rc for rc, ch in cells.items() if ch == "#"}
        self.doors = tuple(sorted(rc for rc, ch in cells.items() if ch == "D"))
        self.start = next(rc for rc, ch in cells.items() if ch == "S")
        self.blue = tuple(sorted(rc for rc, ch in cells.items() if ch == "B"))
        self.slots = (
            next(rc for rc, ch in cells.items() if ch == "X"),
            next(rc for rc, ch in cells.items() if ch == "Y"),
        )
        self.hall = {
            rc
            for rc, ch in cells.items()
            if ch not in "#" and self.doors[0][1] < rc[1] < self.doors[1][1]
        }
        self.colours: dict[tuple[int, int], str] = {}
        self.locked: set[tuple[int, int]] = set()
        self.pos = self.start

    def reset(
        self, *, seed: int | None = None, options: dict | None = None
    ) -> tuple[np.ndarray, dict]:
        """Agent to the start, doors open, red and green assigned to the rooms at random."""
        if options:
            raise UserError(f"unknown reset options {sorted(options)}; LockingDoors takes none "
                             "(the Taskable wrapper takes 'task')")
        super().reset(seed=seed)
        green_left = bool(self.np_random.integers(2))
        left, right = self.slots
        self.colours = {b: "blue" for b in self.blue}
        self.colours[left] = "green" if green_left else "red"
        self.colours[right] = "red" if green_left else "green"
        self.locked = set()
        self.pos = self.start
        return self._observe(), {}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict]:
        """Move one square unless a wall or locked door is in the way; lock doors passed through."""
        if not isinstance(action, (int, np.integer)) and np.ndim(action) != 0:
            raise ValueError(f"action {action!r} is outside the action space Discrete(4)")
        a = int(action)
        if not 0 <= a < 4:
            raise ValueError(f"action {action!r} is outside the action space Discrete(4) "
                             f"({', '.join(f'{i}={n}' for i, n in enumerate(ACTION_NAMES))})")
        r, c = self.pos
        target = (r + MOVES[a][0], c + MOVES[a][1])
        if target not in self.walls and target not in self.locked:
            if self.pos in self.doors and target not in self.hall:
                self.locked.add(self.pos)
            self.pos = target
        return self._observe(), 0.0, False, False, {}

    def events(self) -> frozenset[str]:
        """The colour under the agent, if any."""
        colour = self.colours.get(self.pos)
        return frozenset((colour,)) if colour else frozenset()

    def _observe(self) -> np.ndarray:
        """The full grid, one channel per kind of thing (see ``CHANNELS``)."""
        obs = np.zeros((self.height, self.width, len(CHANNELS)), np.float32)
        for rc in self.walls:
            obs[rc][0] = 1.0
        for rc in self.doors:
            obs[rc][2 if rc in self.locked else 1] = 1.0
        for rc, colour in self.colours.items():
            obs[rc][CHANNELS.index(colour)] = 1.0
        obs[self.pos][6] = 1.0
        return obs

    def render(self) -> np.ndarray | str | None:
        """A picture (walls, doors, coloured squares, the agent) or text."""
        if self.render_mode == "ansi":
            rows = []
            for r in range(self.height):
                row = ""
                for c in range(self.width):
                    rc = (r, c)
                    if rc == self.pos:
                        row += "@"
                    elif rc in self.walls:
                        row += "#"
                    elif rc in self.doors:
                        row += "L" if rc in self.locked else "D"
                    elif rc in self.colours:
                        row += self.colours[rc][0].upper()
                    else:
                        row += "."
                rows.append(row)
            return "\n".join(rows)
        if self.render_mode == "rgb_array":
            cell = 36
            img, d = draw.grid_canvas(self.height, self.width, cell)
            for rc in self.walls:
                draw.fill_cell(d, *rc, cell, draw.WALL)
            for rc in self.doors:
                draw.fill_cell(d, *rc, cell, (120, 20, 20) if rc in self.locked else (200, 80, 80))
                draw.letter_cell(d, *rc, cell, "L" if rc in self.locked else "D", draw.WHITE)
            for rc, colour in self.colours.items():
                draw.fill_cell(d, *rc, cell, draw.COLOURS[colour])
            draw.agent_marker(d, *self.pos, cell, draw.BLACK)
            return draw.to_array(img)
        return None

"""The random-destination walk that generates every sensorimotor sequence (Section 3.3).

The robot starts somewhere, walks straight toward a random destination one unit per
step, and gets a new destination when the current one is within one step. The new
destination is redrawn until it is more than one step away, so every step has exactly
`step_length`: the motion input carries direction only, never a shortened last step.
The same walk moves the gray square on the external map (Section 4.3).

Destinations lie inside the room, and every position is on the segment between the
previous position and a destination, so the walk never leaves the room. In a room with inner
walls a destination is also redrawn until it is in sight (the straight line to it passes no
wall), so the walk never passes through one: it goes through a doorway when a destination
beyond it is in sight through it.

A room may instead send the robot into its walls (`Room.walk_into_walls`, a share of the
destinations drawn without regard to the inner walls): it heads straight for such a destination,
a wall stops it and it slides along (`Room.move`), and its motion input is the step it commanded,
so that a motion a wall absorbed is seen as what it is. Held to less than half a step, or after
`Room.wall_push_steps` steps in a row pressed against a wall (where that is set), it gets a new
destination. The paper's room has no inner walls: there every destination is in sight and
the walk is the same either way.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Callable

import numpy as np

if TYPE_CHECKING:
    from cogmap.sim.room import Room

# A step a wall took part of: its displacement short of the command by more than this share of
# a step (well above float32's rounding of positions).
ABSORBED = 1e-4


def random_destination_walk(
    room: Room,
    rng: np.random.Generator,
    n_sequences: int,
    n_steps: int,
    start="uniform",
    draw_steps: Callable[[np.random.Generator, int], np.ndarray] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Walk n_sequences robots for n_steps steps.

    start: 'uniform' (anywhere at least walk_margin from the walls), 'bump' (inside a
    random bump's region, for touch sequences) or an (n_sequences, 2) array of
    positions inside the room. draw_steps: each step's length, drawn afresh for every robot at
    every step, draw_steps(rng, n_sequences) -> (n_sequences,) (None: room.step_length always,
    the paper's walk, which then draws nothing for it).

    Returns positions (n_sequences, n_steps + 1, 2) and motions (n_sequences, n_steps, 2),
    both float32, with motions[:, t] = positions[:, t + 1] - positions[:, t] where no wall
    stopped the robot (every step, unless room.walk_into_walls > 0).
    """
    pos = _start_positions(room, rng, n_sequences, start)
    step = room.step_length
    into_walls = room.walk_into_walls > 0 and len(room.inner_segments) > 0
    trajectory = np.empty((n_sequences, n_steps + 1, 2), dtype=np.float64)
    trajectory[:, 0] = pos
    commands = np.empty((n_sequences, n_steps, 2), dtype=np.float64)
    destination = room.sample_positions(rng, n_sequences).astype(np.float64)
    blind = _blind(room, rng, n_sequences, into_walls)
    stuck = np.zeros(n_sequences, dtype=bool)
    pressed = np.zeros(n_sequences, dtype=np.int64)  # steps in a row a wall took part of
    for t in range(n_steps):
        if draw_steps is not None:
            step = np.asarray(draw_steps(rng, n_sequences), dtype=np.float64)
        offset = destination - pos
        dist = np.linalg.norm(offset, axis=1)
        redraw = (dist <= step) | stuck | (~blind & ~room.in_sight(pos, destination))
        # Redraw, only for the robots that need it, until every destination is out of reach
        # and in sight (or drawn blind).
        while redraw.any():
            destination[redraw] = room.sample_positions(rng, int(redraw.sum()))
            blind[redraw] = _blind(room, rng, int(redraw.sum()), into_walls)
            offset = destination - pos
            dist = np.linalg.norm(offset, axis=1)
            redraw[redraw] = (dist[redraw] <= (step if np.ndim(step) == 0 else step[redraw])) | (
                ~blind[redraw] & ~room.in_sight(pos[redraw], destination[redraw]))
        commands[:, t] = np.reshape(step, (-1, 1)) * offset / dist[:, None]
        if into_walls:
            moved = room.move(pos, commands[:, t]).astype(np.float64)
            stuck = np.linalg.norm(moved - pos, axis=1) < 0.5 * step
            if room.wall_push_steps:
                absorbed = np.linalg.norm(moved - pos - commands[:, t], axis=1) > ABSORBED * step
                pressed = np.where(absorbed, pressed + 1, 0)
                stuck |= pressed >= room.wall_push_steps
                pressed[stuck] = 0
            pos = moved
        else:
            pos = pos + commands[:, t]
        trajectory[:, t + 1] = pos

    positions = trajectory.astype(np.float32)
    # Differences of the stored float32 positions, so the identity above holds exactly.
    motions = np.diff(positions, axis=1)
    if into_walls:
        stopped = np.linalg.norm(motions - commands, axis=-1) > ABSORBED * room.step_length
        motions[stopped] = commands[stopped]
    return positions, motions


def _blind(room: Room, rng: np.random.Generator, n: int, into_walls: bool) -> np.ndarray:
    """Which of n new destinations are drawn without regard to the inner walls (none unless
    the room sends the robot into them: the walk then draws nothing from rng here)."""
    if not into_walls:
        return np.zeros(n, dtype=bool)
    return rng.random(n) < room.walk_into_walls


def _start_positions(room: Room, rng: np.random.Generator, n: int, start) -> np.ndarray:
    if isinstance(start, str):
        if start == "uniform":
            return room.sample_positions(rng, n).astype(np.float64)
        if start == "bump":
            return room.sample_bump_starts(rng, n).astype(np.float64)
        raise ValueError(f"start must be 'uniform', 'bump' or an (n, 2) array, got {start!r}")
    start = np.asarray(start, dtype=np.float64)
    if start.shape != (n, 2):
        raise ValueError(f"start array must have shape ({n}, 2), got {start.shape}")
    return start.copy()

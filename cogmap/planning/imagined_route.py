"""A route round the walls planned by internal simulation: the robot imagines walking between
places of the map and keeps the legs that its imagination completes.

The map's route (cogmap.planning.route) is read off the drawing by a hand-written reader of its walls.
Here the drawing gives only places: the points of a grid every `spacing` units where it shows
floor (`places="drawing"`; `"square"`: every point of the grid, the drawing not read at all),
each with the state its map frame evokes (the goal state of the navigate stage). Whether a leg
between two of them is open is asked of the shared LSTM: from the first place's state Gen^nav
walks towards the second's in internal simulation, and the leg is open where the imagined walk
ends, located on the map as the place whose state is nearest, within `tolerance` units of the
second place. The route is the shortest chain of open legs from the start (the robot's vision)
to the goal, each leg at most `reach` units long and imagined for `leg_steps` steps, the direct
leg too: a long imagined walk that presses against a wall for many steps (which no training walk
did) can drift through it in the imagination. `both_ways`: a leg between two places is kept only
where it is imagined complete in both directions. The route's bends that lie within `straighten`
units of the line between their neighbours are dropped: fewer legs for Gen^nav to walk.

What it can find depends on what the LSTM learnt of walls. One that only walked where the robot
could go integrates a motion through a wall as through open floor, imagines most legs through
it open and plans through it; one whose walks pressed into the walls (room.walk_into_walls)
imagines the robot stopped at the wall, a leg through it left short of its end, and plans round
it (docs/findings.md, "A route planned by imagined legs"). The places matter too: points on the
wall's line, where the drawing is not read, are legs' ends that a walk stopped at the wall
reaches, and the imagination then steps on through the wall from them.
"""
from __future__ import annotations

import numpy as np
import torch
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from cogmap.errors import CogmapError
from cogmap.planning.route import drawn_floor_at

PLACES = ("drawing", "square")


class ImaginedRoutes:
    """Routes planned by imagined legs, for a RouteTrials (its stage, room and map places)."""

    def __init__(self, trials, spacing: float = 2.0, reach: float = 4.5,
                 tolerance: float = 1.5, leg_steps: int = 8, straighten: float = 0.5,
                 places: str = "drawing", both_ways: bool = False):
        if places not in PLACES:
            raise CogmapError(f"places={places!r}: one of {', '.join(PLACES)}")
        self.trials, self.stage = trials, trials.stage
        self.reach, self.tolerance, self.leg_steps = reach, tolerance, leg_steps
        self.straighten = straighten
        room = trials.room
        # a grid through the room's centre, where walls and doorways are commonly drawn
        half = (room.half_size - room.walk_margin) // spacing * spacing
        grid = np.arange(-half, half + 1e-9, spacing)
        nodes = np.stack(np.meshgrid(grid, grid), -1).reshape(-1, 2)
        self.nodes = nodes[drawn_floor_at(room, nodes)] if places == "drawing" else nodes
        self.node_state, self.node_goal = self.map_states(self.nodes)
        self.open = self.node_legs()
        if both_ways:
            # a leg between two places only where it is imagined complete either way: a place
            # on a wall's line, whose map state lies on one side of the wall, then joins that
            # side alone (imagination from it towards the other side stops at the wall)
            self.open &= self.open.T

    @torch.no_grad()
    def map_states(self, positions: np.ndarray):
        """The state (h, c) each place's map frame evokes, from which a leg is imagined, and
        the goal state h the navigate stage compares with."""
        frames = torch.as_tensor(self.trials.room.external_map(positions), device=self.trials.device)
        states = [self.stage.place_state(f) for f in frames.split(256)]
        state = (torch.cat([s[0] for s in states]), torch.cat([s[1] for s in states]))
        return state, self.stage.settle(state)

    @torch.no_grad()
    def imagine(self, start, goal_h: torch.Tensor, steps: int) -> np.ndarray:
        """Where on the map Gen^nav's imagined walks from states `start` (h, c) towards goal
        states (N, H) end after `steps` steps: (N, 2)."""
        end = self.stage.net.navigate(goal_h, start, steps)["h"][:, -1]
        return self.trials.locate(end)

    def arrives(self, start, goal_h: torch.Tensor, goal: np.ndarray, steps: int) -> np.ndarray:
        """Whether each imagined walk ends within tolerance of its goal place (N, 2): (N,)."""
        if not len(goal):
            return np.zeros(0, bool)
        return np.linalg.norm(self.imagine(start, goal_h, steps) - goal, axis=1) <= self.tolerance

    def node_legs(self) -> np.ndarray:
        """open[i, j]: the leg from place i to place j (at most reach long) imagined complete."""
        n = len(self.nodes)
        distance = np.linalg.norm(self.nodes[:, None] - self.nodes[None], axis=-1)
        i, j = np.nonzero((distance > 0) & (distance <= self.reach))
        open_ = np.zeros((n, n), bool)
        for chunk in np.array_split(np.arange(len(i)), max(1, len(i) // 4096)):
            a, b = i[chunk], j[chunk]
            start = (self.node_state[0][a], self.node_state[1][a])
            open_[a, b] = self.arrives(start, self.node_goal[b], self.nodes[b], self.leg_steps)
        return open_

    @torch.no_grad()
    def plan(self, start_state, start: np.ndarray, goal_frame: np.ndarray,
             goal: np.ndarray) -> np.ndarray:
        """The waypoints (K, 2) from the start's state (h, c) (1, H), located at `start` (2,), to
        the goal that goal_frame (3, S, S) marks at `goal` (2,), the goal last: just the goal
        where the goal is one open leg away or no chain of open legs reaches it."""
        goal_h = self.stage.goal_state(torch.as_tensor(goal_frame[None], device=self.trials.device))
        goal = np.asarray(goal, np.float64)
        n = len(self.nodes)
        near_start = np.flatnonzero(np.linalg.norm(self.nodes - start, axis=1) <= self.reach)
        near_goal = np.flatnonzero(np.linalg.norm(self.nodes - goal, axis=1) <= self.reach)
        from_start = self.arrives(
            tuple(s.expand(len(near_start), -1) for s in start_state),
            self.node_goal[near_start], self.nodes[near_start], self.leg_steps)
        to_goal = self.arrives(
            (self.node_state[0][near_goal], self.node_state[1][near_goal]),
            goal_h.expand(len(near_goal), -1), np.broadcast_to(goal, (len(near_goal), 2)),
            self.leg_steps)
        # the graph: the places 0 .. n-1, the start n, the goal n + 1
        points = np.concatenate([self.nodes, start[None], goal[None]])
        legs = np.zeros((n + 2, n + 2), bool)
        legs[:n, :n] = self.open
        legs[n, near_start[from_start]] = True
        legs[near_goal[to_goal], n + 1] = True
        legs[n, n + 1] = np.linalg.norm(goal - start) <= self.reach and self.arrives(
            start_state, goal_h, goal[None], self.leg_steps)[0]
        path = shortest_chain(points, legs, n, n + 1)
        if path is None:
            return goal[None]
        return pulled_straight(points[path], self.straighten)[1:]


def pulled_straight(chain: np.ndarray, within: float) -> np.ndarray:
    """The chain's points (K, 2) less each bend that lies within `within` units of the straight
    line between its neighbours as they are kept: fewer legs, each still near open ones."""
    kept = [chain[0]]
    for k in range(1, len(chain) - 1):
        a, b, c = kept[-1], chain[k], chain[k + 1]
        line = c - a
        off = abs(line[0] * (b - a)[1] - line[1] * (b - a)[0]) / max(np.linalg.norm(line), 1e-12)
        if off > within:
            kept.append(b)
    return np.stack([*kept, chain[-1]])


def shortest_chain(points: np.ndarray, legs: np.ndarray, source: int, target: int) -> list | None:
    """The shortest chain of legs from source to target, legs[a, b] (M, M) saying which legs
    there are, each as long as the straight line between its points (M, 2): the points'
    indices, source first; None where none connects them."""
    a, b = np.nonzero(legs)
    # (a leg of no length would be no leg to csgraph: each gets a hair more)
    length = np.linalg.norm(points[a] - points[b], axis=1) + 1e-9
    graph = csr_matrix((length, (a, b)), shape=legs.shape)
    distance, before = dijkstra(graph, indices=source, return_predecessors=True)
    if not np.isfinite(distance[target]):
        return None
    path = [target]
    while path[-1] != source:
        path.append(int(before[path[-1]]))
    return path[::-1]

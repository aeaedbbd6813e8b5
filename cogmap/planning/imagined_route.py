"""A route round the walls planned by internal simulation alone: from the robot's own state the
shared LSTM imagines walking to a place of the map, then on from where that imagined walk ended,
and the route is the shortest chain of imagined walks that arrive.

The places are the points of a grid every `spacing` units over the whole room, each known by the
state its map frame evokes (the navigate stage's goal state). Which of them are floor is not read
off the drawing: a place inside a wall or an obstacle is one that no imagined walk arrives at, so
the search never stands on it. A leg of at most `reach` units is imagined from the state where the
last one ended (from the robot's vision for the first): Gen^nav walks `leg_steps` steps in
internal simulation towards the next place's state, and the leg arrives where its end state,
located on the map as the place whose map state is nearest (RouteTrials.locate), lies within
`tolerance` units of that place, and, where the network knows the walls (its learnt outcome of a
motion), the walls stopped no more than a share `absorbed` of the leg's commanded motion: a leg
stopped at a wall short of a place just behind it has not arrived there, however near its end
is located. The goal is located the same way, from the goal's own state.

Chaining the imagined states, rather than starting each leg from a place's map state, is what
keeps the route on the floor: a walk stopped at a wall ends at the wall, on its near side, and the
next walk starts from that state, where an imagination that knows the walls stops it again.
Started from a place's map state instead, a point on a wall's line would be a stepping stone
through the wall (docs/findings.md, "What the imagined route takes from the drawing").

The search is Bellman-Ford's in waves, every leg of a wave imagined in one batch: each place keeps
the shortest imagined chain that has arrived at it and the state it arrived in, and a place whose
chain got shorter is walked on from again. A leg is imagined only where it could shorten the best
chain to the goal found so far (its length plus the straight line on to the goal). The chain is
then shortened where imagination walks past a bend (ImaginedRoutes.shortcut), by legs of up to
`shortcut_reach` units imagined in proportionally more steps: fewer legs for Gen^nav to walk, each
of them imagined and none of them stopped by a wall. Every leg Gen^nav walks costs it the error
of a walk in the dark; the grid's zig-zag of short legs through a doorway misses it more often
than one long leg on each side (docs/findings.md, "The walls' stop as the floor test").

What it finds depends on what the network learnt of walls: one that never met a wall integrates
a motion through it as through open floor and plans through it; one whose LSTM's walks pressed
into the walls (room.walk_into_walls) imagines the robot stopped at a wall; one whose outcome of a
motion was taught on such walks (the walls stage) also knows how much of each motion the walls
stopped, and plans round them.
"""
from __future__ import annotations

import numpy as np
import torch

from cogmap.errors import CogmapError
from cogmap.planning.route import drawn_floor_at

PLACES = ("grid", "drawing")
LEGS_FROM = ("arrival", "place")
START = -1      # the chain's first link: the robot's own state


class ImaginedRoutes:
    """Routes planned by imagined legs, for a RouteTrials (its stage, room and locate).
    places 'grid': every point of the grid, which are floor found by imagination; 'drawing': only
    those the map's drawing shows as floor (a comparison: the drawing read). legs_from
    'arrival': each leg imagined from the state the last one ended in; 'place': from the state
    its place's map frame evokes, fresh at every bend (no drift of the dark steps before it, and
    nothing of which side of a wall the last leg ended on)."""

    def __init__(self, trials, spacing: float = 2.0, reach: float = 4.5,
                 tolerance: float = 1.0, leg_steps: int = 8, absorbed: float = 0.03,
                 shortcut_reach: float = 20.0, places: str = "grid",
                 legs_from: str = "arrival", batch: int = 4096):
        for name, value in (("spacing", spacing), ("reach", reach), ("tolerance", tolerance),
                            ("shortcut_reach", shortcut_reach)):
            if not (np.isfinite(value) and value > 0):
                raise CogmapError(f"{name}={value!r}: must be a positive number of room units")
        if not absorbed >= 0:   # (inf: the walls' stop not tested)
            raise CogmapError(f"absorbed={absorbed!r}: a share of the motion, at least 0")
        if places not in PLACES:
            raise CogmapError(f"places={places!r}: one of {', '.join(PLACES)}")
        if legs_from not in LEGS_FROM:
            raise CogmapError(f"legs_from={legs_from!r}: one of {', '.join(LEGS_FROM)}")
        self.from_place = legs_from == "place"
        self.trials, self.stage = trials, trials.stage
        self.reach, self.tolerance, self.leg_steps = reach, tolerance, leg_steps
        self.absorbed = absorbed
        # a shortcut's legs may be longer than the search's, in proportionally more steps
        self.shortcut_reach = shortcut_reach
        self.shortcut_steps = int(np.ceil(leg_steps * max(shortcut_reach, reach) / reach))
        self.batch = batch
        room = trials.room
        # a grid through the room's centre, where walls and doorways are commonly drawn
        half = (room.half_size - room.walk_margin) // spacing * spacing
        grid = np.arange(-half, half + 1e-9, spacing)
        nodes = np.stack(np.meshgrid(grid, grid), -1).reshape(-1, 2)
        self.nodes = nodes[drawn_floor_at(room, nodes)] if places == "drawing" else nodes
        self.node_state, self.node_goal = self.map_states(self.nodes)

    @torch.no_grad()
    def map_states(self, positions: np.ndarray):
        """The state (h, c) each place's map frame evokes, and the goal state h (N, H) it
        settles to: what a leg from the place starts from (legs_from 'place') and what a leg to
        it walks towards."""
        frames = torch.as_tensor(self.trials.room.external_map(positions), device=self.trials.device)
        states = [self.stage.place_state(f) for f in frames.split(256)]
        state = (torch.cat([s[0] for s in states]), torch.cat([s[1] for s in states]))
        return state, self.stage.settle(state)

    @torch.no_grad()
    def imagine(self, start, goal_h: torch.Tensor, steps: int | None = None):
        """Gen^nav's imagined walks of `steps` (default leg_steps) steps from states `start`
        (h, c) towards goal states (N, H): where on the map each ends (N, 2), the share of its commanded motion the
        walls stopped as the network expects them (N,) (0 where it does not know the walls) and
        its end state (h, c)."""
        ends, stopped, states = [], [], ([], [])
        for first in range(0, len(goal_h), self.batch):
            part = slice(first, first + self.batch)
            out = self.stage.net.navigate(goal_h[part], (start[0][part], start[1][part]),
                                          steps or self.leg_steps)
            ends.append(self.trials.locate(out["state"][0]))
            lost = (out["motions"] - out["moved"]).norm(dim=-1).sum(1)
            stopped.append((lost / out["motions"].norm(dim=-1).sum(1).clamp_min(1e-12)).cpu().numpy())
            states[0].append(out["state"][0])
            states[1].append(out["state"][1])
        return np.concatenate(ends), np.concatenate(stopped), (torch.cat(states[0]),
                                                                torch.cat(states[1]))

    def arrived(self, ends: np.ndarray, stopped: np.ndarray, places: np.ndarray) -> np.ndarray:
        """Which imagined legs arrived at their places (N, 2): ended within tolerance of the
        place and not stopped by a wall on the way."""
        return (np.linalg.norm(ends - places, axis=1) <= self.tolerance) & (stopped <= self.absorbed)

    @torch.no_grad()
    def plan(self, start_state, start: np.ndarray, goal_h: torch.Tensor) -> np.ndarray:
        """The waypoints (K, 2) from the robot's state (h, c) (1, H), located at `start` (2,), to
        the goal whose goal state is goal_h (1, H), the goal last (located from its state): just
        the goal where it is one leg away or no chain of imagined legs arrives at it."""
        goal = self.trials.locate(goal_h)[0].astype(np.float64)
        points = np.concatenate([self.nodes, goal[None]])    # the places, then the goal
        targets = torch.cat([self.node_goal, goal_h])
        g = len(points) - 1
        length, before, (h, c) = self.search(start_state, start, points, targets)
        if not np.isfinite(length[g]):
            return goal[None]
        chain = [g]
        while before[chain[-1]] != START:
            chain.append(int(before[chain[-1]]))
        chain = chain[::-1]
        return self.shortcut(start_state, start, points[chain], targets[chain], (h[chain], c[chain]))

    def search(self, start_state, start: np.ndarray, points: np.ndarray, targets: torch.Tensor):
        """The shortest chains of imagined legs from the robot to each of `points` (M, 2), the
        goal last, whose goal states are `targets` (M, H): each point's chain length (M,) (inf:
        none arrives), the point before it (START: the robot) and the state (h, c) (M, H) the
        chain arrived in (legs_from 'place': the point's map state)."""
        g = len(points) - 1
        to_goal = np.linalg.norm(points - points[g], axis=1)
        length = np.full(len(points), np.inf)
        before = np.full(len(points), START - 1)
        h, c = (start_state[0].new_zeros(len(points), start_state[0].shape[1]) for _ in "hc")
        # the wave: chains that end at these places (START: the robot) in these states
        ids, at, walked = np.array([START]), np.asarray(start, np.float64)[None], np.zeros(1)
        state = start_state
        while len(ids):
            legs = np.linalg.norm(at[:, None] - points[None], axis=-1)       # (wave, points)
            worth = ((legs <= self.reach) & (ids[:, None] != np.arange(len(points)))
                     & (walked[:, None] + legs < length[None])
                     & (walked[:, None] + legs + to_goal[None] < length[g]))
            a, b = np.nonzero(worth)
            if not len(a):
                break
            index = torch.as_tensor(a, device=h.device)
            ends, stopped, (end_h, end_c) = self.imagine(
                (state[0][index], state[1][index]), targets[torch.as_tensor(b, device=h.device)])
            arrived = self.arrived(ends, stopped, points[b])
            a, b, end_h, end_c = a[arrived], b[arrived], end_h[arrived], end_c[arrived]
            total = walked[a] + legs[a, b]
            # per point, the shortest chain of this wave that arrives, if shorter than its own
            order = np.lexsort((total, b))
            first = order[np.unique(b[order], return_index=True)[1]]
            first = first[total[first] < length[b[first]]]
            chosen = b[first]
            length[chosen], before[chosen] = total[first], ids[a[first]]
            if self.from_place:
                on = torch.as_tensor(chosen[chosen != g], device=h.device)
                h[on], c[on] = self.node_state[0][on], self.node_state[1][on]
            else:
                keep = torch.as_tensor(first, device=h.device)
                h[chosen], c[chosen] = end_h[keep], end_c[keep]
            walk_on = chosen != g
            ids, at, walked = chosen[walk_on], points[chosen[walk_on]], length[chosen[walk_on]]
            index = torch.as_tensor(ids, device=h.device)
            state = (h[index], c[index])
        return length, before, (h, c)

    def shortcut(self, start_state, start: np.ndarray, chain: np.ndarray,
                 targets: torch.Tensor, chained) -> np.ndarray:
        """The chain's places (K, 2), the goal last, with the bends that imagination walks past:
        from the robot's state, the furthest place of the chain within shortcut_reach that a leg
        imagined from there (in shortcut_steps steps) arrives at, then on from the state that leg
        ended in (legs_from 'place': from that place's state; `chained`: the chain's states
        (h, c), place by place). Fewer legs for Gen^nav to walk, each one imagined; a leg the
        walls stopped does not arrive, so none cuts a corner the network knows."""
        kept, at, state = [], np.asarray(start, np.float64), start_state
        k = -1
        while k < len(chain) - 1:
            later = np.arange(k + 1, len(chain))
            later = later[(later == k + 1) |
                          (np.linalg.norm(chain[later] - at, axis=1) <= self.shortcut_reach)]
            ends, stopped, (end_h, end_c) = self.imagine(
                tuple(s.expand(len(later), -1) for s in state),
                targets[torch.as_tensor(later, device=targets.device)], self.shortcut_steps)
            arrived = np.flatnonzero(self.arrived(ends, stopped, chain[later]))
            pick = arrived.max() if len(arrived) else 0
            k, at = int(later[pick]), chain[later[pick]]
            state = (chained[0][k:k + 1], chained[1][k:k + 1]) if self.from_place else \
                (end_h[pick:pick + 1], end_c[pick:pick + 1])
            kept.append(at)
        return np.stack(kept)

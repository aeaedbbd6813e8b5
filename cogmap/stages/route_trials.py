"""Navigation along a route, leg by leg with the trained Gen^nav: the test of a room with inner
walls beside the paper's one-leg trial. The route is read off the map's drawing (cogmap.planning.route,
a hand-written reader set beside the method) or planned by internal simulation, by chains of
imagined legs between the map's places (cogmap.planning.imagined_route).

Each trial has the paper's T_nav steps in all, shared among its legs in proportion to their
lengths from where the robot located itself. A leg starts from the robot's vision where the last one left it (the robot looks
again at each bend), aims at the bend drawn as a map frame, and is planned by internal
simulation as the paper's trial is; its motions are then executed in the room. A pair whose
route is straight is the paper's trial itself.
"""
from __future__ import annotations

import numpy as np
import torch

from cogmap.planning.imagined_route import ImaginedRoutes
from cogmap.planning.route import leg_steps, map_route, square_centre

LOCATE_SPACING = 0.5   # room units between the map's places that a start is compared with


class RouteTrials:
    """Trials along routes on the map, for a NavigateStage (its network, goal states and T_nav)
    in its room; a route read off the drawing keeps `clearance` units from the walls it draws."""

    def __init__(self, stage, room, clearance: float, planner: str = "drawing", **imagined):
        """planner 'drawing': the route read off the map's drawing (cogmap.planning.route); 'imagined':
        planned by internal simulation alone, chains of imagined legs between the map's places
        (cogmap.planning.imagined_route; `imagined`: ImaginedRoutes' options)."""
        self.stage, self.room, self.clearance = stage, room, clearance
        self.device = next(stage.net.parameters()).device
        self.places, self.place_states = self.map_places()
        self.imagined = ImaginedRoutes(self, **imagined) if planner == "imagined" else None

    @torch.no_grad()
    def map_places(self) -> tuple[np.ndarray, torch.Tensor]:
        """Places every LOCATE_SPACING units over the whole room, the drawing not read, and the
        goal state that the map with its square at each evokes: what a state is matched against
        to say where on the map it is."""
        reach = self.room.half_size - self.room.walk_margin
        grid = np.arange(-reach, reach + 1e-9, LOCATE_SPACING)
        places = np.stack(np.meshgrid(grid, grid), -1).reshape(-1, 2)
        return places, self.goal_states(places)

    def goal_states(self, positions: np.ndarray) -> torch.Tensor:
        frames = torch.as_tensor(self.room.external_map(positions), device=self.device)
        return torch.cat([self.stage.goal_state(f) for f in frames.split(256)])

    @torch.no_grad()
    def locate(self, h: torch.Tensor) -> np.ndarray:
        """Where on the map each state (N, H) is: the place whose map state is nearest it (N, 2)."""
        return self.places[torch.cdist(h, self.place_states).argmin(1).cpu().numpy()]

    def route(self, start_state, goal_frame: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Where the start's state (h, c) (1, H) is on the map (2,), and the waypoints (K, 2)
        from there to the goal its map frame marks."""
        start = self.locate(start_state[0])[0]
        if self.imagined is not None:
            goal_h = self.stage.goal_state(torch.as_tensor(goal_frame[None], device=self.device))
            return start, self.imagined.plan(start_state, start, goal_h)
        goal = square_centre(self.room, goal_frame)
        return start, map_route(self.room, goal_frame, start, goal, self.clearance)

    @torch.no_grad()
    def trial(self, start: np.ndarray, goal_frame: np.ndarray) -> dict:
        """One trial from start (2,) to the goal of goal_frame (3, S, S): the executed path
        (T_nav + 1, 2), its motions (T_nav, 2) and the waypoints (K, 2)."""
        stage, room = self.stage, self.room
        state = stage.start_state(self.sensed_vision(start[None]))
        located, waypoints = self.route(state, goal_frame)
        path, motions = [np.asarray(start, np.float32)[None]], []
        # the steps shared by the legs as the robot knows them: from where it located itself
        for k, steps in enumerate(leg_steps(located, waypoints, stage.steps)):
            if steps == 0:
                continue
            last = k == len(waypoints) - 1
            frame = goal_frame[None] if last else room.external_map(waypoints[k][None])
            goal = stage.goal_state(torch.as_tensor(frame, device=self.device))
            state = stage.start_state(self.sensed_vision(path[-1]))
            leg = stage.net.navigate(goal, state, steps)["motions"][0].cpu().numpy()
            for motion in leg:
                path.append(room.move(path[-1], motion[None]))
            motions.append(leg)
        return {"path": np.concatenate(path), "motions": np.concatenate(motions),
                "waypoints": waypoints}

    def sensed_vision(self, positions: np.ndarray) -> torch.Tensor:
        return torch.as_tensor(self.room.vision(positions), device=self.device)


"""What the navigate stage's test in the room runs beside the trained Gen^nav: the controllers
and planners its figures are set against (the navigate stage's `room_test` node)."""
from __future__ import annotations

from dataclasses import dataclass

from cogmap.config.checks import check_number


@dataclass
class RoomTest:
    # a reference Gen^nav that steers by the vision probe (fitted on held-out vision walks masked
    # at reference_prob_mask), m = tanh(steering_gain x probe difference)
    reference_prob_mask: float = 0.99
    steering_gain: float = 1.0
    # in a room with inner walls: the route read off the map's drawing, this many units clear of
    # the walls it draws (cogmap.planning.route) ...
    route_clearance: float = 1.0
    # ... and a route planned by internal simulation, chains of imagined legs between the map's
    # places (cogmap.planning.imagined_route)
    imagined_route: bool = True

    def __post_init__(self):
        node = "stage.module.room_test"
        check_number("reference_prob_mask", self.reference_prob_mask, 0, 1, node=node)
        check_number("steering_gain", self.steering_gain, 0, node=node)
        check_number("route_clearance", self.route_clearance, 0, node=node)

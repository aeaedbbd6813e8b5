"""The robot-room simulator: room, sensors, random-destination walks (Sections 3.2, 3.3, 4.1)."""

from cogmap.sim.colors import location_colors
from cogmap.sim.room import Room
from cogmap.sim.walk import random_destination_walk

__all__ = ["Room", "location_colors", "random_destination_walk"]

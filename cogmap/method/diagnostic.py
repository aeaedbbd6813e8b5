"""Research probes (conf/diagnostic/): each replaces one thing in the map or navigate stage to
ask a question of the method; a report labels such a run "<method>+<probe>"."""
from __future__ import annotations

from dataclasses import dataclass

from cogmap.config.checks import check_choice

MOTION_SOURCES = ("gen", "zero", "walk")
GOAL_SOURCES = ("map", "vision")


@dataclass
class Diagnostic:
    name: str = "none"
    motion_source: str = "gen"     # map: what drives the LSTM: gen (Gen^m's motions), walk (the walk's own displacements), zero
    unit_motion: bool = False      # map: Gen^m's motions scaled to unit length, as the robot's are
    map_diagnostics: bool = False  # map: also measure how Gen^m's motions were learnt (five more passes over the held-out walks)
    goal_source: str = "map"       # navigate: the goal state from the goal map, or from the robot's own vision at the goal

    def __post_init__(self):
        check_choice("motion_source", self.motion_source, MOTION_SOURCES, node="diagnostic")
        check_choice("goal_source", self.goal_source, GOAL_SOURCES, node="diagnostic")

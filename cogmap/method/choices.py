"""The method as one typed object: every choice of the paper that a method may change, at the
paper's value. `conf/method/paper.yaml` is this dataclass as it stands; every other method file
builds on it and sets only the fields it changes, each with its reason, so that the file *is* the
method's difference from the paper. The stages read their choices from the `method` node; an
unknown or mistyped field is refused as Hydra composes (cogmap/schema.py)."""
from __future__ import annotations

from dataclasses import dataclass


@dataclass
class Method:
    name: str = "paper"
    # --- the correspondence loss L_corr (Eq. 5) -------------------------------------------------
    corr_grid: int | None = None      # the paper's 4 pairs (Section 4.2.1); n: an n x n grid
    corr_batch: int | None = None     # every pair at every step; k: k drawn each step
    corr_scale: float = 1.0           # L_corr's weight is corr_weight x corr_scale (the paper's: 1)
    # --- the map stage's walks and losses beyond the paper's (off in the paper) ---------------
    walk_start: str = "zero"          # walks start from the zero state; from_pair: read from a pair
    anchored_walks: float = 0.0       # the share of walks that start at a pair, from its vision state
    pair_weight: float = 0.0          # L_pair: Gen^m's motion between two pairs arrives (0: none)
    map_pair_gain: bool = False       # the map's walks at the pairs' gain on Gen^m's motions
    pair_batch: int | None = None     # L_pair and the gain on k ordered pairs (None: every pair)
    consistency_weight: float = 0.0   # L_cons: a map frame's own state against a target (0: none)
    consistency_target: str = "walk"  # walk, from_pair, vision_from_pair (cogmap.stages.MapStage)
    consistency_feed_steps: int = 1   # L_cons's state: the frame seen this many steps
    path_weight: float = 0.0          # L_path: the walk's states against its walk in the dark
    # --- the goal state h_goal of navigation (Section 5.1) -----------------------------------
    goal_route: str = "held"          # the goal map frame itself; from_pair: dead reckoning from a pair
    goal_feed_steps: int = 1          # the frame seen once (Eq. 5's one-step state); n: held n steps
    goal_settle_steps: int = 0        # then run on n steps without input (the paper: none)
    pair_gain: bool = False           # from_pair's motion at the pairs' gain (False: as Gen^m gives it)

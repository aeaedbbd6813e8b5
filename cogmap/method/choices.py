"""The method as one typed object: every choice of the paper that a method may change, at the
paper's value. `conf/method/paper.yaml` is this dataclass as it stands; every other method file
builds on it and sets only the fields it changes, each with its reason, so that the file *is* the
method's difference from the paper. The map and navigate stages take the `method` node whole,
the pretrain stage its masks' fields; an unknown or mistyped field is refused as Hydra composes
(cogmap/config/schema.py). Gen^m, the one choice that is a network part, is the method file's
entry in the model's defaults list."""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from cogmap.config.checks import check_at_least, check_choice, check_number

WALK_STARTS = ("zero", "from_pair")
CONSISTENCY_TARGETS = ("walk", "from_pair", "vision_from_pair")
GOAL_ROUTES = ("held", "from_pair")


@dataclass
class Method:
    name: str = "paper"
    # --- the pretrain stage's masks (Section 3.3: one rate, mask.pretrain) -------------------
    train_masks: list[float] | None = None  # rates: each stretch of a sequence at one of them
    mask_stretch: float | None = None       # a stretch's mean steps (None: the whole sequence)
    align_weight: float | None = None       # two maskings' states pulled together (None: one)
    # --- the correspondence loss L_corr (Eq. 5) -------------------------------------------------
    corr_grid: int | None = None      # the paper's 4 pairs (Section 4.2.1); n: an n x n grid
    corr_batch: int | None = None     # every pair at every step; k: k drawn each step
    corr_weight: float = 1.0          # L_corr's weight against L_pred (the paper's: 1)
    # --- the map stage's walks and losses beyond the paper's (off in the paper) ---------------
    walk_start: str = "zero"          # walks start from the zero state; from_pair: read from a pair
    pair_weight: float = 0.0          # L_pair: Gen^m's motion between two pairs arrives (0: none)
    pair_batch: int | None = None     # L_pair and the pairs' gain on k ordered pairs (None: every pair)
    consistency_weight: float = 0.0   # L_cons: a map frame's own state against a target (0: none)
    consistency_target: str = "walk"  # walk, from_pair, vision_from_pair (cogmap.stages.MapStage)
    path_weight: float = 0.0          # L_path: the walk's states against its walk in the dark
    goal_weight: float = 0.0          # L_goal: walk frames read as the goal is, against a pair's dead reckoning
    goal_batch: int = 100             # L_goal's walk frames a step
    # --- the goal state h_goal of navigation (Section 5.1) -----------------------------------
    goal_route: str = "held"          # the goal map frame itself; from_pair: dead reckoning from a pair
    goal_feed_steps: int = 1          # the frame seen once (Eq. 5's one-step state); n: held n steps
    goal_settle_steps: int = 0        # then run on n steps without input (the paper: none)
    pair_gain: bool = False           # from_pair's motion at the pairs' gain (False: as Gen^m gives it)
    # --- the start state of navigation (Section 5.1) -----------------------------------------
    start_feed_steps: int = 1         # the start's vision frame seen once (Eq. 5); n: held n steps
    start_settle_steps: int = 0       # then run on n steps without input (the paper: none)
    # --- walls (a room with inner walls or obstacles; the paper's room has none) ---------------
    learn_walls: bool = False         # the walls stage teaches the network's MotionOutcome

    def __post_init__(self):
        if self.train_masks is not None:   # a plain list (Hydra hands a ListConfig over)
            self.train_masks = [float(rate) for rate in self.train_masks]
        for rate in self.train_masks or ():
            check_number("train_masks", rate, 0, 1, node="method")
        for key in ("mask_stretch", "align_weight", "corr_weight", "pair_weight",
                    "consistency_weight", "path_weight", "goal_weight"):
            check_number(key, getattr(self, key), 0, node="method")
        for key, lo in (("corr_grid", 2), ("corr_batch", 1), ("pair_batch", 1), ("goal_batch", 1),
                        ("goal_feed_steps", 1), ("goal_settle_steps", 0),
                        ("start_feed_steps", 1), ("start_settle_steps", 0)):
            check_at_least(key, getattr(self, key), lo, node="method")
        check_choice("walk_start", self.walk_start, WALK_STARTS, node="method")
        check_choice("consistency_target", self.consistency_target, CONSISTENCY_TARGETS,
                     node="method")
        check_choice("goal_route", self.goal_route, GOAL_ROUTES, node="method")

    def told_nothing(self) -> Method:
        """The method as it stands when the map stage is told nothing of where map and vision
        agree (Figure 8 (b)): whatever reads the correspondence places is off (no L_corr, no
        L_pair, no gain read from them, no L_goal, walks from the zero state, L_cons toward the
        walk's own states, the goal map frame seen)."""
        return dataclasses.replace(self, corr_weight=0.0, pair_weight=0.0, pair_gain=False,
                                   goal_weight=0.0,
                                   walk_start="zero", consistency_target="walk",
                                   goal_route="held")

"""The paper's ablations of the network (conf/ablation/): what the map stage is told and what it
starts from. Not a method: the method (conf/method/) runs as it is, less what an ablation takes
away."""
from __future__ import annotations

from dataclasses import dataclass


@dataclass
class Ablation:
    name: str = "none"
    correspondence: bool = True   # false: the map stage told nothing of the places (Figure 8 (b))
    reset_lstm: bool = False      # the shared LSTM re-initialised and trained with the map parts (Figure 9)

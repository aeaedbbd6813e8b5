"""States a run did not save, computed by rebuilding its network from the stage's config:
the untrained network's vision states (the probe control) and the start and goal states of the
navigation trials (for Figure 11 (b)). Both are small CPU jobs: only the unmasked frames (about
1 in 100) pass through an encoder."""
from __future__ import annotations

import numpy as np
import torch
from omegaconf import OmegaConf

from cogmap.analysis.rundir import Run
from cogmap.data import SequenceDataModule
from cogmap.runs.checkpoints import load_into
from cogmap.runs.trusted import build, resolved
from cogmap.sim import senses
from cogmap.stages.network import build_network
from cogmap.stages.prediction import held_out_states  # the stages' own definition of h_t


def stage_network(run: Run, stage: str, trained: bool = True) -> torch.nn.Module | None:
    """The network of a stage's config (drawn from the run's seed), with the weights the stage
    saved (trained) or as initialised, in eval mode; None where the stage has no config."""
    cfg = run.stage_config(stage)
    if cfg is None:
        return None
    where = f"{run.stage_dir(stage)}/config.yaml: model.net"
    net = build_network(resolved(cfg.model.net, where), run.seed,
                        make=lambda node, **parts: build(node, where, **parts))
    if trained:
        load_into(net, run.stage_dir(stage) / "model.pt")
    return net.eval()  # BatchNorm on running statistics, as in the stages' analyses


@torch.no_grad()
def untrained_vision_states(run: Run) -> dict[str, np.ndarray] | None:
    """h and positions of a freshly initialised CogMap (the run's model.net config and seed) on
    the run's held-out vision sequences, masked with the pretrain stage's prob_mask."""
    cfg = run.stage_config("pretrain")
    net = stage_network(run, "pretrain", trained=False)
    if net is None:
        return None
    # the sequence length the stage trained and evaluated on (a schedule may shorten it)
    steps = OmegaConf.select(cfg, "schedule.pretrain.steps", default=cfg.data.steps)
    # the held-out walks the stage was evaluated on (its config names vision's sense, but a
    # run's config of any age holds the data's settings)
    sense = OmegaConf.select(cfg, "modalities.vision.sense")
    data = SequenceDataModule(run.room, modality="vision",
                              sense=build(sense, f"{run.path}: vision's sense") if sense is not None else senses.vision,
                              data_dir=cfg.paths.data_dir, n_val=cfg.data.n_val, steps=steps,
                              seed=cfg.data.seed, batch_size=cfg.data.batch_size,
                              num_workers=cfg.data.num_workers)
    generator = torch.Generator().manual_seed(run.seed)
    states = held_out_states(net, "vision", data.val_dataloader(), cfg.stage.module.prob_mask,
                             generator, "cpu")
    return {"h": states["h"], "positions": states["positions"]}


@torch.no_grad()
def navigation_endpoint_states(run: Run) -> dict[str, np.ndarray] | None:
    """h_start = LSTM(Enc^vision(x_start)) and h_goal = LSTM(Enc^map(x_goal)) of each held-out
    trial, exactly as the navigate stage forms them (unmasked, zero motion, zero state, each
    frame held for the stage's feed steps and run on for its settle steps); h_goal from the
    robot's vision at the goal if the stage ran with goal_source=vision."""
    states = run.states("navigate")
    net = stage_network(run, "navigate", trained=True)
    if states is None or net is None:
        return None
    room = run.room
    module = run.stage_config("navigate").stage.module   # (in today's layout)
    method = module.get("method") or {}
    source = (module.get("diagnostic") or {}).get("goal_source", "map")
    settle = int(method.get("goal_settle_steps", 0) or 0)
    feed = int(method.get("goal_feed_steps", 1) or 1)
    render = room.vision if source == "vision" else room.external_map
    start_vision = torch.as_tensor(room.vision(states["nav_path"][:, 0]))
    goal_input = torch.as_tensor(render(states["nav_goal"]))
    # The stage saves its start and goal states (a goal read from a correspondence place needs
    # the stage's pairs); a run saved before it did forms them again here.
    h_goal = states["nav_goal_h"] if "nav_goal_h" in states else \
        net.settled_state(source, goal_input, feed, settle).numpy()
    start_feed = int(method.get("start_feed_steps", 1) or 1)
    start_settle = int(method.get("start_settle_steps", 0) or 0)
    h_start = states["nav_start_h"] if "nav_start_h" in states else net.settled_state(
        "vision", start_vision, start_feed, start_settle).numpy()
    return {"h_start": h_start, "start_feed_steps": start_feed, "start_settle_steps": start_settle,
            "h_goal": h_goal, "goal_source": source,
            "goal_route": method.get("goal_route", "held")}

"""A config saved by an earlier cogmap, said in today's layout, so that a saved run still
resumes, is still shared and still loads: a key that moved is read at its place now, a choice the
config now states otherwise is said as it is now, and an option since removed is dropped where
it was at the value the code now always has (anywhere else the run stays another run, and the
comparison names the key)."""
from __future__ import annotations

import copy

# Keys a config saved with an earlier layout may hold where the config now keeps them
# elsewhere: such a run is compared with the value at its place now (a method named its Gen^m's
# class; the model's Gen^m option now gives it, as model.net.motion_generator._target_; the
# pretraining's rates, stretches and pull were root mask keys).
MOVED = {"method.motion_generator": "model.net.motion_generator._target_",
         "mask.pretrain_mix": "method.train_masks", "mask.pretrain_stretch": "method.mask_stretch",
         "mask.pretrain_align": "method.align_weight"}
# Saved keys whose value the config now states with another key: (key, value) -> (key, value).
# The full model's ablation weighted L_corr 1, which is what telling the map stage the places
# means now; the no_corr runs of before kept the other uses of the places, so they stay another
# run.
RESTATED = {("ablation.corr_weight", 1.0): ("ablation.correspondence", True)}
# Options removed, each with the value the code now always has.
REMOVED = {"method.corr_scale": 1.0, "method.anchored_walks": 0.0, "method.map_pair_gain": False,
           "method.consistency_feed_steps": 1, "stage.anchored_walks": 0.0}
# Keys added since, each with the value that every run saved before it had: how the robot
# walked (the paper's random-destination walk, all there was).
ADDED = {"data.walk": {"_target_": "cogmap.sim.walk_models.RandomDestinationWalk"}}
# The stage modules once took the method's, the ablation's and the probes' keys one by one;
# they now take those nodes whole (stage.module.method, .ablation, .diagnostic).
STAGE_NODES = ("method", "ablation", "diagnostic")
# Their keys as they were, flat in stage.module: key then -> (node now, key now). The map
# stage's own "pair_gain" (its walks at the pairs' gain, off in every shipped method) and
# "constant_lr_parts" (empty) are no options now: dropped at those values.
METHOD_KEYS = ("corr_grid", "corr_batch", "corr_weight", "walk_start", "pair_weight", "pair_batch",
               "consistency_weight", "consistency_target", "path_weight", "goal_route",
               "goal_feed_steps", "goal_settle_steps", "pair_gain")
FLAT_STAGE_KEYS = {
    **{key: ("method", key) for key in METHOD_KEYS},
    "correspondence": ("ablation", "correspondence"), "reset_lstm": ("ablation", "reset_lstm"),
    "motion_source": ("diagnostic", "motion_source"), "unit_motion": ("diagnostic", "unit_motion"),
    "diagnostics": ("diagnostic", "map_diagnostics"), "goal_source": ("diagnostic", "goal_source"),
}
MAP_STAGE, NAVIGATE_STAGE = "cogmap.stages.MapStage", "cogmap.stages.NavigateStage"
FLAT_REMOVED = {MAP_STAGE: {"corr_scale": 1.0, "consistency_feed_steps": 1,
                            "constant_lr_parts": [], "pair_gain": False},
                NAVIGATE_STAGE: {}}
# The navigate stage's test controllers, now its room_test node.
ROOM_TEST_KEYS = ("reference_prob_mask", "steering_gain", "route_clearance", "imagined_route")


def _parent(saved: dict, path: str, make: bool):
    node = saved
    for key in path.split(".")[:-1]:
        if not isinstance(node, dict) or (key not in node and not make):
            return None
        node = node.setdefault(key, {})
    return node if isinstance(node, dict) else None


def _node(saved: dict, path: str) -> dict | None:
    node = saved
    for key in path.split("."):
        if not isinstance(node, dict) or key not in node:
            return None
        node = node[key]
    return node if isinstance(node, dict) else None


def _pop(saved: dict, path: str, default="<unset>"):
    parent = _parent(saved, path, make=False)
    leaf = path.rsplit(".", 1)[-1]
    return parent.pop(leaf) if parent is not None and leaf in parent else default


def in_todays_layout(saved: dict) -> dict:
    """A plain saved config (a run's run_config.yaml or a stage's config.yaml) as today's
    layout holds it; the argument is left as it was."""
    saved = copy.deepcopy(saved)
    for was, now in MOVED.items():
        value = _pop(saved, was)
        if value != "<unset>" and (parent := _parent(saved, now, make=True)) is not None:
            parent.setdefault(now.rsplit(".", 1)[-1], value)
            if now.startswith("method.") and (module_method := _node(saved, "stage.module.method")):
                # a stage that takes the method whole saved it before the field was the method's
                module_method.setdefault(now.rsplit(".", 1)[-1], value)
    for (was, value), (now, stated) in RESTATED.items():
        parent = _parent(saved, was, make=False)
        if parent is None or parent.get(was.rsplit(".", 1)[-1], "<unset>") != value:
            continue
        parent.pop(was.rsplit(".", 1)[-1])
        if (new_parent := _parent(saved, now, make=True)) is not None:
            new_parent.setdefault(now.rsplit(".", 1)[-1], stated)
    for key, always in REMOVED.items():
        parent = _parent(saved, key, make=False)
        if parent is not None and parent.get(key.rsplit(".", 1)[-1], "<unset>") == always:
            parent.pop(key.rsplit(".", 1)[-1])
    for key, then in ADDED.items():
        parent = _parent(saved, key, make=False)
        if parent is not None and key.rsplit(".", 1)[-1] not in parent:
            parent[key.rsplit(".", 1)[-1]] = copy.deepcopy(then)
    _stage_module_nodes(saved)
    return saved


def _stage_module_nodes(saved: dict) -> None:
    """A stage module saved with the method's keys flat: the run's own method, ablation and
    probes as its nodes, each flat key dropped where it says what its node says (else kept, so
    that the run stays another run)."""
    stage = saved.get("stage")
    module = stage.get("module") if isinstance(stage, dict) else None
    if not isinstance(module, dict) or any(node in module for node in STAGE_NODES) or \
            module.get("_target_") not in FLAT_REMOVED:
        return
    target = module["_target_"]
    for node in STAGE_NODES:
        if isinstance(saved.get(node), dict):
            module[node] = copy.deepcopy(saved[node])
    for key, value in FLAT_REMOVED[target].items():
        if module.get(key, "<unset>") == value:
            module.pop(key)
    for key, (node, field) in FLAT_STAGE_KEYS.items():
        if key not in module or not isinstance(module.get(node), dict) or \
                (target == MAP_STAGE and key == "pair_gain"):   # (the map's own, not the goal's)
            continue
        now = module[node].get(field, _method_default(field) if node == "method" else "<unset>")
        if now == module[key]:
            module.pop(key)
    if target == NAVIGATE_STAGE:
        for key in ROOM_TEST_KEYS:
            if key in module:
                module.setdefault("room_test", {})[key] = module.pop(key)
    if target == MAP_STAGE and "goal_places" in module:
        datamodule = saved.get("modalities", {}).get("map", {}).get("datamodule")
        if isinstance(datamodule, dict):
            datamodule.setdefault("goal_places", module.pop("goal_places"))


def _method_default(field: str):
    from dataclasses import fields
    from cogmap.method import Method
    return next((f.default for f in fields(Method) if f.name == field), "<unset>")

"""Model files: a stage's network saved with what builds it, passing weights from one stage to
the next (init_from), with errors that say what to do."""
from __future__ import annotations

import pickle
from pathlib import Path

import torch
from torch import nn

from cogmap.errors import CogmapError
from cogmap.runs.io import save_torch

FORMAT = "cogmap-model-2"   # -2: the network's config beside the weights
FORMATS = ("cogmap-model-1", FORMAT)
# Parts a network may have that a checkpoint written before them lacks: absent from it, they keep
# their initialisation (an untaught MotionOutcome, which the network does not call).
LATER_PARTS = ("outcome",)


def save_model(net: nn.Module, path: str | Path, stage: str,
               net_config: dict | None = None) -> None:
    """The weights, the stage that wrote them and, as plain data (loadable with
    weights_only=True), the config node that builds the network (model.net, resolved)."""
    save_torch(path, {"format": FORMAT, "stage": stage, "net": net_config,
                      "state_dict": net.state_dict()})


def load_model(path: str | Path) -> nn.Module:
    """The network in a model.pt, built from the file alone (its config node, instantiated)
    and loaded with its weights, in eval mode."""
    from cogmap.runs.trusted import build   # (hydra's import is not free; only this needs it)
    obj = _read(path)
    if not isinstance(obj, dict) or not obj.get("net"):
        raise CogmapError(f"{path} does not say how to build its network (written before model "
                          f"files did): build the network from the stage's config.yaml "
                          f"(model.net) and use load_into")
    net = build(obj["net"], f"{path}: net")
    load_into(net, path)
    return net.eval()


def read_state_dict(path: str | Path, requires: str | None = None) -> tuple[dict, str | None]:
    """The network weights in a model.pt (or a Lightning .ckpt of a stage) and the stage that
    wrote them."""
    obj = _read(path, requires)
    if isinstance(obj, dict) and obj.get("format") in FORMATS:
        return obj["state_dict"], obj.get("stage")
    if isinstance(obj, dict) and "state_dict" in obj:  # a Lightning checkpoint of a stage
        state = {k[len("net."):]: v for k, v in obj["state_dict"].items() if k.startswith("net.")}
        if state:
            return state, None
    raise CogmapError(f"init_from={path} holds no cogmap network weights")


def _read(path: str | Path, requires: str | None = None):
    path = Path(path)
    if not path.is_file():
        hint = f": run stage '{requires}' first, then pass its model.pt" if requires else ""
        raise CogmapError(f"init_from={path} does not exist{hint}")
    try:
        return torch.load(path, map_location="cpu", weights_only=True)
    except Exception as err:  # torch raises many kinds for a damaged file
        raise CogmapError(f"init_from={path} is not a readable checkpoint "
                          f"(truncated or corrupt?): {type(err).__name__}") from None


def load_into(net: nn.Module, path: str | Path, requires: str | None = None,
              fresh: tuple[str, ...] = ()) -> list[str]:
    """Load init_from weights into `net`; refuse, naming the first mismatch, if they do not fit.

    `fresh` names parts (e.g. 'motion_generator') that the stage trains from their first step
    on, so an earlier stage's checkpoint holds only their untrained initialisation: where such
    a part's weights do not fit this model (another architecture chosen by config), the part
    keeps its own initialisation instead. Returns the parts started that way."""
    state, _ = read_state_dict(path, requires)
    own = net.state_dict()
    absent = [part for part in LATER_PARTS if any(_in_parts(k, [part]) for k in own)
              and not any(_in_parts(k, [part]) for k in state)]
    started_fresh = [part for part in fresh if not _part_fits(part, state, own)]
    state = {k: v for k, v in state.items() if not _in_parts(k, started_fresh)}
    own_loaded = {k: v for k, v in own.items() if not _in_parts(k, [*started_fresh, *absent])}
    missing = sorted(set(own_loaded) - set(state))
    unexpected = sorted(set(state) - set(own_loaded))
    if missing or unexpected:
        name = (missing or unexpected)[0]
        where = "missing from" if missing else "unknown to this model, found in"
        raise CogmapError(f"init_from={path} does not fit the model: '{name}' is {where} the "
                          f"checkpoint ({len(missing)} missing, {len(unexpected)} unexpected)")
    for name, tensor in state.items():
        if tuple(tensor.shape) != tuple(own[name].shape):
            raise CogmapError(
                f"init_from={path} does not fit the model: '{name}' is {tuple(tensor.shape)} "
                f"in the checkpoint but {tuple(own[name].shape)} here (is model.* the same, "
                f"e.g. model.hidden_size?)")
    net.load_state_dict(state, strict=not (started_fresh or absent))
    return started_fresh


def _in_parts(key: str, names) -> bool:
    """Is a state-dict key one of the named parts' ('motion_generator', 'encoders.map', ...)?"""
    return any(key.startswith(name + ".") for name in names)


def _part_fits(part: str, state: dict, own: dict) -> bool:
    theirs = {k: tuple(v.shape) for k, v in state.items() if _in_parts(k, [part])}
    mine = {k: tuple(v.shape) for k, v in own.items() if _in_parts(k, [part])}
    return theirs == mine


def check_resumable(path: str) -> None:
    """A damaged checkpoint is reported, never half-used; one that holds anything but plain
    data (tensors, numbers, strings, containers) is refused unread, since unpickling it could
    run code of its author's choosing."""
    if not Path(path).is_file():
        raise CogmapError(f"ckpt_path={path} does not exist")
    try:
        torch.load(path, map_location="cpu", weights_only=True)
    except pickle.UnpicklingError:
        raise CogmapError(f"checkpoint {path} holds more than plain data (objects that would run "
                          f"code when loaded), so it is refused; cogmap writes no such file: "
                          f"delete it to restart this stage from scratch") from None
    except Exception as err:  # a truncated zip, ...
        raise CogmapError(f"checkpoint {path} is unreadable ({type(err).__name__}); delete it "
                          f"to restart this stage from scratch") from None


def kept_checkpoint(last: Path) -> str:
    """What a diverged stage leaves to resume from, said as it is."""
    if not last.is_file():
        return "no checkpoint had been saved yet"
    try:
        ckpt = torch.load(last, map_location="cpu", weights_only=True)
        finite = all(torch.isfinite(t).all() for t in ckpt["state_dict"].values()
                     if t.is_floating_point())
    except Exception:
        return f"the checkpoint {last} is unreadable"
    if not finite:
        return f"the checkpoint {last} holds non-finite values too: delete it"
    return (f"the last checkpoint ({last}, after epoch {ckpt['epoch'] + 1}) is finite and kept; "
            f"lower the learning rate before resuming from it")

"""Library messages that tell a cogmap user nothing, silenced so that the ones that matter show.

Each is matched by its own text, so that anything else from the same library still reaches the
log."""
from __future__ import annotations

import logging
import warnings

# Frozen parts are in eval mode on purpose: their batch-norm statistics must not move (see
# cogmap/stages/base.py). Lightning warns about every such module at the start of each stage.
EVAL_MODE = r"Found \d+ module\(s\) in eval mode at the start of training"
# Lightning 2.6 calls a torch.utils._pytree API that torch deprecates; nothing we can change.
LEAFSPEC = r"`isinstance\(treespec, LeafSpec\)` is deprecated"
# An advertisement for a cloud service, printed by every Trainer.
TIP = "💡 Tip:"
# rank_zero_info logs through whichever of these Lightning imported last
RANK_ZERO_LOGGERS = ("lightning.pytorch.utilities.rank_zero", "lightning.fabric.utilities.rank_zero")


class _DropTips(logging.Filter):
    def filter(self, record: logging.LogRecord) -> bool:
        return not str(record.msg).startswith(TIP)


def silence_library_noise() -> None:
    warnings.filterwarnings("ignore", message=EVAL_MODE)
    warnings.filterwarnings("ignore", message=LEAFSPEC)
    for name in RANK_ZERO_LOGGERS:
        logger = logging.getLogger(name)
        if not any(isinstance(f, _DropTips) for f in logger.filters):
            logger.addFilter(_DropTips())

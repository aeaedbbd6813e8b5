import sys, glob
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator
for d in sorted(glob.glob("outputs/nav53/s*_*/")):
    ev = glob.glob(d + "tb/**/events.*", recursive=True)
    if not ev: continue
    v = []
    for e in sorted(ev):
        acc = EventAccumulator(e); acc.Reload()
        if "val/error" in acc.Tags()["scalars"]: v += acc.Scalars("val/error")
    if not v: continue
    print(d, "val/error last", round(v[-1].value, 4), "min", round(min(x.value for x in v), 4), "epochs", len(v))

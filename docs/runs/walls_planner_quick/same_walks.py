"""Walks with the robot's corner fix against without: identical positions where they should be."""
import numpy as np, dataclasses
import cogmap.sim.motion as motion
from cogmap.commands.world import load_room
from cogmap.data.generate import walks, rng_for
from cogmap.sim.walls import lengthened
new_move = motion.move
def old_move(room, pos, m):
    saved = motion.lengthened
    motion.lengthened = lambda seg, by: lengthened(seg, by * 2)
    try: return new_move(room, pos, m)
    finally: motion.lengthened = saved
for name in ("doorway", "pillar", "chambers"):
    base = load_room(name)
    for into in (0.0, 1.0):
        room = dataclasses.replace(base, walk_into_walls=into)
        out = {}
        for tag, mv in (("new", new_move), ("old", old_move)):
            motion.move = mv
            import cogmap.sim.room as R; R._move = mv
            out[tag] = walks(room, 2000, 50, rng_for(0, "vision", "train"))["positions"]
        differ = np.any(out["new"] != out["old"], axis=(1, 2))
        print(name, "walk_into_walls", into, "walks differing", int(differ.sum()), "of", len(differ))

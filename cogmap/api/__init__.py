"""cogmap from Python: load a finished run, feed it walks, probe it, navigate with it, draw it.

    run = cogmap.load_run("outputs/pipeline/<time>")
    states = run.walk_states("vision", n=20)          # h (20, T, 128), positions (20, T, 2), ...
    probe = run.position_probe()                        # fitted on vision states
    probe.read(run.place_states("map", [[5.0, -3.0]]))  # where a map frame puts the robot
    trials = run.navigate(starts, goals)                # path, error, baselines
    run.figure11(trials)
"""
from cogmap.api.load import LoadedRun, load_run

__all__ = ["LoadedRun", "load_run"]

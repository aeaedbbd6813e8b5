import sys, numpy as np, torch
import cogmap
torch.set_num_threads(1)
run = cogmap.load_run(sys.argv[1])
m = run.module("map")
rng = np.random.default_rng(123)
half = run.room.half_size
pos = rng.uniform(-half * 0.9, half * 0.9, size=(400, 2)).astype(np.float32)
mapf = cogmap.api.inputs.sensed(run, "map", pos)
probe = run.position_probe()
net = run.net
err = lambda h: float(np.linalg.norm(probe.read(h.numpy()) - pos, axis=1).mean())
with torch.no_grad():
    for k in (1, 2):
        own = net.held_state("map", mapf, k)
        print(sys.argv[1], "k", k, " ".join(f"s{s}={err(net.lstm.run_on(own, s)):.3f}" for s in (0, 1, 2, 3, 5, 10, 30)))

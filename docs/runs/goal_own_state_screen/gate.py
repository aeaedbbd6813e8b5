"""Gate: how well do candidate teachers / goal states read, on a finished map stage."""
import sys, numpy as np, torch
import cogmap
torch.set_num_threads(1)
run = cogmap.load_run(sys.argv[1])
m = run.module("map")
rng = np.random.default_rng(123)
half = run.room.half_size
pos = rng.uniform(-half * 0.9, half * 0.9, size=(400, 2)).astype(np.float32)
mapf = cogmap.api.inputs.sensed(run, "map", pos)
vis = cogmap.api.inputs.sensed(run, "vision", pos)
probe = run.position_probe()
net = run.net
err = lambda h: float(np.linalg.norm(probe.read(h.numpy()) - pos, axis=1).mean())
with torch.no_grad():
    dr = net.state_from_pair("map", mapf, m.anchor_vision, m.anchor_map, m.gain)[0]
    print("dead reckoned", err(dr))
    print("vision one-step", err(net.state_of("vision", vis)[0]))
    seen = net.decode("vision", dr)
    print("decoded-vision mse to true vision", float((seen - vis).pow(2).mean()))
    print("vision_from_pair one-step", err(net.state_of("vision", seen)[0]))
    for k in (1, 2, 5, 10):
        print("map held", k, err(net.held_state("map", mapf, k)[0]))
    # settled: vision one-step run on s steps, and read
    for s in (0, 5, 30):
        print("vision one-step settled", s, err(net.lstm.run_on(net.state_of("vision", vis), s)))
        print("vfp settled", s, err(net.lstm.run_on(net.state_of("vision", seen), s)))

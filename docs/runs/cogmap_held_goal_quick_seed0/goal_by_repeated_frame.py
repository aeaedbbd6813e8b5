"""Does feeding the goal's map frame for k steps (zero motion, from the zero state) put the goal
state where the map walks' states of that place are? Read with a probe fitted on masked vision
walk states, at 400 drawn places of the validation stream. sys.argv[1]: a map stage directory."""
import sys
import numpy as np, torch
from omegaconf import OmegaConf
from hydra.utils import instantiate
from sklearn.linear_model import LinearRegression
from cogmap.checkpoints import read_state_dict
from cogmap.data.modules import MapDataModule
from cogmap.models import sample_keep_mask
from cogmap.sim import senses, random_destination_walk
d = sys.argv[1]
cfg = OmegaConf.load(f"{d}/config.yaml")
net = instantiate(cfg.model.net); net.load_state_dict(read_state_dict(f"{d}/model.pt")[0], strict=False); net.eval()
room = instantiate(cfg.room)
g = MapDataModule(room, modality="map", sense=senses.external_map, data_dir="/tmp/diagdata").goal_places(400, "val")
pos, mot = random_destination_walk(room, np.random.default_rng(5), 60, 25)
with torch.no_grad():
    vis = torch.as_tensor(room.vision(pos.reshape(-1, 2))).view(60, 26, 3, 16, 64)
    keep = sample_keep_mask(60, 25, 0.99, generator=torch.Generator().manual_seed(0))
    hv = net.predict("vision", vis, torch.as_tensor(mot), keep)["h"].numpy().reshape(-1, 128)
    probe = LinearRegression().fit(hv, pos[:, 1:].reshape(-1, 2))
    f = net.encode("map", torch.as_tensor(g["map"]))
    for k in (1, 2, 5, 10, 25):
        h, _ = net.lstm(f[:, None].expand(-1, k, -1), f.new_zeros(len(f), k, 2))
        for settle in (0, 30):
            state_h = h[:, -1]
            if settle:
                c = None  # settle from the full state
                _, (hs, cs) = net.lstm(f[:, None].expand(-1, k, -1), f.new_zeros(len(f), k, 2))
                state_h = net.lstm.run_on((hs, cs), settle)
            err = np.linalg.norm(probe.predict(state_h.numpy()) - g["positions"], axis=1).mean()
            print(f"goal frame fed {k:2d} steps, settled {settle:2d}: error {err:.2f}")

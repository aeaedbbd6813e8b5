"""Where do a map stage's one-step map states land, read by the vision probe? An affine fit
of the read positions against the true ones says whether the map's sheet is vision's, rotated,
reflected or squashed."""
import sys, numpy as np, torch
from omegaconf import OmegaConf
from hydra.utils import instantiate
from sklearn.linear_model import LinearRegression
from cogmap.checkpoints import read_state_dict
from cogmap.data.modules import MapDataModule
from cogmap.sim import senses
d = sys.argv[1]; ck = sys.argv[2] if len(sys.argv) > 2 else f"{d}/checkpoints/last.ckpt"
cfg = OmegaConf.load(f"{d}/config.yaml")
net = instantiate(cfg.model.net); state, _ = read_state_dict(ck)
net.load_state_dict(state, strict=False); net.eval()
room = instantiate(cfg.room)
dm = MapDataModule(room, modality="map", sense=senses.external_map, data_dir="/tmp/diagdata")
g = dm.goal_places(400, "test"); c = dm.correspondence(None)
with torch.no_grad():
    hv = net.state_of("vision", torch.as_tensor(g["vision"]))[0].numpy()
    hm = net.state_of("map", torch.as_tensor(g["map"]))[0].numpy()
    hmc = net.state_of("map", torch.as_tensor(c["map"]))[0].numpy()
    hvc = net.state_of("vision", torch.as_tensor(c["vision"]))[0].numpy()
probe = LinearRegression().fit(hv, g["positions"])
read = probe.predict(hm)
print("goal error", np.linalg.norm(read - g["positions"], axis=1).mean())
aff = LinearRegression().fit(g["positions"], read)
print("read = M p + b: M =", np.round(aff.coef_, 2).tolist(), "b =", np.round(aff.intercept_, 2).tolist(), "R2", round(aff.score(g["positions"], read), 3))
print("corr places read:", np.round(probe.predict(hmc), 1).tolist(), "vision:", np.round(probe.predict(hvc), 1).tolist())

# walk states: the map walks driven by Gen^m, read by a probe fitted on vision walk states
from cogmap.sim import random_destination_walk
from cogmap.models import sample_keep_mask
rng = np.random.default_rng(5)
pos, mot = random_destination_walk(room, rng, 40, 25)
gen = torch.Generator().manual_seed(0)
with torch.no_grad():
    vis = torch.as_tensor(room.vision(pos.reshape(-1, 2))).view(40, 26, 3, 16, 64)
    keep = sample_keep_mask(40, 25, 0.99, generator=gen)
    hvw = net.predict("vision", vis, torch.as_tensor(mot), keep)["h"].numpy().reshape(-1, 128)
    maps = torch.as_tensor(room.external_map(pos.reshape(-1, 2))).view(40, 26, 3, 64, 64)
    f = net.encode("map", maps.flatten(0, 1)).view(40, 26, -1)
    m = net.generate_motions(f, maps)
    keep = sample_keep_mask(40, 25, 0.8, generator=gen)
    hmw = net.predict_from_features("map", f[:, :25] * keep[..., None], m)["h"].numpy().reshape(-1, 128)
p1 = pos[:, 1:].reshape(-1, 2)
wprobe = LinearRegression().fit(hvw, p1)
read = wprobe.predict(hmw)
print("map walk states via vision walk probe: error", np.linalg.norm(read - p1, axis=1).mean())
aff = LinearRegression().fit(p1, read)
print("  read = M p + b: M =", np.round(aff.coef_, 2).tolist(), "b =", np.round(aff.intercept_, 2).tolist(), "R2", round(aff.score(p1, read), 3))
gm = LinearRegression().fit(m.numpy().reshape(-1, 2), mot.reshape(-1, 2))
print("  true motion = K gen + e: K =", np.round(gm.coef_, 2).tolist(), "R2", round(gm.score(m.numpy().reshape(-1, 2), mot.reshape(-1, 2)), 3))

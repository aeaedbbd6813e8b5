"""Gate: does L_pair alone turn Gen^m's A to the room's axes? a map stage's Gen^m (sys.argv[1]: its directory; run D's follows the square in a rotated frame), the pretrained LSTM, only A trains on L_pair."""
import sys
import numpy as np, torch, torch.nn.functional as F
from omegaconf import OmegaConf
from hydra.utils import instantiate
from sklearn.linear_model import LinearRegression
from cogmap.checkpoints import read_state_dict
from cogmap.data.modules import MapDataModule
from cogmap.sim import senses, random_destination_walk
torch.manual_seed(0)
cfg = OmegaConf.load(f"{sys.argv[1]}/config.yaml")
net = instantiate(cfg.model.net); state, _ = read_state_dict(f"{sys.argv[1]}/checkpoints/last.ckpt")
net.load_state_dict(state, strict=False)
room = instantiate(cfg.room)
dm = MapDataModule(room, modality="map", sense=senses.external_map, data_dir="/tmp/diagdata")
anchors = dm.correspondence(None)
av, am = torch.as_tensor(anchors["vision"]), torch.as_tensor(anchors["map"])
gen = net.motion_generator; gen.eval()
for p in net.parameters(): p.requires_grad_(False)
gen.to_motion.weight.requires_grad_(True)
opt = torch.optim.Adam([gen.to_motion.weight], lr=1e-3)
pos, mot = random_destination_walk(room, np.random.default_rng(3), 20, 25)
maps = torch.as_tensor(room.external_map(pos.reshape(-1, 2))).view(20, 26, 3, 64, 64)
def K():
    with torch.no_grad(): m = gen(maps).numpy().reshape(-1, 2)
    fit = LinearRegression().fit(m, mot.reshape(-1, 2)); return np.round(fit.coef_, 2).tolist(), round(fit.score(m, mot.reshape(-1,2)), 3)
n = 4; i, j = torch.meshgrid(torch.arange(n), torch.arange(n), indexing="ij"); i, j = i[i != j], j[i != j]
print("before", K())
for step in range(301):
    frames = torch.stack([am[i], am[j]], 1)
    motion = gen(frames)[:, 0]
    steps = int(motion.detach().norm(dim=-1).max().ceil().clamp(1, 50))
    with torch.no_grad():
        start = net.state_of("vision", av[i]); target = net.lstm.run_on(net.state_of("vision", av[j]), steps)
    h, _ = net.lstm(motion.new_zeros(len(i), steps, 64), (motion / steps)[:, None].expand(-1, steps, -1), start)
    loss = F.mse_loss(h[:, -1], target)
    opt.zero_grad(); loss.backward(); opt.step()
    if step % 50 == 0: print(step, float(loss), K())

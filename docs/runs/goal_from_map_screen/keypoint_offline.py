import sys, numpy as np, torch
sys.path.insert(0, str(__import__('pathlib').Path(__file__).resolve().parents[3]))
from cogmap.sim import Room, random_destination_walk
from cogmap.models.keypoint_generator import KeypointMotionGenerator
torch.manual_seed(0)
import os
room = Room(**({'obstacles': [[-3.0,-3.0,3.0,3.0]]} if os.environ.get('ROOM')=='pillar' else {'inner_walls': [[[0.0,-10.0],[0.0,-2.0]],[[0.0,2.0],[0.0,10.0]]]} if os.environ.get('ROOM')=='doorway' else {}))
def frames(n, steps, seed):
    pos,_ = random_destination_walk(room, np.random.default_rng(seed), n, steps)
    return torch.as_tensor(room.external_map(pos.reshape(-1,2)).reshape(n, steps+1, 3, 64, 64)), pos
gen = KeypointMotionGenerator(channels=int(os.environ.get('CH',8)), frames_per_step=int(os.environ.get('FPS',100)))
opt = torch.optim.Adam(gen.parameters(), lr=float(sys.argv[1]) if len(sys.argv)>1 else 1e-3)
test, tpos = frames(20, 25, 99)
def r2():
    gen.eval()
    with torch.no_grad(): c = gen.coordinates(test.flatten(0,1)).numpy()
    gen.train()
    p = tpos.reshape(-1,2); X = np.c_[c, np.ones(len(c))]
    w,*_ = np.linalg.lstsq(X, p, rcond=None); res = p - X@w
    cc=c.reshape(20,26,2); pp=tpos; dc=(cc[:,1:]-cc[:,:-1]).reshape(-1,2); dp=(pp[:,1:]-pp[:,:-1]).reshape(-1,2)
    w2,*_=np.linalg.lstsq(dc,dp,rcond=None); r=dp-dc@w2; mr2=1-(r**2).sum()/((dp-dp.mean(0))**2).sum()
    return round(1 - (res**2).sum()/((p-p.mean(0))**2).sum(),4), round(np.linalg.norm(res,axis=1).mean(),3), 'motionR2', round(mr2,4)
for step in range(int(os.environ.get('STEPS',401))):
    f,_ = frames(10, 25, step)
    gen(f); loss = gen.own_loss(f.flatten(0,1))
    opt.zero_grad(); loss.backward(); opt.step()
    if step % 100 == 0: print(step, float(loss), r2(), float(gen.log_beta.exp()**30))

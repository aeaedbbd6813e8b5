import os, sys, torch
from torch import nn
sys.path.insert(0, str(__import__('pathlib').Path(__file__).resolve().parents[3]))
import cogmap.models.keypoint_generator as K
V=os.environ.get('VAR','energy')
class G(K.KeypointMotionGenerator):
    def __init__(self, **kw):
        super().__init__(**kw)
        if V in ('energy','both'):
            self.stamp = nn.Parameter(torch.zeros(1,1,7,7))
        if V in ('sqin','both'):
            pass
    def weights(self, frames):
        beta = (self.log_beta * self.lr_scale).exp()
        d = frames - self.running_frame
        x = d.pow(2) if V in ('sqin','both') else d
        scores = self.score(x).flatten(1) * beta
        return scores.softmax(dim=1).view(-1, *frames.shape[-2:])
    def own_loss(self, frames):
        chosen = torch.linspace(0, len(frames) - 1, min(self.frames_per_step, len(frames))).long()
        frames = frames[chosen]
        mass = self.weights(frames)[:, None]
        drawn = nn.functional.conv2d(mass, self.stamp * self.lr_scale, padding=3)
        d = frames - self.running_frame
        target = d.pow(2).sum(1, keepdim=True) if V in ('energy','both') else d
        return (target - drawn).pow(2).mean()
K.KeypointMotionGenerator = G
exec(open(__import__('pathlib').Path(__file__).with_name('keypoint_offline.py')).read().replace('from cogmap.models.keypoint_generator import KeypointMotionGenerator','KeypointMotionGenerator=G'))

"""Gen^m's motion between two map frames against the true displacement: the linear fit
true = K gen + e over 400 pairs of random places (K = I: the room's axes and scale)."""
import sys, numpy as np, torch, cogmap
from cogmap.api import inputs
from sklearn.linear_model import LinearRegression
run = cogmap.load_run(sys.argv[1]); net = run.net
rng = np.random.default_rng(7)
a = rng.uniform(-8, 8, (400, 2)); b = rng.uniform(-8, 8, (400, 2))
for name, (p, q) in {"far (random pairs)": (a, b), "near (within 2)": (a, np.clip(a + rng.uniform(-2, 2, a.shape), -8, 8))}.items():
    with torch.no_grad():
        m = net.motion_between("map", inputs.sensed(run, "map", p), inputs.sensed(run, "map", q)).numpy()
    fit = LinearRegression(fit_intercept=False).fit(m, q - p)
    err = np.linalg.norm(fit.predict(m) - (q - p), axis=1).mean()
    raw = np.linalg.norm(m - (q - p), axis=1).mean()
    print(f"{name}: K = {np.round(fit.coef_, 2).tolist()}, |gen - true| {raw:.2f}, after K {err:.2f}")

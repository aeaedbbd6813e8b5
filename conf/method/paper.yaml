# The paper's method exactly: Gen^m of Figure 7 (a), the four correspondence pairs of Section
# 4.2, and the one-step goal state of Eq. 5. `method=paper` reproduces it on any schedule.
name: paper
# Gen^m: the model's own, Figure 7 (a) (conf/model/motion_generator/recurrent.yaml).
corr_grid: null          # L_corr on the paper's 4 pairs; n: on an n x n grid of places
corr_batch: null         # L_corr on every pair at every step; k: on k of them, drawn each step
goal_route: held         # h_goal from the goal map frame itself (from_pair: by dead reckoning from a pair)
goal_feed_steps: 1       # ... seen once; n: held n steps with zero motion
goal_settle_steps: 0     # h_goal is the one-step state; n: run on for n steps without input

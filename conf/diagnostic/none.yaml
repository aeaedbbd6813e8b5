# The paper's method, nothing changed. The other options of this group are diagnostics, NOT the
# paper's method: each changes one thing in the map or navigate stage, so that a whole pipeline,
# or a sweep over them (cogmap-pipeline -m diagnostic=none,walk_motion,displacement_dense),
# shows where the method fails and what it would take (docs/findings.md). The stage configs
# read these keys (conf/stage/map.yaml, navigate.yaml; conf/model/cogmap.yaml); a run's report
# shows a diagnostic run as "<ablation>+<diagnostic>", never as the paper's method.
name: none
motion_generator: cogmap.models.MotionGenerator  # Gen^m of Figure 7 (a); or cogmap.models.DisplacementMotionGenerator (ours)
motion_source: gen   # map: what drives the shared LSTM: gen (Gen^m's motions), walk (the walk's own displacements), zero (none)
unit_motion: false   # map: Gen^m's motions scaled to unit length, as the robot's are
corr_grid: null      # map: L_corr on an n x n grid of places instead of the paper's 4 pairs
goal_source: map     # navigate: the goal state from the goal map (the paper) or from the robot's own vision at the goal
goal_settle_steps: 0  # navigate: the goal state run on for n steps without input or motion before L_nav compares it (0: the paper's one-step state)

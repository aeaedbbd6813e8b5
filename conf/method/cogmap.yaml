# cogmap's method: the paper's, with the three departures that measurements show are needed
# for the map to be read and for navigation to reach its goal. Each is one key; set it back to
# the paper's value (conf/method/paper.yaml) to see what it does. The figures behind each, with
# their commands, are in docs/findings.md.
defaults:
  - paper
  - _self_
name: cogmap
# 1. Gen^m in displacement form, m_t = g(f_{t+1}) - g(f_t) (cogmap/models/displacement_generator.py).
#    The paper's Gen^m sees the next map frame and codes in its two outputs where the square
#    goes instead of how it moved: its motions explain 0.1-6 % of the walk's displacement and
#    the map states do not path-integrate (findings, "The map stage finds a shortcut"). As
#    differences of one read-out of place, the motions can only say how far it moved.
motion_generator: cogmap.models.DisplacementMotionGenerator
# 2. L_corr on a grid of places instead of the paper's 4 pairs. With 4 pairs the map sheet is
#    fitted at 4 points and not lined up elsewhere (map via the vision probe 5-7 units; findings,
#    "Given the motion" and the correspondence-pairs curve).
corr_grid: 10
# 3. The goal state run on for T_nav steps without input before L_nav compares it. The paper's
#    one-step goal state differs from every state the simulation reaches in more than place, so
#    L_nav's minimum is not at the goal (moving 2 units changes it by 2-3 %; findings, "L_nav's
#    floor"): settled, the trained Gen^nav lands where the goal state is.
goal_settle_steps: 30    # = T_nav (conf/stage/navigate.yaml)

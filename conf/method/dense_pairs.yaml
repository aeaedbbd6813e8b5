# Dense pairs: the paper's method with the correspondence loss told 400 places instead of 4, and
# two more departures. It reads the map because it is told where 400 places are: dense
# supervision of place, kept as the reference that map reading from four pairs (method=cogmap)
# is measured against, not as the paper's claim. Each departure is a key of this file (the
# first, Gen^m, an entry of its defaults list); set it back to the paper's value
# (conf/method/paper.yaml; model/motion_generator=recurrent) to see what it does. The figures behind
# each, with their commands, are in docs/findings.md ("method=dense_pairs").
defaults:
  - paper
  # 1. Gen^m as a linear read-out of how the one-step state moved, m_t = g A (h_p(f_{t+1}) - h_p(f_t))
  #    (cogmap/models/state_displacement_generator.py). The paper's Gen^m sees the next map frame
  #    and codes in its two outputs where the square goes instead of how it moved, so the map
  #    states do not path-integrate ("The map stage finds a shortcut"). A difference of one
  #    read-out of place can only say how far the square moved; reading it linearly from the
  #    one-step states, which the correspondence loss lays on vision's sheet of place, leaves
  #    Gen^m two rows of weights to find instead of a place code of its own to unfold.
  #    (Gen^m's option, conf/model/motion_generator/; the group's entry named from the root)
  - override /model/motion_generator@_global_.model.motion_generator: state_displacement
  - _self_
name: dense_pairs
# 2. L_corr on a 20 x 20 grid of places, 100 of them drawn each step, instead of the paper's 4
#    pairs. With 4 pairs the map is fitted to vision at 4 points and not lined up elsewhere; on a
#    sparser grid the map's goal states between its places (near a wall above all) can read as
#    the far side of the room. Drawing 100 a step costs what a 10 x 10 grid costs.
corr_grid: 20
corr_batch: 100
# 3. The goal state run on for T_nav steps without input before L_nav compares it. The paper's
#    one-step goal state differs from every state the simulation reaches in more than place, so
#    L_nav's minimum is not at the goal ("L_nav's floor"): settled, it is compared like with like.
goal_settle_steps: 30    # = T_nav (conf/stage/navigate.yaml)

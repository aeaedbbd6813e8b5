# cogmap's method: map reading from the paper's four correspondence pairs. The paper's method
# with the departures below, none of which reads a position or a true motion (Gen^m sees map
# frames only; the four pairs are the only place where map and vision are told to agree). Each
# is a key of this file (the first, Gen^m, an entry of its defaults list); set it back to the
# paper's value (conf/method/paper.yaml; model/motion_generator=recurrent) to see what it does.
# The figures behind each are in docs/findings.md ("Map reading from four pairs").
defaults:
  - paper
  # 1. Gen^m reads how the map moved, in the map's own coordinates: m_t = A (c(x_{t+1}) - c(x_t)),
  #    c the spatial soft-argmax of what the map frame shows that the mean map frame does not:
  #    the gray square (cogmap/models/change_argmax_generator.py). Its motions telescope, so they
  #    cannot code absolute place, and they follow the square from the first step, beside walls
  #    and obstacles too; the 2 x 2 map A is all it learns, and what the pairs must fix. (A
  #    learnt score of the whole frame, model/motion_generator=soft_argmax, lets c slide off the
  #    square where it covers drawn walls.)
  #    (Gen^m's option, conf/model/motion_generator/; the group's entry named from the root)
  - override /model/motion_generator@_global_.model.motion_generator: change_argmax
  - _self_
name: cogmap
# 2. L_pair: Gen^m's motion between two pair places, integrated by the frozen LSTM from the
#    first place's vision state, must arrive at the second's. The LSTM learnt from vision how a
#    motion moves its state, so this fixes A's rotation, reflection and scale from the pairs
#    alone; L_pred cannot (a map sheet turned against vision's predicts the map as well).
pair_weight: 10.0
# 3. L_cons: each walk frame's one-step state pulled onto a teacher read from the pairs alone:
#    the one-step state of the vision frame that dead reckoning from the nearest pair predicts
#    there (Dec^vision of the state the frozen LSTM walks to in the dark along Gen^m's motion
#    from that pair's vision state, seen once by Enc^vision). A one-step state is what Enc^map
#    can reach from the zero state, and this one is where vision itself would put the place, so
#    the map frame's own state (the goal, item 5) lands on vision's sheet between the pairs as
#    well as at them. Its weight is high because the state differences that move vision's probe
#    are small beside L_pred's.
consistency_weight: 30.0
consistency_target: vision_from_pair
# 4. Walks start where their first map frame is read from a known place (item 5): from the
#    first step the walk runs on vision's sheet, and L_pred teaches the map's encoder and decoder
#    that sheet. From the zero state the walks form a sheet of their own, which the four pairs
#    leave shifted and shrunk against vision's.
walk_start: from_pair
# 5. The goal read from a known place: Gen^m's motion from each correspondence place's map frame
#    to the goal's; from the nearest pair by that motion's length, the LSTM walks the motion in
#    the dark from that place's vision state (cogmap/method/pairs.py). The goal map frame itself
#    does not enter the goal state. Its own state, trained by item 3, reads 0.6-0.9 units off
#    and navigates 0.8-1.05 (method=own_goal), a little worse than this, far from the pairs as
#    near them (docs/findings.md, "The goal from the map frame's own state").
goal_route: from_pair
# 6. The goal's walk at the gain on Gen^m's motions at which walks between the pairs arrive best
#    (from a grid of gains, cogmap/method/pairs.py): L_pair alone can leave Gen^m's scale off, and a
#    goal read from a pair is off by as much times its distance from the pair.
pair_gain: true
# 7. L_path: the map walk's states, which saw its map frames, pulled onto the states the same
#    walk reaches in the dark (path integration alone, from the same start, along the same
#    motions). A map frame then moves the state as the place's vision would, along vision's
#    sheet: without it the map frames carry the walks off that sheet, onto an affine copy of it.
path_weight: 1.0
# On a denser grid of places (method.corr_grid=n), L_pair and the pairs' gain read as many ordered
# pairs as the four pairs have (12), drawn each step (the gain: one fixed draw), and L_corr 100
# places a step: a step then costs about what it costs with four pairs.
pair_batch: 12
corr_batch: 100
# The paper's four pairs (corr_grid: null, from paper.yaml), at the paper's L_corr weight.

# cogmap's method: map reading from the paper's four correspondence pairs. The paper's method
# with the departures below, none of which reads a position or a true motion (Gen^m sees map
# frames only; the four pairs are the only place where map and vision are told to agree). Each
# is a key of this file (Gen^m and the walks, entries of its defaults list); set it back to the
# paper's value (conf/method/paper.yaml; model/motion_generator=recurrent) to see what it does.
# The figures behind each are in docs/findings.md ("Map reading from four pairs"; items 9-11: "The
# map under other walks and mask rates").
defaults:
  - paper
  # 1. Gen^m reads how the map moved, in the map's own coordinates: m_t = A (c(x_{t+1}) - c(x_t)),
  #    c the spatial soft-argmax of a learnt score of the squared change from the running mean
  #    map frame, the score taught by drawing that change from where its softmax puts its mass
  #    (cogmap/models/keypoint_generator.py). Its motions telescope, so they cannot code
  #    absolute place. Priors of its architecture: the soft-argmax (c is a place in the image),
  #    the frame less the running mean frame (the plan cancels, the gray square is left), the
  #    motions divided by their running RMS (about a robot step). The score learns from its own
  #    loss alone: let L_pred, L_pair and L_path into it, and c slides off the square where the
  #    square covers drawn walls. A is what the pairs fix. (model/motion_generator=change_argmax:
  #    the same c from a fixed score, the squared change itself.)
  #    (Gen^m's option, conf/model/motion_generator/; the group's entry named from the root)
  - override /model/motion_generator@_global_.model.motion_generator: keypoint
  # 9. Every walk drawn by one of the shipped walk models at random (conf/walk/mixed.yaml), in
  #    every stage: the LSTM learns turning, speeds and the walls' edges, not one kind of walk
  #    (walk=random_destination: the paper's walks).
  - override /walk@_global_.walk: mixed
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
# 4. Walks start where their first map frame is read from a known place (dead reckoning from the
#    nearest pair, as in item 6): from the first step the walk runs on vision's sheet, and L_pred
#    teaches the map's encoder and decoder that sheet. From the zero state the walks form a sheet of their own, which the four pairs
#    leave shifted and shrunk against vision's.
walk_start: from_pair
# 5. The goal is the goal's map frame's own state, as in the paper, read as navigation compares it:
#    the frame seen for two steps (zero motion) from the zero state, then run on for five
#    without input, so that, like the states of the internal simulation it is compared with, it
#    has run on in the dark. No correspondence place and no dead reckoning at test time
#    (method=reckoned_goal: the goal dead-reckoned from the nearest pair instead).
goal_route: held
goal_feed_steps: 2
goal_settle_steps: 5
# 6. L_goal: walk frames read as the goal is read (item 5), against where dead reckoning from the
#    nearest pair puts them (Gen^m's motion from that pair's map frame, walked by the frozen LSTM
#    in the dark from its vision state): the pairs teach the map frame's own state in training,
#    and are absent at test time. L_cons (item 3) lands the one-step state on vision's sheet;
#    this lands the state navigation reads. Drawn on goal_batch of a step's walk frames.
goal_weight: 30.0
goal_batch: 100
# 7. L_path: the map walk's states, which saw its map frames, pulled onto the states the same
#    walk reaches in the dark (path integration alone, from the same start, along the same
#    motions). A map frame then moves the state as the place's vision would, along vision's
#    sheet: without it the map frames carry the walks off that sheet, onto an affine copy of it.
path_weight: 1.0
# 8. Navigation starts from the start's vision frame read as the goal's map frame is read
#    (item 5): seen for two steps (zero motion) from the zero state, then run on for five
#    without input, instead of the one-step state of Eq. 5. The one-step state is fresh from the
#    zero state: its cell state is not in the regime of the states a walk passes through, and
#    the frozen LSTM's path integration from it drifts most over the first steps, so that
#    Gen^nav's motions, executed, end farther from where the imagined state says. Read alike,
#    start and goal are also compared like with like.
start_feed_steps: 2
start_settle_steps: 5
# On a denser grid of places (method.corr_grid=n), L_pair and the pairs' gain read as many ordered
# pairs as the four pairs have (12), drawn each step (the gain: one fixed draw), and L_corr 100
# places a step: a step then costs about what it costs with four pairs.
pair_batch: 12
corr_batch: 100
# The paper's four pairs (corr_grid: null, from paper.yaml), at the paper's L_corr weight.
# 10. Vision is pretrained with each stretch of a sequence at one of these rates, a stretch 25
#    steps long on average and ending at random steps: states formed while seeing must carry on
#    in the dark, and the other way round, at no step the LSTM could count to. The paper's one
#    rate forms the map in the dark only: seen every frame, its walks read far off vision's
#    probe. Validation, the figures and the later stages keep mask.pretrain.
train_masks: [0.0, 0.5, 0.9, 0.99]
mask_stretch: 25
# 11. Each pretraining batch is predicted under two masks drawn alike and their states h_t pulled
#    together: whatever of a walk was seen, it passes through one code of place, so that one
#    probe reads it. Without it the states seen every frame lie on a sheet of their own, which a
#    probe of their own reads well and vision's probe does not. (Items 9-11 back to the paper's:
#    walk=random_destination method.train_masks=null method.mask_stretch=null
#    method.align_weight=null.)
align_weight: 1.0
# 12. In a room with inner walls or obstacles, the walls stage (after the map stage) teaches the
#    network's outcome of a commanded motion what the walls leave of it, from vision's prediction
#    along walks pressed into the walls, the LSTM frozen: imagination then stops at a wall, and
#    the code of place stays as sharp as the walks in sight left it (conf/stage/walls.yaml).
#    Without it (method.learn_walls=false) imagination passes through walls.
learn_walls: true

# No probe: the run is its method (conf/method/) as it stands. The other options of this group
# are research probes, not methods: each replaces one thing in the map or navigate stage to
# ask a question of the method (docs/findings.md), and a report labels such a run
# "<method>+<probe>". The stage configs read these keys (conf/stage/map.yaml, navigate.yaml).
name: none
motion_source: gen   # map: what drives the shared LSTM: gen (Gen^m's motions), walk (the walk's own displacements), zero (none)
unit_motion: false   # map: Gen^m's motions scaled to unit length, as the robot's are
map_diagnostics: false   # map: also measure how Gen^m's motions were learnt (masked steps under three motion sources, the loss's gradient on the motions, state memory, vision at the map's mask): five more passes over the held-out walks
goal_source: map     # navigate: the goal state from the goal map (the method) or from the robot's own vision at the goal

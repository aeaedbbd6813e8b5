# A 30 x 30 room: the paper's room (cogmap.sim.Room's defaults) with its walls moved out to
# +-15 and its audio sources moved from the corners to the middle of the walls. Everything not
# set here is the paper's; of the positions, those left unset follow the room's size:
# - landmarks at the four corners (+-15, +-15), in the paper's colors;
# - the 16 bumps, four near each corner, at the paper's positions scaled by 1.5 ((+-13.5, +-13.5),
#   (+-10.5, +-13.5), ...), each as small as the paper's (bump_radius 3);
# - the correspondence positions halfway to the corners, (+-7.5, +-7.5).
# Lengths stay in room units: the camera, a step and the gray square (fewer map pixels per unit,
# the map image stays 64 x 64) are the paper's.
defaults:
  - fields
  - _self_

half_size: 15.0
# Hearing: one source in the middle of each wall (east, north, west, south), still four channels.
sound_sources: [[15.0, 0.0], [0.0, 15.0], [-15.0, 0.0], [0.0, -15.0]]
sound_decay: 15.0  # in proportion to the room: intensity across it falls as much as in the paper's

# The paper's room split in two by a wall from north to south, with a doorway 4 units wide in its
# middle: the robot crosses from one half to the other only through it, and a straight line
# between the halves mostly meets the wall. Each half of the wall has a landmark color of its own
# (magenta on the south half, cyan on the north), seen all along it, from either side. Everything
# else is the paper's: the corner landmarks, the audio sources (sound passes the wall), the bumps
# and the correspondence places, none of which the wall touches.
defaults:
  - fields
  - _self_

inner_walls:
  - [[0.0, -10.0], [0.0, -2.0]]
  - [[0.0, 2.0], [0.0, 10.0]]
inner_wall_colors:
  - [0.8, 0.2, 0.8]
  - [0.0, 0.8, 0.8]

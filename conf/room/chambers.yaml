# Two chambers, south and north, joined by a door: a wall from west to east at y = 0 with a door
# 4 units wide off the centre (x from 2 to 6), and in the north chamber a solid 4 x 4 block
# (x from -3 to 1, y from 3 to 7) that hides part of it and stands in the way of straight lines
# across it. Each half of the wall and the block have a landmark color of their own (orange west
# of the door, teal east of it, purple block), seen all along them, from either side. Everything
# else is the paper's: the corner landmarks, the audio sources (sound passes the walls), the bumps
# and the correspondence places (+-5, +-5), none of which a wall or the block covers.
defaults:
  - fields
  - _self_

inner_walls:
  - [[-10.0, 0.0], [2.0, 0.0]]
  - [[6.0, 0.0], [10.0, 0.0]]
inner_wall_colors:
  - [1.0, 0.55, 0.0]
  - [0.0, 0.55, 0.55]
obstacles:
  - [-3.0, 3.0, 1.0, 7.0]
obstacle_colors:
  - [0.55, 0.2, 0.9]

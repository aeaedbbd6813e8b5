# The paper's room with a solid 6 x 6 pillar in its middle, as tall as the walls and of their
# color: it hides part of the room from every place, and a straight line between places on
# opposite sides of it meets it. Everything else is the paper's: the corner landmarks, the audio
# sources (sound passes the pillar), the bumps and the correspondence places (+-5, +-5), none of
# which it covers.
defaults:
  - fields
  - _self_

obstacles:
  - [-3.0, -3.0, 3.0, 3.0]

# The paper's room (Sections 3.2, 3.3, 4.1, 4.2.1; Figure 2): the defaults of cogmap.sim.Room,
# which give each value with its source or, marked 'ours', why we chose it where the paper gives
# none. `fields` is that dataclass's fields with their defaults (cogmap/commands/validate.py), so any of
# them can be overridden (room.bump_radius=2); another room is a file beside this one that
# overrides some (large.yaml).
defaults:
  - fields
  - _self_

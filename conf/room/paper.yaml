# The simulated room (Sections 3.2, 3.3, 4.1, 4.2.1; Figure 2). cogmap.sim.Room() has these values
# as its defaults (tests/test_config.py checks that the two agree). 'ours' marks what the paper
# leaves open.
_target_: cogmap.sim.Room

# Room (Section 3.2): 20 x 20 units centred at the origin
half_size: 10.0

# Vision (Section 3.2): omnidirectional 16 x 64 RGB camera
image_height: 16
image_width: 64
camera_height: 1.0  # ours: a small robot, so walls rise mostly above its horizon
wall_height: 4.0  # ours: walls stand 4 units tall, 3 above the camera
vertical_fov_deg: 80.0  # ours: elevation span of the 16 rows (5 deg per row)
view_center_deg: 5.0
supersample: 4  # ours: rays averaged per column (anti-aliasing across azimuth)
corner_width: 3.0  # ours: length of wall from each corner painted in its landmark color
wall_shading: 0.4  # ours: fraction of wall brightness lost at the room's diagonal (depth cue)
corners: [[-10.0, 10.0], [10.0, 10.0], [-10.0, -10.0], [10.0, -10.0]]
corner_colors: [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.8, 0.0], [1.0, 0.9, 0.0]]
wall_color: [0.85, 0.85, 0.85]
floor_color: [0.45, 0.33, 0.22]
sky_color: [0.55, 0.75, 0.95]

# Hearing (Section 3.2, Figure 2 (c)): four sources at the corners
sound_sources: [[10.0, 10.0], [10.0, -10.0], [-10.0, 10.0], [-10.0, -10.0]]
sound_decay: 10.0  # ours: intensity exp(-d / sound_decay), 0.06 across the diagonal

# Touch (Section 3.2, Figure 2 (c)): 16 floor bumps
bumps: [[9.0, 9.0], [7.0, 9.0], [9.0, 7.0], [7.0, 7.0], [-9.0, 9.0], [-7.0, 9.0], [-9.0, 7.0], [-7.0, 7.0], [-9.0, -9.0], [-7.0, -9.0], [-9.0, -7.0], [-7.0, -7.0], [9.0, -9.0], [7.0, -9.0], [9.0, -7.0], [7.0, -7.0]]
bump_radius: 3.0  # ours (the paper: "small"): at the paper's lr 0.001 touch stalls at 1.0, creeps at 2.0, learns at 3.0 (docs/findings.md)

# External map (Section 4.1): 64 x 64 RGB top view with the gray square
map_size: 64
map_border_px: 3  # ours: wall thickness in the drawing
map_corner_px: 12  # ours: length of each landmark-colored wall stretch, from the image corner
map_square_size: 2.0  # ours: side of the gray square in room units (about 6 pixels)
map_floor_color: [1.0, 1.0, 1.0]
map_wall_color: [0.0, 0.0, 0.0]
map_square_color: [0.5, 0.5, 0.5]

# Walk (Section 3.3): one unit per step to random destinations
walk_margin: 1.0  # ours: starts and destinations keep this far from the walls
step_length: 1.0
wall_clearance: 0.001  # ours: how close `move` (and any sensed position) gets to a wall

# Correspondence pairs (Section 4.2.1)
correspondence_positions: [[5.0, 5.0], [5.0, -5.0], [-5.0, 5.0], [-5.0, -5.0]]

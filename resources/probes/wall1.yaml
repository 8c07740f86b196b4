# Probe positions on both sides of wall1, the wall at y = -1.25 (x in [-0.75, 0.75]) that is
# inserted into the open arena (open_wall_added) and removed from the walled arena
# (walls_wall1_removed). Three positions a side, as in the paper's figures; each is
# rendered at the 8 headings.
name: wall1
description: "Three positions on each side of wall1, 0.35-0.40 m from it."
wall: {name: wall1, start: [0.75, -1.25], end: [-0.75, -1.25]}
sides:
  north: [[-0.5, -0.9], [0.0, -0.9], [0.5, -0.9]]
  south: [[-0.5, -1.6], [0.0, -1.6], [0.5, -1.6]]

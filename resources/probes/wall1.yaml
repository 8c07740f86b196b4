# Probe positions on both sides of wall1, the wall at y = -1.35 (x in [-0.75, 0.75]) that is
# inserted into the open arena (open_wall_added) and removed from the walled arena
# (walls_wall1_removed). Three positions a side, as in the paper's figures; each is
# rendered at the 8 headings. Every position keeps at least the robot's collision radius
# (0.25 m) from every wall, landmark and the perimeter in all four arenas. The rows are at
# y = -0.98 and -1.72, not -1.0 and -1.7: from (0, -1.0) at heading 3 pi / 4 the camera looks
# exactly at the end of a diagonal, where pybullet's TinyRenderer never returns
# (vpce.world.simulation.RENDER_TIMEOUT_S).
name: wall1
description: "Three positions on each side of wall1, 0.37 m from it."
wall: {name: wall1, start: [0.75, -1.35], end: [-0.75, -1.35]}
sides:
  north: [[-0.5, -0.98], [0.0, -0.98], [0.5, -0.98]]
  south: [[-0.5, -1.72], [0.0, -1.72], [0.5, -1.72]]

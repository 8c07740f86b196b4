# A denser probe set on both sides of wall1 (y = -1.35, x in [-0.75, 0.75]) for the
# position-level wall statistics: 8 positions a side, two rows of four, so that an
# exact permutation of whole positions' side labels has C(16, 8) = 12,870 labelings
# (the 3-a-side set has 20: its smallest two-sided p is 0.1). Same-side separations
# (0.2-1.22 m) and opposite-side separations (0.7-1.63 m) overlap, so that the wall
# effect can be told apart from nearness. Every position keeps at least 0.25 m (the
# robot's collision radius) from everything in all four arenas.
name: wall1_dense
description: "Eight positions on each side of wall1, in rows 0.35 and 0.55 m from it."
wall: {name: wall1, start: [0.75, -1.35], end: [-0.75, -1.35]}
sides:
  north: [[-0.6, -1.0], [-0.2, -1.0], [0.2, -1.0], [0.6, -1.0], [-0.6, -0.8], [-0.2, -0.8], [0.2, -0.8], [0.6, -0.8]]
  south: [[-0.6, -1.7], [-0.2, -1.7], [0.2, -1.7], [0.6, -1.7], [-0.6, -1.9], [-0.2, -1.9], [0.2, -1.9], [0.6, -1.9]]

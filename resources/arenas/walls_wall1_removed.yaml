# Geometry: the authors' code (perimeter, colours, sizes, wall lengths) with two changes so
# that a robot of collision radius 0.25 m can reach every part of the arena (docs/arenas.md):
# landmarks moved into the octagon's corners, inner walls moved 0.10 m outwards.
name: walls_wall1_removed
description: "The walled arena with wall1 removed, for the wall-removal experiment (paper 4.5)."
perimeter: {sides: 8, circumradius: 2.61, height: 0.5, thickness: 0.012, rgba: [0.8, 0.8, 0.8, 1]}
floor:
  rgba: [0.55, 0.5, 0.45, 1]
  texture: {tile: 0.5, contrast: 0.12, noise: 0.04, seed: 0}
walls:
  # At +-1.35 m (authors' code: +-1.25 m), so that the gaps between neighbouring walls' ends
  # are 0.80 m wide (authors' 0.66 m, too narrow for Algorithm 1's 0.3 m moves to pass).
  - {name: wall2, start: [1.35, -0.75], end: [1.35, 0.75], height: 0.5, thickness: 0.05}
  - {name: wall3, start: [-0.75, 1.35], end: [0.75, 1.35], height: 0.5, thickness: 0.05}
  - {name: wall4, start: [-1.35, 0.75], end: [-1.35, -0.75], height: 0.5, thickness: 0.05}
  - {name: diagonal1, start: [0.5, -0.5], end: [-0.5, 0.5], height: 0.5, thickness: 0.05}
  - {name: diagonal2, start: [-0.5, -0.5], end: [0.5, 0.5], height: 0.5, thickness: 0.05}
landmarks:
  # In the octagon's corners (bearings 0, 45, ... deg), 2.37 m from the centre, 0.015 m
  # from the perimeter: the authors' code put them near the wall midpoints (bearing
  # 22.5 + 45 i deg, 2.0 m), where each inner wall, its two neighbouring landmarks and
  # the perimeter closed a pocket the robot could not enter (docs/arenas.md).
  - {name: red, kind: cylinder, position: [2.37, 0.0], radius: 0.2, height: 1.0, rgba: [1, 0, 0, 1]}
  - {name: green, kind: cylinder, position: [1.6758, 1.6758], radius: 0.2, height: 1.0, rgba: [0, 1, 0, 1]}
  - {name: blue, kind: cylinder, position: [0.0, 2.37], radius: 0.2, height: 1.0, rgba: [0, 0, 1, 1]}
  - {name: yellow, kind: cylinder, position: [-1.6758, 1.6758], radius: 0.2, height: 1.0, rgba: [1, 1, 0, 1]}
  - {name: cyan, kind: cylinder, position: [-2.37, 0.0], radius: 0.2, height: 1.0, rgba: [0, 1, 1, 1]}
  - {name: orange, kind: cylinder, position: [-1.6758, -1.6758], radius: 0.2, height: 1.0, rgba: [1, 0.5, 0, 1]}
  - {name: purple, kind: cylinder, position: [0.0, -2.37], radius: 0.2, height: 1.0, rgba: [0.5, 0, 0.5, 1]}
  - {name: teal, kind: cylinder, position: [1.6758, -1.6758], radius: 0.2, height: 1.0, rgba: [0, 0.5, 0.5, 1]}

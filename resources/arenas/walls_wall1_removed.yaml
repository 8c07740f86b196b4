# Geometry from shared/design/parameters.md (authors' code where the paper is silent).
name: walls_wall1_removed
description: "The walled arena with wall1 removed, for the wall-removal experiment (paper 4.5)."
perimeter: {sides: 8, circumradius: 2.61, height: 0.5, thickness: 0.012, rgba: [0.8, 0.8, 0.8, 1]}
floor:
  rgba: [0.55, 0.5, 0.45, 1]
  texture: {tile: 0.5, contrast: 0.12, noise: 0.04, seed: 0}
walls:
  - {name: wall2, start: [1.25, -0.75], end: [1.25, 0.75], height: 0.5, thickness: 0.05}
  - {name: wall3, start: [-0.75, 1.25], end: [0.75, 1.25], height: 0.5, thickness: 0.05}
  - {name: wall4, start: [-1.25, 0.75], end: [-1.25, -0.75], height: 0.5, thickness: 0.05}
  - {name: diagonal1, start: [0.5, -0.5], end: [-0.5, 0.5], height: 0.5, thickness: 0.05}
  - {name: diagonal2, start: [-0.5, -0.5], end: [0.5, 0.5], height: 0.5, thickness: 0.05}
landmarks:
  - {name: red, kind: cylinder, position: [1.8478, 0.7654], radius: 0.2, height: 1.0, rgba: [1, 0, 0, 1]}
  - {name: green, kind: cylinder, position: [0.7654, 1.8478], radius: 0.2, height: 1.0, rgba: [0, 1, 0, 1]}
  - {name: blue, kind: cylinder, position: [-0.7654, 1.8478], radius: 0.2, height: 1.0, rgba: [0, 0, 1, 1]}
  - {name: yellow, kind: cylinder, position: [-1.8478, 0.7654], radius: 0.2, height: 1.0, rgba: [1, 1, 0, 1]}
  - {name: cyan, kind: cylinder, position: [-1.8478, -0.7654], radius: 0.2, height: 1.0, rgba: [0, 1, 1, 1]}
  - {name: orange, kind: cylinder, position: [-0.7654, -1.8478], radius: 0.2, height: 1.0, rgba: [1, 0.5, 0, 1]}
  - {name: purple, kind: cylinder, position: [0.7654, -1.8478], radius: 0.2, height: 1.0, rgba: [0.5, 0, 0.5, 1]}
  - {name: teal, kind: cylinder, position: [1.8478, -0.7654], radius: 0.2, height: 1.0, rgba: [0, 0.5, 0.5, 1]}

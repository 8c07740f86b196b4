# Geometry from shared/design/parameters.md (authors' code where the paper is silent).
name: open
description: "Open octagonal arena with eight coloured landmark cylinders (paper Fig. 2a)."
perimeter: {sides: 8, circumradius: 2.61, height: 0.5, thickness: 0.012, rgba: [0.8, 0.8, 0.8, 1]}
floor:
  rgba: [0.55, 0.5, 0.45, 1]
  texture: {tile: 0.5, contrast: 0.12, noise: 0.04, seed: 0}
walls: []
landmarks:
  - {name: red, kind: cylinder, position: [1.8478, 0.7654], radius: 0.2, height: 1.0, rgba: [1, 0, 0, 1]}
  - {name: green, kind: cylinder, position: [0.7654, 1.8478], radius: 0.2, height: 1.0, rgba: [0, 1, 0, 1]}
  - {name: blue, kind: cylinder, position: [-0.7654, 1.8478], radius: 0.2, height: 1.0, rgba: [0, 0, 1, 1]}
  - {name: yellow, kind: cylinder, position: [-1.8478, 0.7654], radius: 0.2, height: 1.0, rgba: [1, 1, 0, 1]}
  - {name: cyan, kind: cylinder, position: [-1.8478, -0.7654], radius: 0.2, height: 1.0, rgba: [0, 1, 1, 1]}
  - {name: orange, kind: cylinder, position: [-0.7654, -1.8478], radius: 0.2, height: 1.0, rgba: [1, 0.5, 0, 1]}
  - {name: purple, kind: cylinder, position: [0.7654, -1.8478], radius: 0.2, height: 1.0, rgba: [0.5, 0, 0.5, 1]}
  - {name: teal, kind: cylinder, position: [1.8478, -0.7654], radius: 0.2, height: 1.0, rgba: [0, 0.5, 0.5, 1]}

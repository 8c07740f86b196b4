$schema: "https://json-schema.org/draft/2020-12/schema"
title: VPCE arena
description: >-
  One simulated arena: a regular-polygon perimeter, internal walls and landmark
  cylinders. Coordinates in metres, colours as RGBA in [0, 1].
type: object
additionalProperties: false
required: [name, perimeter, walls, landmarks]
$defs:
  point:
    type: array
    items: {type: number, minimum: -1000000, maximum: 1000000}
    minItems: 2
    maxItems: 2
  rgba:
    type: array
    items: {type: number, minimum: 0, maximum: 1}
    minItems: 4
    maxItems: 4
properties:
  name:
    type: string
    pattern: "^[A-Za-z0-9_-]+$"
  description:
    type: string
  start:
    description: >-
      Where exploration starts, instead of a seeded uniform draw in the largest free
      component. Must have clearance of at least the robot's collision radius.
    $ref: "#/$defs/point"
  allow_disconnected:
    description: >-
      Accept a free space that falls into several parts (exploration keeps to the part
      it starts in); without it such an arena is an error naming the parts and gaps.
    type: boolean
  perimeter:
    type: object
    additionalProperties: false
    required: [sides, circumradius, height, thickness]
    properties:
      sides: {type: integer, minimum: 3}
      circumradius: {type: number, exclusiveMinimum: 0}
      height: {type: number, exclusiveMinimum: 0}
      thickness: {type: number, exclusiveMinimum: 0}
      rgba: {$ref: "#/$defs/rgba"}
  walls:
    type: array
    items:
      type: object
      additionalProperties: false
      required: [name, start, end, height, thickness]
      properties:
        name: {type: string, minLength: 1}
        start: {$ref: "#/$defs/point"}
        end: {$ref: "#/$defs/point"}
        height: {type: number, exclusiveMinimum: 0}
        thickness: {type: number, exclusiveMinimum: 0}
        rgba: {$ref: "#/$defs/rgba"}
  landmarks:
    type: array
    items:
      type: object
      additionalProperties: false
      required: [name, kind, position, radius, height, rgba]
      properties:
        name: {type: string, minLength: 1}
        kind: {const: cylinder}
        position: {$ref: "#/$defs/point"}
        radius: {type: number, exclusiveMinimum: 0}
        height: {type: number, exclusiveMinimum: 0}
        rgba: {$ref: "#/$defs/rgba"}
  floor:
    type: object
    additionalProperties: false
    properties:
      rgba: {$ref: "#/$defs/rgba"}
      texture:
        description: >-
          Procedural texture so that floor appearance changes with distance:
          a checkerboard of `tile`-metre squares whose two tones differ by
          `contrast`, with per-pixel noise of amplitude `noise`.
        type: object
        additionalProperties: false
        properties:
          tile: {type: number, exclusiveMinimum: 0}
          contrast: {type: number, minimum: 0, maximum: 1}
          noise: {type: number, minimum: 0, maximum: 1}
          seed: {type: integer, minimum: 0}

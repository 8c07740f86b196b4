$schema: "https://json-schema.org/draft/2020-12/schema"
title: VPCE probe set
description: >-
  Positions on each side of a named wall, rendered at every heading in each arena an
  experiment needs (before and after a change, at the same positions). The wall's
  geometry is part of the probe set, so sides are defined even in an arena without it.
type: object
additionalProperties: false
required: [name, wall, sides]
$defs:
  point:
    type: array
    items: {type: number}
    minItems: 2
    maxItems: 2
properties:
  name: {type: string, pattern: "^[A-Za-z0-9_-]+$"}
  description: {type: string}
  wall:
    type: object
    additionalProperties: false
    required: [name, start, end]
    properties:
      name: {type: string}
      start: {$ref: "#/$defs/point"}
      end: {$ref: "#/$defs/point"}
  sides:
    type: object
    minProperties: 2
    maxProperties: 2
    additionalProperties:
      type: array
      minItems: 1
      items: {$ref: "#/$defs/point"}

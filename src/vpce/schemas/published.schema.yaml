$schema: "https://json-schema.org/draft/2020-12/schema"
title: VPCE published values
description: >-
  The paper's published numbers that the report's comparisons and claim checks read
  (resources/paper/published.yaml). This schema fixes the parts whose format the code
  relies on beyond their being read: the wall tests' t and p are text as the paper prints
  them, since a YAML number loses its trailing zeros ("5.60" would read as 5.6) and with
  them how precisely the paper gives the value (vpce.analysis.wall_statistics.printed_interval).
type: object
required: [table1, table2, wall_tests, alpha, claims]
$defs:
  printed_number:
    type: string
    pattern: "^[-+]?([0-9]+[.]?[0-9]*|[.][0-9]+)([eE][-+]?[0-9]+)?$"
    description: a number quoted as printed, e.g. "0.070" or "1.99e-6"
properties:
  wall_tests:
    type: array
    minItems: 1
    items:
      type: object
      required: [experiment, metric, t, p]
      properties:
        experiment: {type: string}
        metric: {enum: [cosine, pearson, euclidean]}
        t: {$ref: "#/$defs/printed_number"}
        p: {$ref: "#/$defs/printed_number"}

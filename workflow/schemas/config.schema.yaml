$schema: "https://json-schema.org/draft/2020-12/schema"
title: VPCE workflow configuration
description: Keys are documented in config/README.md.
type: object
additionalProperties: false
required: [seeds, arenas, arena_dir, probe_dir, camera, lidar, robot, exploration, probes, render, features, cells, spatial_encoding, wall_experiments, wall_figures, report, analysis]
$defs:
  name:
    type: string
    pattern: "^[A-Za-z0-9_-]+$"
  model:
    type: object
    additionalProperties: false
    required: [arena, method, k]
    properties:
      arena: {$ref: "#/$defs/name"}
      method: {enum: [multimodal, cnn]}
      k: {type: integer, minimum: 1}
  strengths:
    type: array
    items: {type: number, exclusiveMinimum: 0}
    minItems: 1
    uniqueItems: true
    description: strengths above 0, increasing (strength 0, the unperturbed queries, is always measured)
  cluster_counts:
    type: array
    items: {type: integer, minimum: 2}
    minItems: 1
    uniqueItems: true
properties:
  seeds:
    type: array
    items: {type: integer, minimum: 0}
    minItems: 1
    uniqueItems: true
    description: master seeds, one independent replicate of the study each
  arenas:
    type: array
    items: {$ref: "#/$defs/name"}
    minItems: 1
    uniqueItems: true
    description: sources to run, each an arena file stem in arena_dir (simulated) or a key of datasets (recorded)
  arena_dir: {type: string}
  datasets:
    type: object
    default: {}
    description: >-
      recordings (a folder of images and a poses table) that take a simulated arena's
      place: name one in `arenas` (and `cells.arenas`) to run the DAG on it
    propertyNames: {$ref: "#/$defs/name"}
    additionalProperties:
      type: object
      additionalProperties: false
      required: [images, poses]
      properties:
        images: {type: string, description: "a folder of PNG/JPEG files, or a glob"}
        poses: {type: string, description: "CSV or Parquet: image, x, y, theta [, timestamp, heading, stop, split]"}
        arena:
          type: [string, "null"]
          description: an arena file of the project's format drawn under the figures and measuring coverage
        held_out:
          type: [object, "null"]
          description: a second, independent recording of the same place (the held-out walk of decoding)
          additionalProperties: false
          required: [images, poses]
          properties:
            images: {type: string}
            poses: {type: string}
        stream_name:
          $ref: "#/$defs/name"
          description: the name the seeded streams (split, k-means, references, shuffles) are keyed by; default the dataset's
        stop_gap_s: {type: number, exclusiveMinimum: 0, description: "without a stop column: a timestamp gap above this starts a stop (default 1.0)"}
        stop_distance_m: {type: number, exclusiveMinimum: 0, description: "without stop and timestamp: a move above this starts a stop (default 0.05)"}
        resize_to:
          type: [array, "null"]
          items: {type: integer, minimum: 16, maximum: 4096}
          minItems: 2
          maxItems: 2
          description: "[width, height] every image is resized to (cv2.INTER_AREA); absent or null: all of one size"
        drop_alpha: {type: boolean}
  source_settings:
    type: object
    default: {}
    description: per-source (arena or dataset) values in place of the global rate-map extent and Table 2 distances
    propertyNames: {$ref: "#/$defs/name"}
    additionalProperties:
      type: object
      additionalProperties: false
      properties:
        rate_map_extent_m: {type: number, exclusiveMinimum: 0}
        close_max_m: {type: number, exclusiveMinimum: 0}
        distant_min_m: {type: number, exclusiveMinimum: 0}
        same_max_deg: {type: number, minimum: 0, maximum: 180}
        different_min_deg: {type: number, minimum: 0, maximum: 180}
  probe_dir: {type: string}
  camera:
    type: object
    additionalProperties: false
    required: [width, height, hfov_deg, mount_height, near, far]
    properties:
      width: {type: integer, minimum: 16, maximum: 4096}
      height: {type: integer, minimum: 16, maximum: 4096}
      hfov_deg: {type: number, minimum: 1, maximum: 170}
      mount_height: {type: number, exclusiveMinimum: 0}
      near: {type: number, exclusiveMinimum: 0}
      far: {type: number, exclusiveMinimum: 0}
  lidar:
    type: object
    additionalProperties: false
    required: [beams, min_range, max_range, mount_height]
    properties:
      beams: {type: integer, minimum: 8}
      min_range: {type: number, minimum: 0}
      max_range: {type: number, exclusiveMinimum: 0}
      mount_height: {type: number, exclusiveMinimum: 0}
  robot:
    type: object
    additionalProperties: false
    required: [collision_radius]
    properties:
      collision_radius: {type: number, exclusiveMinimum: 0}
  exploration:
    type: object
    additionalProperties: false
    required: [iterations, step, sector_half_width_deg, bias_weights, formation_fraction, actuation_noise]
    properties:
      actuation_noise:
        type: object
        additionalProperties: false
        required: [step_m, heading_deg]
        description: >-
          seeded actuation error of each move (normal SDs): its length and its heading;
          camera headings stay exact multiples of pi/4. 0 and 0 give the paper's exact moves
        properties:
          step_m: {type: number, minimum: 0, maximum: 1}
          heading_deg: {type: number, minimum: 0, maximum: 45}
      iterations: {type: integer, minimum: 1}
      step: {type: number, exclusiveMinimum: 0}
      sector_half_width_deg: {type: number, exclusiveMinimum: 0, maximum: 180}
      bias_weights:
        type: array
        items: {type: number}
        minItems: 5
        maxItems: 5
        description: softmax weight by circular distance 0..4 from the previous action
      formation_fraction: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
  probes:
    type: object
    propertyNames: {$ref: "#/$defs/name"}
    additionalProperties:
      type: array
      items: {$ref: "#/$defs/name"}
      uniqueItems: true
  render:
    type: object
    additionalProperties: false
    required: [batch_size]
    properties:
      batch_size: {type: integer, minimum: 1}
      threads:
        type: integer
        minimum: 1
        default: 1
        description: >-
          worker processes that render an explored walk's stops (the simulate rules'
          threads); the images are the same for any number
  features:
    type: object
    additionalProperties: false
    required: [methods, threads, read_batch_size, multimodal, cnn]
    properties:
      methods:
        type: array
        items: {enum: [multimodal, cnn]}
        minItems: 1
        uniqueItems: true
      threads: {type: integer, minimum: 1}
      read_batch_size: {type: integer, minimum: 1}
      multimodal:
        type: object
        additionalProperties: false
        properties:
          blocks:
            type: array
            items: {enum: [hog, color, spatial]}
            minItems: 1
            uniqueItems: true
          block_scaling: {enum: [none, unit]}
      cnn:
        type: object
        additionalProperties: false
        properties:
          backbone: {enum: [auto, resnet50, efficientnet_lite0]}
          weights: {enum: [imagenet, random]}
          weights_path: {type: [string, "null"]}
          download: {type: boolean}
          download_timeout: {type: number, exclusiveMinimum: 0}
          seed: {type: integer, minimum: 0}
          pool: {enum: [avg, none]}
          input_size: {type: integer, minimum: 32}
          precision: {enum: [auto, fp32, bf16]}
          batch_size: {type: integer, minimum: 1}
          device: {enum: [auto, cpu, cuda]}
          runtime: {enum: [auto, torch, onnxruntime]}
          tune_malloc: {type: boolean}
        # ONNX Runtime runs fp32 on the CPU (CNNOptions: ONNXRUNTIME_PRECISIONS, _DEVICES)
        if: {properties: {runtime: {const: onnxruntime}}, required: [runtime]}
        then: {properties: {precision: {enum: [auto, fp32]}, device: {enum: [auto, cpu]}}}
  cells:
    type: object
    additionalProperties: false
    required: [arenas, k, alpha, normalize, n_init, max_iter, tol, threads]
    properties:
      arenas:
        type: array
        items: {$ref: "#/$defs/name"}
        minItems: 1
        uniqueItems: true
        description: arenas whose exploration forms place cells (must be in `arenas`)
      k:
        type: array
        items: {type: integer, minimum: 2}
        minItems: 1
        uniqueItems: true
        description: the k of the k-means cells (the paper's model)
      clusterings:
        type: object
        additionalProperties: false
        description: >-
          clusterings beyond k-means, each with its own k list, fitted and measured beside the
          k-means cells (the tables gain a `clustering` column); none by default
        properties:
          agglomerative: {$ref: "#/$defs/cluster_counts"}
          gmm: {$ref: "#/$defs/cluster_counts"}
          motion: {$ref: "#/$defs/cluster_counts"}
      alpha: {enum: [max, mean]}
      normalize: {enum: [minmax, none]}
      n_init: {type: integer, minimum: 1}
      max_iter: {type: integer, minimum: 1}
      tol: {type: number, minimum: 0}
      threads: {type: integer, minimum: 1}
  robustness:
    type: object
    additionalProperties: false
    required: [n_poses, n_shuffles, figure_k, perturbations]
    description: >-
      robustness to perturbations (opt-in; absent: none): the query poses rendered or perturbed
      again and encoded by the unchanged cells (README: Robustness to perturbations)
    properties:
      n_poses: {type: integer, minimum: 2, description: seeded query poses (of the held-out walk, else the evaluation split)}
      n_shuffles: {type: integer, minimum: 19, description: shuffles of the database's poses for the chance distribution (19, the fewest, gives a smallest p of 0.05)}
      figure_k: {type: integer, minimum: 2, description: the k-means k the figure shows (one of cells.k)}
      perturbations:
        type: object
        additionalProperties: false
        minProperties: 1
        properties:
          brightness: {$ref: "#/$defs/strengths"}
          contrast: {$ref: "#/$defs/strengths"}
          gaussian_noise: {$ref: "#/$defs/strengths"}
          shot_noise: {$ref: "#/$defs/strengths"}
          blur: {$ref: "#/$defs/strengths"}
          occlusion: {$ref: "#/$defs/strengths"}
          light_direction: {$ref: "#/$defs/strengths"}
          light_elevation: {$ref: "#/$defs/strengths"}
          shadows: {$ref: "#/$defs/strengths"}
          light_colour: {$ref: "#/$defs/strengths"}
          landmark_recoloured: {$ref: "#/$defs/strengths"}
          landmark_removed: {$ref: "#/$defs/strengths"}
          position_jitter: {$ref: "#/$defs/strengths"}
          heading_jitter: {$ref: "#/$defs/strengths"}
  scale:
    type: object
    additionalProperties: false
    required: [template, circumradii, methods, k, error_fractions]
    description: >-
      how many place cells an arena needs (opt-in; absent: none): the template arena's
      plan scaled to each circumradius, explored with iterations in proportion to its
      free area, its k-means cells fitted at every k and decoded (README: Arena scale)
    properties:
      template: {$ref: "#/$defs/name", description: the simulated arena file whose design is scaled (arena_dir)}
      circumradii:
        type: array
        minItems: 2
        items: {type: number, exclusiveMinimum: 0}
        description: perimeter circumradii in metres, increasing; each is an arena <template>_r<cm>
      methods:
        type: array
        minItems: 1
        uniqueItems: true
        items: {enum: [multimodal, cnn]}
        description: feature methods of the study (each one of features.methods)
      k:
        type: array
        minItems: 2
        items: {type: integer, minimum: 2}
        description: k-means k of the grid, increasing
      error_fractions:
        type: array
        minItems: 1
        items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
        description: >-
          a size needs the k at which the median decoding error falls to this share of the
          arena's width (edge to edge) or below
  sensitivity:
    type: object
    additionalProperties: false
    required: [settings]
    description: >-
      how much the claims depend on what the paper leaves open (opt-in; absent: none):
      each setting reruns the paper's pipeline with its config values changed, as a
      Snakemake module under results/sensitivity/<setting>/, or, for a setting of the
      Table 2 groups' keys alone, only the groups, Table 2 and the claims on the default
      run's files (README: Sensitivity)
    properties:
      settings:
        type: object
        minProperties: 1
        propertyNames: {pattern: "^[A-Za-z0-9_]+$"}
        additionalProperties:
          type: object
          minProperties: 1
          propertyNames: {pattern: "^[a-z_0-9]+(\\.[a-z_0-9]+)*$"}
          description: dotted config key (camera.hfov_deg) -> its value in this setting
  spatial_encoding:
    type: object
    additionalProperties: false
    required: [n_references, group_size, close_max_m, distant_min_m, same_max_deg, different_min_deg, figure]
    properties:
      n_references: {type: integer, minimum: 1}
      group_size: {type: integer, minimum: 2}
      close_max_m: {type: number, exclusiveMinimum: 0}
      distant_min_m: {type: number, exclusiveMinimum: 0}
      same_max_deg: {type: number, minimum: 0, maximum: 180}
      different_min_deg: {type: number, minimum: 0, maximum: 180}
      figure: {$ref: "#/$defs/model"}
  wall_experiments:
    type: object
    propertyNames: {$ref: "#/$defs/name"}
    additionalProperties:
      type: object
      additionalProperties: false
      required: [cells_arena, method, k, probe_set, inference_probe_set, before]
      properties:
        inference_probe_set:
          $ref: "#/$defs/name"
          description: >-
            probe set of the position-level tests (permutation of whole positions' side
            labels, model with crossed position effects and separation); at least 6
            positions a side make an exact permutation informative
        cells_arena: {$ref: "#/$defs/name"}
        method: {enum: [multimodal, cnn]}
        k: {type: integer, minimum: 1}
        probe_set: {$ref: "#/$defs/name"}
        before: {$ref: "#/$defs/name"}
        after: {$ref: "#/$defs/name"}
  wall_figures:
    type: object
    additionalProperties: false
    required: [matrices, before_after]
    properties:
      matrices:
        type: object
        additionalProperties: false
        required: [experiment, headings]
        properties:
          experiment: {$ref: "#/$defs/name"}
          headings:
            type: array
            items: {type: integer, minimum: 0, maximum: 7}
            minItems: 1
      before_after:
        type: object
        additionalProperties: false
        required: [experiment, heading]
        properties:
          experiment: {$ref: "#/$defs/name"}
          heading: {type: integer, minimum: 0, maximum: 7}
  report:
    type: object
    additionalProperties: false
    required: [published, ca1_literature]
    properties:
      published: {type: string}
      ca1_literature:
        type: string
        description: published place-cell criteria and CA1 values with their sources (tables/place_cells_vs_ca1.csv)
  export:
    type: object
    additionalProperties: false
    default: {nwb: false}
    description: exports beside the workflow's own files (off by default, costing nothing)
    properties:
      nwb:
        type: boolean
        default: false
        description: one NWB file per model and seed, results/seed<N>/<arena>/nwb/<method>_k<k>.nwb
  analysis:
    type: object
    additionalProperties: false
    required: [enabled, rate_maps, n_shuffles, shuffle_mode, conventions, held_out_walk, stop_blocks, field_threshold_fraction, field_min_bins, place_cell_criteria, decoder, sparsity_variants]
    properties:
      enabled: {type: boolean}
      rate_maps:
        type: object
        additionalProperties: false
        required: [bin_size_m, extent_m, smoothing_sigma_bins, min_occupancy]
        properties:
          bin_size_m: {type: number, exclusiveMinimum: 0}
          extent_m: {type: number, exclusiveMinimum: 0}
          smoothing_sigma_bins: {type: number, minimum: 0}
          min_occupancy: {type: number, minimum: 0}
      n_shuffles: {type: integer, minimum: 1}
      shuffle_mode: {enum: [circular, permutation]}
      conventions: {enum: [skaggs, bnt]}
      held_out_walk: {type: boolean}
      stop_blocks: {type: integer, minimum: 2}
      field_threshold_fraction: {type: number, exclusiveMinimum: 0, maximum: 1}
      field_min_bins: {type: integer, minimum: 1}
      place_cell_criteria:
        type: object
        additionalProperties: false
        required: [min_information_bits, max_field_fraction, min_stability]
        description: a cell is a place cell when it meets all (vpce.analysis.place_cell_classification)
        properties:
          min_information_bits: {type: number, minimum: 0}
          max_field_fraction: {type: number, exclusiveMinimum: 0, maximum: 1}
          min_stability: {type: number, minimum: -1, maximum: 1}
      decoder:
        type: object
        additionalProperties: false
        required: [n_neighbors, metric, recall_radii_m]
        properties:
          n_neighbors: {type: integer, minimum: 1}
          metric: {enum: [euclidean, cosine]}
          recall_radii_m:
            type: array
            items: {type: number, exclusiveMinimum: 0}
            minItems: 1
      sparsity_variants:
        type: array
        minItems: 1
        items:
          type: object
          additionalProperties: false
          required: [name, sparsity]
          properties:
            name: {type: string, pattern: "^[A-Za-z0-9_.-]+$"}
            sparsity: {enum: [none, threshold, kwta]}
            sparsity_threshold: {type: number, minimum: 0, maximum: 1}
            sparsity_k: {type: integer, minimum: 1}

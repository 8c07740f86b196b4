# Default, paper-scale configuration of the VPCE workflow. Keys are documented in
# config/README.md and validated against workflow/schemas/config.schema.yaml.

# Master seeds, one independent replicate of the whole study each: exploration, split,
# reference draws, k-means and shuffles derive from it. config/replicates.yaml runs five.
seeds: [1]

# Arenas to explore (resources/arenas/<name>.yaml); the wall experiments also render
# probes in the arenas named under `probes`.
arenas: [open, walls]
arena_dir: resources/arenas
probe_dir: resources/probes

camera:
  width: 224
  height: 224
  hfov_deg: 45.0
  mount_height: 0.15
  near: 0.02
  far: 15.0

lidar:
  beams: 360
  min_range: 0.05
  max_range: 12.0
  mount_height: 0.2

robot:
  collision_radius: 0.25

exploration:
  iterations: 1000
  step: 0.3
  sector_half_width_deg: 22.5
  bias_weights: [3.0, 2.0, 1.0, 0.0, 0.0]
  formation_fraction: 0.8
  # Imperfect actuation, as a physical robot has (not in the paper): normal SDs of each
  # move's length and heading. Without it 0.3 m moves revisit poses exactly and the
  # renderer makes identical images. See config/README.md.
  actuation_noise: {step_m: 0.01, heading_deg: 2.0}

# Probe set (resources/probes/<name>.yaml) -> arenas it is rendered in.
probes:
  wall1: [walls, walls_wall1_removed, open, open_wall_added]
  wall1_dense: [walls, walls_wall1_removed, open, open_wall_added]

render:
  batch_size: 256

features:
  methods: [multimodal, cnn]
  threads: 2
  read_batch_size: 64
  multimodal:
    blocks: [hog, color, spatial]
    block_scaling: none
  cnn:
    backbone: auto
    weights: imagenet
    weights_path: null
    pool: avg
    precision: auto
    runtime: auto
    batch_size: 32

cells:
  arenas: [open, walls]
  k: [10, 20, 100, 500]
  alpha: max
  normalize: minmax
  n_init: 1
  max_iter: 300
  tol: 1.0e-4
  threads: 1  # one: k-means gives the same bits on any --cores, and two fits run side by side

# Paper 4.3: references from the evaluation split, four groups of `group_size` each.
# Close: within close_max_m; distant: at least distant_min_m apart; same heading: the
# same one of the 8 headings (0 deg apart); different: at least 90 deg apart. See
# config/README.md for why.
spatial_encoding:
  n_references: 200
  group_size: 5
  close_max_m: 0.5
  distant_min_m: 2.0
  same_max_deg: 0.0
  different_min_deg: 90.0
  figure: {arena: open, method: cnn, k: 100}

# Paper 4.4-4.5: place cells formed in `cells_arena` (never refitted) encode a probe set
# rendered in `before` (and, for a change, `after`); same- vs opposite-side tests.
wall_experiments:
  walls: {cells_arena: walls, method: multimodal, k: 100, probe_set: wall1, inference_probe_set: wall1_dense, before: walls}
  wall_addition: {cells_arena: open, method: multimodal, k: 100, probe_set: wall1, inference_probe_set: wall1_dense, before: open, after: open_wall_added}
  wall_removal: {cells_arena: walls, method: multimodal, k: 100, probe_set: wall1, inference_probe_set: wall1_dense, before: walls, after: walls_wall1_removed}
wall_figures:
  matrices: {experiment: walls, headings: [1, 2]}       # theta = 0.79 and 1.57 (paper)
  before_after: {experiment: wall_removal, heading: 6}  # theta = 4.71 (paper)

report:
  published: resources/paper/published.yaml
  ca1_literature: resources/literature/ca1_place_cells.yaml

# Exports beside the workflow's own files: one NWB file per model and seed (pynapple,
# the NWB Inspector, DANDI; see the README).
export: {nwb: false}

# Beyond the paper: place-field statistics, decoding, sparsity and remapping.
analysis:
  enabled: true
  rate_maps: {bin_size_m: 0.2, extent_m: 2.8, smoothing_sigma_bins: 1.0, min_occupancy: 1.0}
  n_shuffles: 100
  shuffle_mode: circular
  conventions: skaggs
  held_out_walk: true
  stop_blocks: 5
  field_threshold_fraction: 0.2
  field_min_bins: 4
  place_cell_criteria: {min_information_bits: 0.25, max_field_fraction: 0.5, min_stability: 0.5}
  decoder: {n_neighbors: 5, metric: euclidean, recall_radii_m: [0.3, 0.5, 1.0]}
  sparsity_variants:
    - {name: dense, sparsity: none}
    - {name: threshold_0.5, sparsity: threshold, sparsity_threshold: 0.5}
    - {name: kwta_10, sparsity: kwta, sparsity_k: 10}

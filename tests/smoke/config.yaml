# Smoke configuration: the whole DAG on tiny data, for tests. Same keys as
# config/config.yaml; only sizes differ.
seeds: [7]
arenas: [open, walls]
arena_dir: resources/arenas
probe_dir: resources/probes
camera: {width: 64, height: 64, hfov_deg: 45.0, mount_height: 0.15, near: 0.02, far: 15.0}
lidar: {beams: 360, min_range: 0.05, max_range: 12.0, mount_height: 0.2}
robot: {collision_radius: 0.25}
exploration:
  iterations: 40
  step: 0.3
  sector_half_width_deg: 22.5
  bias_weights: [3.0, 2.0, 1.0, 0.0, 0.0]
  formation_fraction: 0.8
  actuation_noise: {step_m: 0.01, heading_deg: 2.0}
probes:
  wall1: [walls, walls_wall1_removed, open, open_wall_added]
  wall1_dense: [walls, walls_wall1_removed, open, open_wall_added]
render: {batch_size: 64}
features:
  methods: [multimodal, cnn]
  threads: 2
  read_batch_size: 32
  multimodal: {blocks: [hog, color, spatial], block_scaling: none}
  # the CNN at the 64 px images' own size (the paper's 224 px input would upsample them;
  # the bf16 tolerance test forces 224 itself)
  cnn: {backbone: efficientnet_lite0, weights: imagenet, weights_path: null, pool: avg, precision: auto, batch_size: 32, input_size: 64}
cells:
  arenas: [open, walls]
  k: [3, 5]
  alpha: max
  normalize: minmax
  n_init: 1
  max_iter: 300
  tol: 1.0e-4
  threads: 1
spatial_encoding:
  n_references: 30
  group_size: 2
  close_max_m: 0.6
  distant_min_m: 1.0
  same_max_deg: 0.0
  different_min_deg: 90.0
  figure: {arena: open, method: cnn, k: 5}
wall_experiments:
  walls: {cells_arena: walls, method: multimodal, k: 5, probe_set: wall1, inference_probe_set: wall1_dense, before: walls}
  wall_addition: {cells_arena: open, method: multimodal, k: 5, probe_set: wall1, inference_probe_set: wall1_dense, before: open, after: open_wall_added}
  wall_removal: {cells_arena: walls, method: multimodal, k: 5, probe_set: wall1, inference_probe_set: wall1_dense, before: walls, after: walls_wall1_removed}
wall_figures:
  matrices: {experiment: walls, headings: [1, 2]}       # theta = 0.79 and 1.57 (paper)
  before_after: {experiment: wall_removal, heading: 6}  # theta = 4.71 (paper)
report:
  published: resources/paper/published.yaml
  ca1_literature: resources/literature/ca1_place_cells.yaml
export: {nwb: false}
analysis:
  enabled: true
  rate_maps: {bin_size_m: 0.4, extent_m: 2.8, smoothing_sigma_bins: 1.0, min_occupancy: 1.0}
  n_shuffles: 20
  shuffle_mode: circular
  conventions: skaggs
  held_out_walk: true
  stop_blocks: 3
  field_threshold_fraction: 0.2
  field_min_bins: 2
  place_cell_criteria: {min_information_bits: 0.25, max_field_fraction: 0.5, min_stability: 0.5}
  decoder: {n_neighbors: 3, metric: euclidean, recall_radii_m: [0.3, 0.5, 1.0]}
  sparsity_variants:
    - {name: dense, sparsity: none}
    - {name: threshold_0.5, sparsity: threshold, sparsity_threshold: 0.5}
    - {name: kwta_2, sparsity: kwta, sparsity_k: 2}

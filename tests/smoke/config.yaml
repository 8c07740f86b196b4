# Smoke configuration: the whole DAG on tiny data, for tests. Same keys as
# config/config.yaml; only sizes differ.
seed: 7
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
probes:
  wall1: [walls, walls_wall1_removed, open, open_wall_added]
render: {batch_size: 64}
features:
  methods: [multimodal, cnn]
  threads: 2
  read_batch_size: 32
  multimodal: {blocks: [hog, color, spatial], block_scaling: none}
  cnn: {backbone: efficientnet_lite0, weights: imagenet, weights_path: null, pool: avg, precision: auto, batch_size: 32}
cells:
  arenas: [open, walls]
  k: [3, 5]
  alpha: max
  normalize: minmax
  n_init: 1
  max_iter: 300
  tol: 1.0e-4
  threads: 2

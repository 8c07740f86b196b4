# Default, paper-scale configuration of the VPCE workflow. Keys are documented in
# config/README.md and validated against workflow/schemas/config.schema.yaml.

# Master seed: exploration, split and everything random downstream derive from it.
seed: 1

# Arenas to explore (resources/arenas/<name>.yaml); the wall experiments also render
# probes in the arenas named under `probes`.
arenas: [open, walls, open_wall_added, walls_wall1_removed]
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

# Probe set (resources/probes/<name>.yaml) -> arenas it is rendered in.
probes:
  wall1: [walls, walls_wall1_removed, open, open_wall_added]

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
    batch_size: 32

cells:
  arenas: [open, walls]
  k: [10, 20, 100, 500]
  alpha: max
  normalize: minmax
  n_init: 1
  max_iter: 300
  tol: 1.0e-4
  threads: 2

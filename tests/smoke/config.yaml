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

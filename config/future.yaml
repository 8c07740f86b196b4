# The paper's Future Work as experiments, opt-in. Use on top of the default config:
#   .venv/bin/snakemake --cores 2 --configfile config/future.yaml
# Clusterings beyond k-means ("hierarchical or graph-based clustering approaches that
# incorporate motion continuity"): each fitted at the paper's k = 100 beside the k-means
# cells, measured by Tables 1 and 2, the place-field statistics and decoding
# (results/seed<N>/tables/clusterings.csv and figures/clusterings.png); every per-model
# table gains a `clustering` column, and the paper's comparisons keep the k-means rows.
cells:
  clusterings:
    agglomerative: [100]
    gmm: [100]
    motion: [100]
# Robustness to real-world perturbations ("perceptual noise, changes in lighting and
# occlusion, and imperfect actuation"): 200 seeded poses of each fitted arena's held-out
# walk, perturbed at three strengths each, encoded by every model's unchanged cells
# (results/seed<N>/tables/robustness.csv, robustness_claims.csv, figures/robustness.png).
robustness:
  n_poses: 200
  n_shuffles: 99
  figure_k: 100
  perturbations:
    brightness: [0.1, 0.2, 0.4]        # added, share of full scale
    contrast: [0.25, 0.5, 0.75]        # share of the contrast removed
    gaussian_noise: [0.02, 0.05, 0.1]  # sd, share of full scale
    shot_noise: [0.02, 0.05, 0.1]      # relative photon noise at full scale
    blur: [1.0, 2.0, 4.0]              # Gaussian sd, pixels (of the 224-pixel image)
    occlusion: [0.1, 0.25, 0.5]        # share of the image hidden
    light_direction: [45, 90, 180]     # degrees turned about the vertical
    light_elevation: [15, 30, 45]      # degrees the light is lowered
    shadows: [15, 30, 45]              # the same, casting shadows
    light_colour: [0.25, 0.5, 1.0]     # warm tint
    landmark_recoloured: [1, 2, 4]     # landmarks painted the perimeter's grey
    landmark_removed: [1, 2, 4]        # landmarks removed
    position_jitter: [0.05, 0.1, 0.2]  # sd, metres
    heading_jitter: [5, 10, 20]        # sd, degrees
# How many place cells an arena needs ("the relationship between environment size and the
# number of place cells required"): the open arena's plan at three sizes (each an arena
# open_r<cm> generated under results/arenas/, iterations in proportion to its free area),
# k-means cells on a grid of k, decoded on each size's held-out walk; the k at which the
# median error falls to each fraction of the width, and its power law in the free area
# (results/seed<N>/tables/scale*.csv, figures/scale.png; across seeds
# results/tables/scale_relation.csv and figures/scale_relation.png).
scale:
  template: open
  circumradii: [2.61, 3.6, 5.0]
  methods: [multimodal, cnn]
  k: [10, 20, 50, 100, 200, 500]
  error_fractions: [0.1, 0.125, 0.15]
# How much the verdicts depend on what the paper leaves open: each setting reruns the
# pipeline up to the claims with one parameter changed (results/sensitivity/<setting>/;
# the four threshold settings only the groups, Table 2 and the claims, on the default
# run's files), and results/tables/sensitivity_claims.csv says in how many settings each
# claim holds.
# Defaults: hfov 45 deg, 224 x 224 images, bias weights [3, 2, 1, 0, 0] (softmax logits of
# turning 0, 45, 90, 135, 180 deg from the previous move: half and double them is a softer
# and a sharper preference for going on), Table 2 close at most 0.5 m and distant at
# least 2.0 m.
sensitivity:
  settings:
    hfov_30: {camera.hfov_deg: 30.0}
    hfov_60: {camera.hfov_deg: 60.0}
    image_128: {camera.width: 128, camera.height: 128}
    image_320: {camera.width: 320, camera.height: 320}
    bias_half: {exploration.bias_weights: [1.5, 1.0, 0.5, 0.0, 0.0]}
    bias_double: {exploration.bias_weights: [6.0, 4.0, 2.0, 0.0, 0.0]}
    close_0_3: {spatial_encoding.close_max_m: 0.3}
    close_0_75: {spatial_encoding.close_max_m: 0.75}
    distant_1_5: {spatial_encoding.distant_min_m: 1.5}
    distant_2_5: {spatial_encoding.distant_min_m: 2.5}

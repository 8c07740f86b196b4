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

# Five independent replicates of the whole study (exploration, split, reference draws,
# k-means, shuffles). Use on top of the default config:
#   .venv/bin/snakemake --cores 2 --configfile config/replicates.yaml
# Every table in results/tables/ then reports the mean and 95 % CI across the seeds, and
# results/tables/claims.csv in how many seeds each claim of the paper holds.
seeds: [1, 2, 3, 4, 5]

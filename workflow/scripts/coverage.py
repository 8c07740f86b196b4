"""Rule coverage: how much of each explored arena's free space the robot reached."""

from vpce.figures import coverage_figure, save_figure
from vpce.io import log_to_file, write_csv
from vpce.pipeline import coverage_figure_data, coverage_table

log_to_file(snakemake.log[0])
write_csv(snakemake.output.table, coverage_table(list(snakemake.input.observations)))
panels = coverage_figure_data(list(snakemake.input.arenas), list(snakemake.input.observations))
save_figure(coverage_figure(panels), snakemake.output.figure)

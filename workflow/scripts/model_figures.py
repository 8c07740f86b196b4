"""Rule model_figures: the activation example and the pipeline figure of one model."""

from vpce.arena import load_arena
from vpce.figures import activation_example_figure, pipeline_figure, save_figure
from vpce.io import log_to_file
from vpce.pipeline import model_figure_data

log_to_file(snakemake.log[0])
data = model_figure_data(
    snakemake.input.observations, snakemake.input.features, snakemake.input.cells, snakemake.input.activations
)
model = snakemake.params.model
title = f"{model['arena']} arena, {model['method']} features, k = {model['k']}"
arena = load_arena(snakemake.input.arena)
save_figure(
    activation_example_figure(arena, data["pose"], data["query_image"], data["activation"], title),
    snakemake.output.activation,
)
save_figure(
    pipeline_figure(
        data["sample_images"],
        data["projected"],
        data["labels"],
        data["projected_centres"],
        data["query_image"],
        data["query_point"],
        data["activation"],
        title,
    ),
    snakemake.output.pipeline,
)

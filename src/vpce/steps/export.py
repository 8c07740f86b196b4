"""Steps of `rules/export.smk` (and `vpce export-nwb`): one model as an NWB file."""

from __future__ import annotations

from vpce.io import file_sha256, read_metadata
from vpce.nwb import model_nwb_file, write_nwb
from vpce.steps.files import load_model


def export_nwb(
    observations_file: str, features_file: str, cells_file: str, output: str, model_config_sha256=None
) -> None:
    """Every observation of the cells' arena, its pose and the cells' activation, as NWB.

    The three files must belong together (checked before any work): the fitted walk of the
    arena and seed the cells were formed on, and features made by the pipeline the cells
    record. A features file does not record its walk's seed: features of another seed's
    walk of the same length would pass.
    """
    cells = read_metadata(cells_file)
    observations = read_metadata(observations_file)
    features = read_metadata(features_file)
    for path, metadata, kind in ((cells_file, cells, "cells"), (observations_file, observations, "observations")):
        if metadata.get("kind") != kind:
            raise ValueError(f"{path}: a {metadata.get('kind')} file, expected {kind}")
    if features != cells["features"]:
        raise ValueError(f"{features_file}: not the features of the pipeline {cells_file} was formed on")
    model = cells["model"]
    found = (observations["arena"], observations["seed"], observations.get("walk"))
    if found != (model["arena"], model["seed"], "fitted"):
        raise ValueError(
            f"{observations_file}: the {found[2]} walk of arena {found[0]!r}, seed {found[1]}; the cells were formed "
            f"on the fitted walk of arena {model['arena']!r}, seed {model['seed']}"
        )
    data = load_model(observations_file, features_file, cells_file)
    provenance = {
        **cells,
        "cells_sha256": file_sha256(cells_file),
        "model_config_sha256": model_config_sha256,
    }
    arena = {"name": observations["arena"], "sha256": observations["arena_sha256"]}
    write_nwb(output, model_nwb_file(data.poses, data.activations, provenance, arena))

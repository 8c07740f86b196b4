"""Steps of `rules/report.smk`: the paper against this run and the claim checks, the run's
provenance, and the tables across seeds."""

from __future__ import annotations

from importlib.metadata import version

import pandas as pd

from vpce.analysis.place_cell_classification import PlaceCellCriteria, place_cell_claims
from vpce.analysis.replicates import stack_seeds, summarise, summarise_breaking_strengths, summarise_verdicts
from vpce.analysis.replicates import summarise_claims as claims_across_seeds
from vpce.io import read_metadata, write_csv
from vpce.steps.files import MODEL_COLUMNS, kmeans_rows, read_yaml


def paper_comparison(published_file: str, tables: dict, outputs: dict, place_cell_criteria: dict) -> None:
    """`tables`: this seed's clustering quality, spatial encoding and wall tests (CSV paths),
    and its place-cell classification (`place_cells`) when the analysis ran: its claim is
    judged with `place_cell_criteria` (`analysis.place_cell_criteria`)."""
    from vpce.analysis.claims import check_claims, compare_table1, compare_table2, compare_wall_tests, paper_wall_tests

    published = read_yaml(published_file)
    # The paper's model is k-means: other clusterings have their own comparison.
    quality = kmeans_rows(pd.read_csv(tables["quality"]))
    spatial = kmeans_rows(pd.read_csv(tables["spatial"]))
    wall_tests = pd.read_csv(tables["wall_tests"])
    write_csv(outputs["table1"], compare_table1(quality, published))
    write_csv(outputs["table2"], compare_table2(spatial, published))
    write_csv(outputs["wall_tests"], compare_wall_tests(wall_tests, published))
    claims = check_claims(published, quality, spatial, wall_tests)
    if tables.get("place_cells"):  # an empty input list when analysis.enabled is false
        rows = place_cell_claims(
            kmeans_rows(pd.read_csv(tables["place_cells"])),
            list(MODEL_COLUMNS),
            PlaceCellCriteria(**place_cell_criteria),
        )
        claims = pd.concat([claims, pd.DataFrame(rows, columns=claims.columns)], ignore_index=True)
    write_csv(outputs["claims"], claims)
    write_csv(outputs["paper_df"], paper_wall_tests(published))


def run_info_table(observation_files: list[str], feature_files: list[str], seed: int) -> pd.DataFrame:
    """Key/value provenance: what every stage used, read from the files it wrote."""
    rows = [("seed", seed)]
    for path in observation_files:
        meta = read_metadata(path)
        source = meta.get("source", {"kind": "simulated"})
        rows += [
            (f"arena.{meta['arena']}.source", source["kind"]),
            (f"arena.{meta['arena']}.sha256", meta["arena_sha256"]),
            (f"arena.{meta['arena']}.stops", meta["n_stops"]),
        ]
        if source["kind"] == "recording":
            rows += [(f"arena.{meta['arena']}.{key}", source[key]) for key in ("images", "poses", "poses_sha256")]
            rows += [(f"arena.{meta['arena']}.defined.{key}", value) for key, value in source["defined"].items()]
        rows += [(f"arena.{meta['arena']}.{key}", value) for key, value in meta["coverage"].items() if key != "n_stops"]
    rows += [(f"versions.{name}", value) for name, value in read_metadata(observation_files[0])["versions"].items()]
    for path in feature_files:
        meta = read_metadata(path)
        for key, value in sorted(meta["extractor"].items()):
            if isinstance(value, (str, int, float, bool)) or value is None:
                rows.append((f"features.{path}.{key}", value))
    rows += [
        (f"versions.{name}", version(name))
        for name in ("torch", "torchvision", "onnxruntime", "scikit-learn", "scipy", "snakemake")
    ]
    return pd.DataFrame(rows, columns=["key", "value"]).drop_duplicates()


def run_info(observation_files: list[str], feature_files: list[str], seed: int, output: str) -> None:
    write_csv(output, run_info_table(observation_files, feature_files, seed))


def summarise_replicates(tables: dict, seeds: list[int], key_columns: dict, outputs: dict) -> None:
    """Each table across seeds (`vpce.analysis.replicates.summarise`): `tables` maps a table's name to its
    per-seed files (in `seeds` order), `key_columns` to the columns naming a row, `outputs`
    to the file it goes to."""
    for name, paths in tables.items():
        write_csv(outputs[name], summarise([pd.read_csv(path) for path in paths], seeds, list(key_columns[name])))


def summarise_study_claims(files: dict, keys: dict, seeds: list[int], outputs: dict) -> None:
    """Across seeds, the opt-in studies' claims (`files`: each seed's table, per name):
    the clustering claims' verdicts counted, the robustness claims' breaking strengths."""
    from vpce.analysis.clusterings import VERDICTS

    summaries = {
        "clustering_claims": lambda frames, key: summarise_verdicts(frames, seeds, key, VERDICTS),
        "robustness_claims": lambda frames, key: summarise_breaking_strengths(frames, seeds, key),
    }
    for name, paths in files.items():
        write_csv(outputs[name], summaries[name]([pd.read_csv(path) for path in paths], keys[name]))


def summarise_claims(
    claims: list[str], run_infos: list[str], seeds: list[int], claims_output: str, run_info_output: str
) -> None:
    """Claims held per seed, and every seed's provenance."""
    write_csv(claims_output, claims_across_seeds([pd.read_csv(p) for p in claims], seeds))
    write_csv(run_info_output, stack_seeds([pd.read_csv(p) for p in run_infos], seeds))

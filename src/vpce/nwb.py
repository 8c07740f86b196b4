"""One VPCE model as a Neurodata Without Borders file, for labs whose pipelines read NWB
(pynapple, the NWB Inspector, DANDI).

Conventions (they decide what a reader computes):

* Time base: one observation (one image: a stop and one of its 8 headings, in capture
  order ``obs_id``) is one time step of ``TIME_STEP_S`` = 1 s, at ``obs_id * 1 s``. There is
  no real clock in a simulated exploration; the step makes every observation count once in
  an occupancy, as the project's rate maps count it.
* Poses: ``processing/behavior/Position/position`` (x, y in metres, the arena file's frame)
  and ``processing/behavior/CompassDirection/heading`` (theta in radians, 0 = +x).
* Cells: ``processing/place_cells/activations``, a TimeSeries of (observations, k) min-max
  normalised activations (unitless, 0..1). Not a Units table: NWB's Units hold spike
  times of sorted units, and VPCE cells have a rate and no spikes, so units would need
  invented spikes.
* ``processing/place_cells/split`` says which observations formed the cells
  (1 = formation, 0 = evaluation).
* Provenance (the cells file's metadata: model, feature pipeline with backbone and
  precision, k-means settings; the cells file's SHA-256 and, from the workflow, that of the
  config sections that make a model) is JSON in the file's ``notes``; the arena's name and
  file hash in ``experiment_description``.
* The subject is the robot: NWB wants a species, so it is NCBI taxon 32630, "synthetic
  construct" (age ``P0D`` and sex ``U``, unknown, because NWB requires them).
* The session start is a fixed placeholder (``SESSION_START``), so the same model gives
  the same content. Not the same bytes: NWB gives every object a random UUID
  (``object_id``).
"""

from __future__ import annotations

import json
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import pandas as pd

from vpce.io import atomic_output

TIME_STEP_S = 1.0
# What an activation value is, by the cells' `normalize` (none given: not recorded).
NORMALISATION = {
    "minmax": "min-max normalised across the ensemble at each image, 0..1",
    "none": "the Gaussian RBF of the feature distance, 0..1, not normalised",
    None: "normalisation not recorded",
}
SESSION_START = datetime(2026, 1, 1, tzinfo=UTC)
# NWB and the NWB Inspector want a species; a robot has none. NCBI's taxon for things made,
# not born, is 32630 "synthetic construct".
SYNTHETIC_CONSTRUCT = "http://purl.obolibrary.org/obo/NCBITaxon_32630"


def model_nwb_file(poses: pd.DataFrame, activations: np.ndarray, provenance: dict, arena: dict):
    """The in-memory NWBFile of one model: `poses` (obs_id, x, y, theta, split, in obs_id
    order), the cells' `activations` of every observation, `provenance` (JSON-able, with
    its `model` (arena, method, k, seed) and `cells_sha256`) and `arena` (name, sha256)."""
    from hdmf.backends.hdf5 import H5DataIO
    from pynwb import NWBFile, TimeSeries
    from pynwb.behavior import CompassDirection, Position, SpatialSeries
    from pynwb.file import Subject

    obs_id = poses["obs_id"].to_numpy()
    if len(obs_id) != len(activations) or not np.all(np.diff(obs_id) > 0):
        raise ValueError("poses must be in increasing obs_id order, one row per activation row")
    model = provenance["model"]
    clustering = model.get("clustering")  # none for k-means: its names stay as they were
    label = f"k{model['k']}_{clustering}" if clustering else f"k{model['k']}"
    cells = f"k = {model['k']}, {clustering}" if clustering else f"k = {model['k']}"
    name = f"vpce_{model['arena']}_{model['method']}_{label}_seed{model['seed']}"
    nwb = NWBFile(
        session_description=(
            f"VPCE place cells ({model['method']} features, {cells}) of a simulated robot's exploration "
            f"of arena {arena['name']!r}, seed {model['seed']}; one time step is one camera image"
        ),
        identifier=f"{name}_{provenance['cells_sha256'][:16]}",
        session_start_time=SESSION_START,
        file_create_date=[SESSION_START],
        experiment_description=f"arena {arena['name']!r} (file sha256 {arena['sha256']}), simulated in pybullet",
        notes=json.dumps(provenance, sort_keys=True),
        keywords=["place cells", "visual place recognition", "simulation", "VPCE"],
        source_script="vpce (Visual Place Cell Encoding workflow)",
        source_script_file_name="vpce/nwb.py",
        subject=Subject(
            subject_id="robot",
            description=(
                "a simulated wheeled robot with a forward camera and a 2-D LiDAR (pybullet), not an animal: species "
                "is NCBI taxon 32630, 'synthetic construct', and age and sex do not apply"
            ),
            species=SYNTHETIC_CONSTRUCT,
            sex="U",
            age="P0D",
        ),
    )
    time = _time_base(obs_id)
    behavior = nwb.create_processing_module("behavior", "the robot's pose at each camera image")
    behavior.add(
        Position(
            spatial_series=SpatialSeries(
                name="position",
                description="robot position at each image (x, y)",
                data=poses[["x", "y"]].to_numpy(dtype=np.float64),
                **time,
                reference_frame="the arena file's frame: (0, 0) the arena centre, metres",
                unit="meters",
            )
        )
    )
    behavior.add(
        CompassDirection(
            spatial_series=SpatialSeries(
                name="heading",
                description="camera heading theta at each image; 0 = +x, counter-clockwise",
                data=poses["theta"].to_numpy(dtype=np.float64),
                **time,
                reference_frame="0 rad along +x of the arena frame, counter-clockwise",
                unit="radians",
            )
        )
    )
    cells = nwb.create_processing_module("place_cells", "VPCE place cells: Gaussian RBFs of feature distance")
    cells.add(
        TimeSeries(
            name="activations",
            description=f"activation of each of the {activations.shape[1]} place cells at each image",
            data=H5DataIO(np.asarray(activations, dtype=np.float32), compression="gzip"),
            **time,
            unit="n.a.",
            comments=f"unitless; {NORMALISATION[provenance.get('params', {}).get('normalize')]}; columns: cells 0..k-1",
        )
    )
    cells.add(
        TimeSeries(
            name="split",
            description="1 where the image formed the cells (k-means), 0 where it was held for evaluation",
            data=(poses["split"].to_numpy() == "formation").astype(np.uint8),
            **time,
            unit="n.a.",
        )
    )
    return nwb


def _time_base(obs_id: np.ndarray) -> dict:
    """TimeSeries timing arguments: a rate where the observations are consecutive (NWB's
    best practice for regular sampling), else one timestamp each."""
    if np.all(np.diff(obs_id) == 1):
        return {"starting_time": float(obs_id[0]) * TIME_STEP_S, "rate": 1.0 / TIME_STEP_S}
    return {"timestamps": obs_id.astype(np.float64) * TIME_STEP_S}


def write_nwb(path: str | Path, nwb) -> None:
    """Write `nwb` atomically (a temporary name in the folder, renamed when complete)."""
    from pynwb import NWBHDF5IO

    with atomic_output(path) as temporary:
        with NWBHDF5IO(str(temporary), "w") as io:
            io.write(nwb)

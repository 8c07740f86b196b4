"""Experiments on VPCE activation patterns: spatial encoding (paper 4.3) and walls (4.4-4.5).

Pure functions over numpy arrays and pandas DataFrames; no file I/O. Poses carry an
``obs_id``; activation matrices are looked up through a parallel ``obs_ids`` array, so the
same functions serve the evaluation split, the probe sets, and any other pose table.

Metrics (``METRICS``), all between activation patterns (rows of an activation matrix):

* ``"cosine"``: cosine similarity, higher is more similar.
* ``"pearson"``: Pearson correlation across cells, higher is more similar.
* ``"euclidean"``: Euclidean distance, LOWER is more similar.

Policies the paper leaves open, defined here:

* Undefined similarities are NaN, never a warning: Pearson is undefined for a constant
  (zero-variance) pattern, cosine for an all-zero pattern. Min-max normalised
  activations produce such patterns (all 0 or all 1 when every cell ties). Aggregations
  drop NaN and report ``n`` of what was kept.
* Thresholds are inclusive (``<=`` / ``>=``); distances are compared with a 1e-9 m
  tolerance and heading differences are rounded to 1e-6 degrees, so that floating-point
  noise in ``theta = heading * pi/4`` or in accumulated 0.3 m steps does not flip a pose
  across a threshold.
* A reference lacking enough candidates for any grouping is skipped and counted, never
  padded, so every used reference contributes exactly ``group_size`` members per group.
* t statistics are signed same-side minus opposite-side (as in the paper: t > 0 for
  cosine, t < 0 for Euclidean when the wall separates the codes). Cohen's d uses the
  pooled SD and is NaN, never +-inf, when the pooled SD is 0.
* Caveat kept visible rather than corrected: the paper's t-test treats every pair as an
  independent observation, but pairs that share a probe are correlated, so its p-values
  are optimistic. ``same_vs_opposite_tests`` reproduces the paper's test as specified.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import pandas as pd

from vpce.world.headings import heading_difference_deg

METRICS = ("cosine", "pearson", "euclidean")
GROUPINGS = ("Close-Same", "Close-Different", "Distant-Same", "Distant-Different")

_DISTANCE_TOL_M = 1e-9


# --------------------------------------------------------------------------- similarity


def _as_matrix(values, name: str) -> np.ndarray:
    array = np.asarray(values, dtype=np.float64)
    if array.ndim == 1:
        array = array[np.newaxis, :]
    if array.ndim != 2:
        raise ValueError(f"{name} must be a 1-D pattern or a 2-D (n, k) matrix, got shape {array.shape}")
    if array.shape[1] == 0:
        raise ValueError(f"{name} has no cells (k = 0)")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} contains NaN or infinite activations")
    return array


def similarity(A, B) -> dict[str, np.ndarray]:
    """All three metrics between every row of A (n, k) and every row of B (m, k).

    Returns {"cosine": (n, m), "pearson": (n, m), "euclidean": (n, m)}: cosine and
    Pearson as similarities (1 - scipy's cosine / correlation distance, clipped to
    [-1, 1] against rounding), Euclidean as a distance. A pair involving an all-zero
    pattern has cosine NaN; a pair involving a constant pattern has Pearson NaN. These
    are set explicitly (not left to scipy) and no RuntimeWarning escapes.
    """
    from scipy.spatial.distance import cdist  # here, as in `draw_groups`: the other steps skip scipy.spatial's 0.3 s

    A = _as_matrix(A, "A")
    B = _as_matrix(B, "B")
    if A.shape[1] != B.shape[1]:
        raise ValueError(f"A has {A.shape[1]} cells per pattern but B has {B.shape[1]}")
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore", RuntimeWarning)
        cosine = 1.0 - cdist(A, B, "cosine")
        pearson = 1.0 - cdist(A, B, "correlation")
        euclidean = cdist(A, B, "euclidean")
    zero_a, zero_b = ~np.any(A != 0, axis=1), ~np.any(B != 0, axis=1)
    flat_a, flat_b = np.all(A == A[:, :1], axis=1), np.all(B == B[:, :1], axis=1)
    cosine = np.clip(cosine, -1.0, 1.0)
    cosine[zero_a[:, None] | zero_b[None, :]] = np.nan
    pearson = np.clip(pearson, -1.0, 1.0)
    pearson[flat_a[:, None] | flat_b[None, :]] = np.nan
    return {"cosine": cosine, "pearson": pearson, "euclidean": euclidean}


def _row_lookup(obs_ids, activations) -> tuple[pd.Index, np.ndarray]:
    """Validated obs_id -> row index, so groups and pairs can name observations by id."""
    ids = pd.Index(np.asarray(obs_ids))
    activations = _as_matrix(activations, "activations")
    if ids.ndim != 1 or len(ids) != activations.shape[0]:
        raise ValueError(f"obs_ids has {len(ids)} entries but activations has {activations.shape[0]} rows")
    if not ids.is_unique:
        raise ValueError(f"obs_ids are not unique: {sorted(ids[ids.duplicated()].unique().tolist())[:10]}")
    return ids, activations


def _rows_of(ids: pd.Index, wanted, what: str) -> np.ndarray:
    wanted = np.asarray(wanted)
    rows = ids.get_indexer(wanted)
    if np.any(rows < 0):
        missing = pd.unique(wanted[rows < 0])
        raise KeyError(
            f"{what} refers to obs_id(s) not in obs_ids: {missing[:10].tolist()}{' ...' if len(missing) > 10 else ''}"
        )
    return rows


def _require_columns(frame: pd.DataFrame, columns, name: str) -> None:
    missing = [c for c in columns if c not in frame.columns]
    if missing:
        raise ValueError(f"{name} lacks column(s) {missing}; it has {list(frame.columns)}")


# ------------------------------------------------------------------ spatial encoding (4.3)


@dataclass(frozen=True)
class GroupingSpec:
    """Thresholds for the four groupings of paper 4.3 (the paper gives none; see config).

    close: distance <= close_max_m; distant: distance >= distant_min_m; same heading:
    circular heading difference <= same_max_deg; different: >= different_min_deg.
    """

    n_references: int = 200
    group_size: int = 5
    close_max_m: float = 0.5
    distant_min_m: float = 2.0
    same_max_deg: float = 0.0
    different_min_deg: float = 90.0

    def __post_init__(self):
        if int(self.n_references) != self.n_references or self.n_references < 1:
            raise ValueError(f"n_references must be a positive integer, got {self.n_references}")
        if int(self.group_size) != self.group_size or self.group_size < 1:
            raise ValueError(f"group_size must be a positive integer, got {self.group_size}")
        if not 0 <= self.close_max_m < self.distant_min_m:
            raise ValueError(
                f"need 0 <= close_max_m < distant_min_m (disjoint groups), got {self.close_max_m}, {self.distant_min_m}"
            )
        if not 0 <= self.same_max_deg < self.different_min_deg <= 180:
            raise ValueError(
                f"need 0 <= same_max_deg < different_min_deg <= 180 (disjoint groups), got "
                f"{self.same_max_deg}, {self.different_min_deg}"
            )


def _grouping_masks(distance: np.ndarray, heading_diff: np.ndarray, spec: GroupingSpec) -> dict[str, np.ndarray]:
    close = distance <= spec.close_max_m + _DISTANCE_TOL_M
    distant = distance >= spec.distant_min_m - _DISTANCE_TOL_M
    same = heading_diff <= spec.same_max_deg
    different = heading_diff >= spec.different_min_deg
    return {
        "Close-Same": close & same,
        "Close-Different": close & different,
        "Distant-Same": distant & same,
        "Distant-Different": distant & different,
    }


def draw_groups(poses: pd.DataFrame, spec: GroupingSpec, rng: np.random.Generator) -> tuple[pd.DataFrame, dict]:
    """Draw references and their four groups of members (paper 4.3), reproducibly.

    References are drawn without replacement (all poses if there are fewer than
    ``spec.n_references``). For each reference the candidates of a grouping are the
    other poses meeting both its distance and heading conditions; a reference with fewer
    than ``group_size`` candidates in any grouping is skipped (not padded) and counted.
    Random draws happen in a fixed order (references, then per used reference each
    grouping in GROUPINGS order), so the same generator state gives the same groups.

    Returns (groups, summary): groups has one row per member with columns reference,
    grouping, member, distance_m, heading_difference_deg; summary has n_poses,
    n_references_requested, n_references_drawn, n_references_used, n_references_skipped,
    fewer_poses_than_requested and skipped_by_grouping ({grouping: references lacking it}).
    """
    from scipy.spatial.distance import cdist  # here, as in `similarity`

    _require_columns(poses, ["obs_id", "x", "y", "theta"], "poses")
    rng = np.random.default_rng(rng)
    obs_id = poses["obs_id"].to_numpy()
    if not pd.Index(obs_id).is_unique:
        raise ValueError("poses has duplicate obs_id values")
    xy = poses[["x", "y"]].to_numpy(dtype=np.float64)
    theta = poses["theta"].to_numpy(dtype=np.float64)
    if not (np.all(np.isfinite(xy)) and np.all(np.isfinite(theta))):
        raise ValueError("poses has non-finite x, y or theta")
    n_poses = len(poses)
    n_drawn = min(spec.n_references, n_poses)
    reference_rows = rng.choice(n_poses, size=n_drawn, replace=False) if n_drawn else np.empty(0, int)

    distance = cdist(xy[reference_rows], xy, "euclidean")
    heading_diff = heading_difference_deg(theta[reference_rows], theta)
    masks = _grouping_masks(distance, heading_diff, spec)
    for mask in masks.values():
        mask[np.arange(n_drawn), reference_rows] = False  # a reference is never its own member
    counts = {g: masks[g].sum(axis=1) for g in GROUPINGS}
    lacking = {g: counts[g] < spec.group_size for g in GROUPINGS}
    skip = np.logical_or.reduce([lacking[g] for g in GROUPINGS]) if n_drawn else np.zeros(0, bool)

    ref_idx, grouping_col, member_rows = [], [], []
    for i in np.flatnonzero(~skip):
        for g in GROUPINGS:
            chosen = rng.choice(np.flatnonzero(masks[g][i]), size=spec.group_size, replace=False)
            ref_idx.append(np.full(spec.group_size, i))
            grouping_col.extend([g] * spec.group_size)
            member_rows.append(chosen)
    ref_idx = np.concatenate(ref_idx) if ref_idx else np.empty(0, int)
    member_rows = np.concatenate(member_rows) if member_rows else np.empty(0, int)
    groups = pd.DataFrame(
        {
            "reference": obs_id[reference_rows[ref_idx]],
            "grouping": pd.Series(grouping_col, dtype=object),
            "member": obs_id[member_rows],
            "distance_m": distance[ref_idx, member_rows],
            "heading_difference_deg": heading_diff[ref_idx, member_rows],
        }
    )
    summary = {
        "n_poses": int(n_poses),
        "n_references_requested": int(spec.n_references),
        "n_references_drawn": int(n_drawn),
        "fewer_poses_than_requested": bool(n_poses < spec.n_references),
        "n_references_used": int((~skip).sum()),
        "n_references_skipped": int(skip.sum()),
        "skipped_by_grouping": {g: int(lacking[g].sum()) for g in GROUPINGS},
    }
    return groups, summary


def _finite_mean(values: np.ndarray) -> float:
    finite = values[np.isfinite(values)]
    return float(finite.mean()) if finite.size else np.nan


def _mean_sd_n(values: list[float]) -> tuple[float, float, int]:
    values = np.asarray(values, dtype=np.float64)
    finite = values[np.isfinite(values)]
    n = int(finite.size)
    mean = float(finite.mean()) if n else np.nan
    sd = float(finite.std(ddof=1)) if n >= 2 else np.nan
    return mean, sd, n


def spatial_encoding(groups: pd.DataFrame, obs_ids, activations) -> pd.DataFrame:
    """Table 2 of the paper: per grouping and metric, mean/sd/n across references.

    ``pairs == "reference"``: per reference, the mean of metric(reference, member) over
    its members; ``pairs == "within"``: per reference, the mean over distinct member
    pairs. NaN pair values (constant patterns) are dropped before each per-reference
    mean; a reference with no finite value is dropped from the across-reference mean,
    sd (ddof=1) and n. ``n_pairs`` counts the finite pair values behind the kept
    references. Rows are ordered GROUPINGS x METRICS x (reference, within).
    """
    _require_columns(groups, ["reference", "grouping", "member"], "groups")
    ids, activations = _row_lookup(obs_ids, activations)
    ref_rows = _rows_of(ids, groups["reference"].to_numpy(), "groups.reference")
    mem_rows = _rows_of(ids, groups["member"].to_numpy(), "groups.member")
    frame = pd.DataFrame({"ref": ref_rows, "grouping": groups["grouping"].to_numpy(), "mem": mem_rows})

    per_ref = {(g, m, p): [] for g in GROUPINGS for m in METRICS for p in ("reference", "within")}
    n_pairs = dict.fromkeys(per_ref, 0)
    extra = sorted(set(frame["grouping"]) - set(GROUPINGS))
    if extra:
        raise ValueError(f"groups has unknown grouping(s) {extra}; expected {GROUPINGS}")
    for (grouping, ref), block in frame.groupby(["grouping", "ref"], sort=False):
        members = activations[block["mem"].to_numpy()]
        to_ref = similarity(activations[ref], members)
        among = similarity(members, members)
        iu = np.triu_indices(len(members), k=1)
        for metric in METRICS:
            for pairs, vals in (("reference", to_ref[metric].ravel()), ("within", among[metric][iu])):
                value = _finite_mean(vals)
                per_ref[(grouping, metric, pairs)].append(value)
                if np.isfinite(value):
                    n_pairs[(grouping, metric, pairs)] += int(np.isfinite(vals).sum())
    rows = []
    for key, values in per_ref.items():
        mean, sd, n = _mean_sd_n(values)
        rows.append((*key, mean, sd, n, n_pairs[key]))
    return pd.DataFrame(rows, columns=["grouping", "metric", "pairs", "mean", "sd", "n", "n_pairs"])


def group_matrices(groups: pd.DataFrame, reference, obs_ids, activations) -> dict[str, dict[str, np.ndarray]]:
    """Member-by-member (g, g) metric matrices of one reference's groups, for the figure.

    Members are in the order they appear in ``groups``; keys follow GROUPINGS order.
    """
    _require_columns(groups, ["reference", "grouping", "member"], "groups")
    ids, activations = _row_lookup(obs_ids, activations)
    mine = groups[groups["reference"] == reference]
    if mine.empty:
        raise KeyError(f"reference {reference!r} is not a reference in groups")
    out = {}
    for grouping in GROUPINGS:
        members = mine.loc[mine["grouping"] == grouping, "member"].to_numpy()
        if members.size:
            A = activations[_rows_of(ids, members, "groups.member")]
            out[grouping] = similarity(A, A)
    return out


# ------------------------------------------------------------------------ walls (4.4-4.5)


def _validate_probes(probes: pd.DataFrame) -> None:
    _require_columns(probes, ["obs_id", "stop", "heading", "side"], "probes")
    if not probes["obs_id"].is_unique:
        raise ValueError("probes has duplicate obs_id values")
    sides = probes["side"].unique()
    if len(sides) != 2:
        raise ValueError(f"probes must have exactly two sides, got {list(sides)}")
    per_stop = probes.groupby("stop")["side"].nunique()
    if (per_stop > 1).any():
        raise ValueError(f"probe stop(s) {per_stop[per_stop > 1].index.tolist()} lie on both sides")
    if probes.duplicated(["stop", "heading"]).any():
        raise ValueError("probes has more than one observation for some (stop, heading)")


def side_pairs(probes: pd.DataFrame) -> pd.DataFrame:
    """All unordered pairs of different probe positions at the same heading (paper 4.4).

    A position is a ``stop``; each pair appears once (stop_a < stop_b), so no self-pairs
    and no duplicates. Columns: obs_id_a, obs_id_b, heading, same_side (bool); sorted
    by heading, then the two stops.
    """
    _validate_probes(probes)
    base = probes[["obs_id", "stop", "heading", "side"]]
    merged = base.merge(base, on="heading", suffixes=("_a", "_b"))
    merged = merged[merged["stop_a"] < merged["stop_b"]]
    merged = merged.sort_values(["heading", "stop_a", "stop_b"], kind="stable")
    return pd.DataFrame(
        {
            "obs_id_a": merged["obs_id_a"].to_numpy(),
            "obs_id_b": merged["obs_id_b"].to_numpy(),
            "heading": merged["heading"].to_numpy(),
            "same_side": (merged["side_a"] == merged["side_b"]).to_numpy(dtype=bool),
        }
    )


def side_similarity(pairs: pd.DataFrame, obs_ids, activations) -> pd.DataFrame:
    """Every metric for every pair, long format: the pair's columns plus metric, value.

    Rows are grouped by metric (METRICS order), pairs in their input order within each.
    """
    _require_columns(pairs, ["obs_id_a", "obs_id_b", "heading", "same_side"], "pairs")
    ids, activations = _row_lookup(obs_ids, activations)
    rows_a = _rows_of(ids, pairs["obs_id_a"].to_numpy(), "pairs.obs_id_a")
    rows_b = _rows_of(ids, pairs["obs_id_b"].to_numpy(), "pairs.obs_id_b")
    used, inverse = np.unique(np.concatenate([rows_a, rows_b]), return_inverse=True)
    ia, ib = inverse[: len(rows_a)], inverse[len(rows_a) :]
    matrices = similarity(activations[used], activations[used]) if used.size else None
    base = pairs.reset_index(drop=True)
    frames = []
    for metric in METRICS:
        frame = base.copy()
        frame["metric"] = metric
        frame["value"] = matrices[metric][ia, ib] if matrices is not None else np.empty(0)
        frames.append(frame)
    return pd.concat(frames, ignore_index=True)


def cohens_d(same: np.ndarray, opposite: np.ndarray) -> float:
    """Pooled-SD Cohen's d of same minus opposite; NaN when undefined (pooled SD 0, n < 3)."""
    n1, n2 = same.size, opposite.size
    if n1 < 1 or n2 < 1 or n1 + n2 < 3:
        return np.nan
    ss = ((same - same.mean()) ** 2).sum() + ((opposite - opposite.mean()) ** 2).sum()
    pooled = np.sqrt(ss / (n1 + n2 - 2))
    return float((same.mean() - opposite.mean()) / pooled) if pooled > 0 else np.nan


def same_vs_opposite_tests(values: pd.DataFrame) -> pd.DataFrame:
    """Per metric, independent two-sample t-tests of same-side vs opposite-side values.

    Student (equal_var=True) and Welch (equal_var=False) via scipy.stats.ttest_ind on
    the NaN-dropped values, signed same minus opposite (paper: cosine t = 5.60, Euclidean
    t = -6.92), with their degrees of freedom and the 95 % t interval of the difference.
    With fewer than 2 values on either side, t and p are NaN. When a side
    has zero variance, t and p are scipy's (+-inf or NaN) without its precision warning;
    Cohen's d is then NaN, never +-inf. Each pair is treated as independent, as in the
    paper, which overstates significance when pairs share probes.
    """
    from scipy.stats import ttest_ind  # here: the Table 2 steps import this module, and scipy.stats costs them 0.4 s

    _require_columns(values, ["same_side", "metric", "value"], "values")
    present = list(pd.unique(values["metric"]))
    order = [m for m in METRICS if m in present] + [m for m in present if m not in METRICS]
    rows = []
    for metric in order:
        sub = values[values["metric"] == metric]
        v = sub["value"].to_numpy(dtype=np.float64)
        flag = sub["same_side"].to_numpy(dtype=bool)
        same, opposite = v[flag & np.isfinite(v)], v[~flag & np.isfinite(v)]
        row = {
            "metric": metric,
            "n_same": int(same.size),
            "n_opposite": int(opposite.size),
            "mean_same": float(same.mean()) if same.size else np.nan,
            "mean_opposite": float(opposite.mean()) if opposite.size else np.nan,
            "sd_same": float(same.std(ddof=1)) if same.size >= 2 else np.nan,
            "sd_opposite": float(opposite.std(ddof=1)) if opposite.size >= 2 else np.nan,
            **{
                f"{key}_{test}": np.nan
                for test in ("student", "welch")
                for key in ("t", "p", "df", "ci95_low", "ci95_high")
            },
        }
        if same.size >= 2 and opposite.size >= 2:
            degenerate = np.ptp(same) == 0 or np.ptp(opposite) == 0
            with warnings.catch_warnings():
                if degenerate:
                    warnings.simplefilter("ignore", RuntimeWarning)
                student = ttest_ind(same, opposite, equal_var=True)
                welch = ttest_ind(same, opposite, equal_var=False)
            for test, result in (("student", student), ("welch", welch)):
                interval = result.confidence_interval(0.95)
                row.update(
                    {
                        f"t_{test}": float(result.statistic),
                        f"p_{test}": float(result.pvalue),
                        f"df_{test}": float(result.df),
                        f"ci95_low_{test}": float(interval.low),
                        f"ci95_high_{test}": float(interval.high),
                    }
                )
        row["cohens_d"] = cohens_d(same, opposite)
        rows.append(row)
    columns = [
        "metric",
        "n_same",
        "n_opposite",
        "mean_same",
        "mean_opposite",
        "sd_same",
        "sd_opposite",
        *(f"{key}_{test}" for test in ("student", "welch") for key in ("t", "p", "df", "ci95_low", "ci95_high")),
        "cohens_d",
    ]
    return pd.DataFrame(rows, columns=columns)


def side_matrices(probes: pd.DataFrame, obs_ids, activations, heading) -> tuple[pd.DataFrame, dict[str, np.ndarray]]:
    """The probes at one heading, ordered by side then stop, and their metric matrices.

    Sides are ordered by first appearance in ``probes`` (the probe set's own order), so
    the matrix quadrants are same side (diagonal blocks) and opposite side (off-diagonal),
    as in the paper's 6x6 figures.
    """
    _validate_probes(probes)
    ids, activations = _row_lookup(obs_ids, activations)
    at = probes[probes["heading"] == heading]
    if at.empty:
        raise ValueError(f"no probes at heading {heading!r}; headings are {sorted(probes['heading'].unique())}")
    side_rank = {side: i for i, side in enumerate(pd.unique(probes["side"]))}
    ordered = (
        at.assign(_side_rank=at["side"].map(side_rank))
        .sort_values(["_side_rank", "stop"], kind="stable")
        .drop(columns="_side_rank")
        .reset_index(drop=True)
    )
    A = activations[_rows_of(ids, ordered["obs_id"].to_numpy(), "probes.obs_id")]
    return ordered, similarity(A, A)

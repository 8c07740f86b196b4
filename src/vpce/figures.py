"""Figures of the paper, drawn from the pipeline's own tables (matplotlib, Agg backend)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Circle, Patch, Polygon  # noqa: E402

from vpce.io import atomic_output  # noqa: E402
from vpce.world.arena import Arena  # noqa: E402


def draw_arena(ax, arena: Arena | None, wall_colour="0.35") -> None:
    """Perimeter, internal walls (to scale) and landmarks in their colours, on an existing
    axis; for a recording without an arena file (None), only the axes, scaled to the data."""
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    if arena is None:
        return
    vertices = arena.perimeter.vertices()
    ax.add_patch(Polygon(vertices, closed=True, facecolor=arena.floor.rgba[:3], alpha=0.25, edgecolor="none"))
    for wall in arena.all_walls():
        start, end = np.array(wall.start), np.array(wall.end)
        ax.plot(*np.column_stack([start, end]), color=wall_colour, linewidth=2.5 if wall in arena.walls else 1.5)
    for lm in arena.landmarks:
        ax.add_patch(Circle(lm.position, lm.radius, facecolor=lm.rgba[:3], edgecolor="black", linewidth=0.6))
    limit = arena.perimeter.circumradius * 1.05
    ax.set_xlim(-limit, limit)
    ax.set_ylim(-limit, limit)


def draw_outline(ax, arena: Arena | None, colour="0.35") -> None:
    """Perimeter and internal walls as lines over a rate map: grey, seen on the map and on the
    white outside it (nothing for a recording without an arena file)."""
    if arena is None:
        return
    ax.plot(*np.vstack([arena.perimeter.vertices(), arena.perimeter.vertices()[:1]]).T, color=colour, lw=0.8)
    for wall in arena.walls:
        ax.plot(*np.column_stack([wall.start, wall.end]), color=colour, lw=1.2)


def arena_figure(arena: Arena):
    fig, ax = plt.subplots(figsize=(5, 5))
    draw_arena(ax, arena)
    for wall in arena.walls:
        # Just past the wall's end, along it: walls that cross (the walled arena's diagonals)
        # share a midpoint but not an end, so their labels stay apart.
        start, end = np.array(wall.start), np.array(wall.end)
        direction = (end - start) / np.linalg.norm(end - start)
        dx, dy = np.round(direction, 6)
        ax.annotate(
            wall.name,
            end + 0.08 * direction,
            fontsize=7,
            ha="left" if dx > 0 else "right" if dx < 0 else "center",
            va="bottom" if dy > 0 else "top" if dy < 0 else "center",
            color="0.2",
        )
    ax.set_title(f"arena: {arena.name}")
    return fig


def save_figure(fig, path: str | Path, dpi: int = 120) -> None:
    """Write a PNG atomically, without a timestamp, so reruns give identical bytes."""
    with atomic_output(path) as temporary:
        fig.savefig(temporary, format="png", dpi=dpi, bbox_inches="tight", metadata={"Software": None})
    plt.close(fig)


QUALITY_METRICS = {
    "silhouette": "silhouette (higher is better)",
    "davies_bouldin": "Davies-Bouldin (lower is better)",
    "calinski_harabasz": "Calinski-Harabasz (higher is better)",
}


def clustering_quality_figure(table):
    """Table 1 as lines: each metric against k, one line per method, one row per arena."""
    arenas = list(dict.fromkeys(table["arena"]))
    fig, axes = plt.subplots(len(arenas), 3, figsize=(12, 3.2 * len(arenas)), squeeze=False)
    for row, arena in enumerate(arenas):
        subset = table[table["arena"] == arena]
        for col, (metric, label) in enumerate(QUALITY_METRICS.items()):
            ax = axes[row, col]
            for method, group in subset.groupby("method"):
                ax.plot(group["k"], group[metric], marker="o", label=method)
            ax.set_xscale("log")
            ax.set_xlabel("k (place cells)")
            ax.set_title(f"{arena}: {label}", fontsize=9)
            ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


CLUSTERING_PANELS = {
    "silhouette": "silhouette (Table 1, higher is better)",
    "close_same_minus_distant_different": "cosine, Close-Same minus Distant-Different",
    "median_spatial_information": "median spatial information (bits)",
    "fraction_place_cells": "share of place cells",
    "median_error_m_per_image": "median decoding error, per image (m)",
    "median_error_m_held_out_walk": "median decoding error, held-out walk (m)",
}


def clusterings_figure(table):
    """The clusterings side by side: a bar per arena and method in each clustering's group,
    a panel per measure (those the table has), a row per k; on the decoding panels the
    random-centroid control of the same k is a black tick on each bar."""
    panels = {column: label for column, label in CLUSTERING_PANELS.items() if column in table.columns}
    ks = sorted(set(table["k"]))
    clusterings = list(dict.fromkeys(table["clustering"]))
    sources = list(dict.fromkeys(zip(table["arena"], table["method"], strict=True)))
    width = 0.8 / len(sources)
    fig, axes = plt.subplots(len(ks), len(panels), figsize=(3.4 * len(panels), 3.0 * len(ks)), squeeze=False)
    for row, k in enumerate(ks):
        at_k = table[table["k"] == k]
        for col, (column, label) in enumerate(panels.items()):
            ax = axes[row, col]
            for offset, (arena, method) in enumerate(sources):
                rows = at_k[(at_k["arena"] == arena) & (at_k["method"] == method)].set_index("clustering")
                rows = rows.reindex(clusterings)
                x = np.arange(len(clusterings)) + (offset - (len(sources) - 1) / 2) * width
                ax.bar(x, rows[column].to_numpy(dtype=float), width=width, label=f"{arena}, {method}")
                control = column.replace("median_error_m", "random_centroids_median_error_m")
                if control != column and control in rows.columns:
                    ax.scatter(x, rows[control].to_numpy(dtype=float), marker="_", color="black", s=80, zorder=3)
            ax.set_xticks(np.arange(len(clusterings)), clusterings, fontsize=8)
            ax.set_title(f"k = {k}: {label}", fontsize=8)
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    return fig


ROBUSTNESS_MEASURES = {
    "pv_correlation": "PV correlation with unperturbed",
    "same_best_cell": "share keeping its most active cell",
    "median_error_m": "median decoding error (m)",
}


def robustness_figure(table):
    """Each measure (columns) against strength, a row of panels per perturbation, a line per
    arena and method; on the error panels the chance level is dashed, and an open marker is a
    strength at which the code no longer localises better than chance."""
    perturbations = list(dict.fromkeys(table["perturbation"]))
    sources = list(dict.fromkeys(zip(table["arena"], table["method"], strict=True)))
    colours = dict(zip(sources, plt.rcParams["axes.prop_cycle"].by_key()["color"], strict=False))
    fig, axes = plt.subplots(
        len(perturbations), len(ROBUSTNESS_MEASURES), figsize=(10, 2.2 * len(perturbations)), squeeze=False
    )
    for row, perturbation in enumerate(perturbations):
        for col, (measure, label) in enumerate(ROBUSTNESS_MEASURES.items()):
            ax = axes[row, col]
            for source in sources:
                rows = table[
                    (table["perturbation"] == perturbation)
                    & (table["arena"] == source[0])
                    & (table["method"] == source[1])
                ].sort_values("strength")
                colour = colours[source]
                ax.plot(
                    rows["strength"], rows[measure], marker="o", markersize=3, color=colour, label=", ".join(source)
                )
                if measure == "median_error_m":
                    ax.plot(
                        rows["strength"], rows["chance_median_error_m"], linestyle="--", color=colour, linewidth=0.8
                    )
                    lost = rows[~rows["better_than_chance"].astype(bool)]
                    ax.scatter(lost["strength"], lost[measure], facecolors="white", edgecolors=colour, zorder=3, s=25)
            ax.set_title(f"{perturbation}: {label}", fontsize=8)
            ax.set_xlabel("strength", fontsize=7)
            ax.tick_params(labelsize=7)
    axes[0, 0].legend(fontsize=6)
    fig.tight_layout()
    return fig


def scale_figure(sizes, needed, relations):
    """Per method (rows): the place cells' median decoding error as a share of the arena's
    width against k, a line per size, the error fractions dotted; and the k needed against
    the free area (log-log), a colour per fraction, filled for the place cells and open for
    random centroids, with each seed's fitted power law (`relations` may hold several seeds)."""
    methods = list(dict.fromkeys(sizes["method"]))
    fractions = list(dict.fromkeys(needed["error_fraction"]))
    colours = dict(zip(fractions, plt.cm.viridis(np.linspace(0.15, 0.85, len(fractions))), strict=True))
    fig, axes = plt.subplots(len(methods), 2, figsize=(10, 3.6 * len(methods)), squeeze=False)
    for row, method in enumerate(methods):
        left, right = axes[row]
        of_method = sizes[sizes["method"] == method]
        for arena, rows in of_method.groupby("arena", sort=False):
            rows = rows.sort_values("k")
            label = f"{arena} ({rows['free_area_m2'].iloc[0]:.0f} m2)"
            left.plot(rows["k"], rows["place_cells_error_share"], marker="o", markersize=3, label=label)
        for fraction in fractions:
            left.axhline(fraction, linestyle=":", color=colours[fraction], linewidth=1.2)
            left.annotate(f"{fraction:g}", (1, fraction), xycoords=("axes fraction", "data"), fontsize=7)
        left.set_xscale("log")
        grid = sorted(set(of_method["k"]))
        if len(grid) <= 8:  # the grid itself, where its labels fit
            left.set_xticks(grid, [f"{k:g}" for k in grid])
            left.minorticks_off()
        left.set_xlabel("k (cells)")
        left.set_ylabel("median error / arena width")
        left.set_title(f"{method}: decoding error against k", fontsize=9)
        left.legend(fontsize=7)
        plotted = 0
        for fraction in fractions:
            for decoder, face in (("place_cells", colours[fraction]), ("random_centroids", "white")):
                points = needed[
                    (needed["method"] == method)
                    & (needed["error_fraction"] == fraction)
                    & (needed["decoder"] == decoder)
                    & (needed["censoring"] == "none")
                ]
                right.scatter(
                    points["free_area_m2"], points["k_needed"], facecolors=face, edgecolors=colours[fraction], s=25
                )
                plotted += len(points)
            fits = relations[
                (relations["method"] == method)
                & (relations["error_fraction"] == fraction)
                & (relations["decoder"] == "place_cells")
            ].dropna(subset=["exponent"])
            area = np.geomspace(needed["free_area_m2"].min(), needed["free_area_m2"].max(), 20)
            for index, fit in enumerate(fits.itertuples()):
                right.plot(
                    area,
                    fit.coefficient * area**fit.exponent,
                    color=colours[fraction],
                    linewidth=1,
                    label=f"error <= {fraction:g} width" if index == 0 else None,
                )
        if plotted:
            right.set_xscale("log")
            right.set_yscale("log")
        else:
            right.text(0.5, 0.5, "no size's k needed lies within the k grid", ha="center", transform=right.transAxes)
        right.set_xlabel("free area (m2)")
        right.set_ylabel("k needed")
        right.set_title(f"{method}: k needed (filled: place cells, open: random centroids)", fontsize=9)
        if right.get_legend_handles_labels()[0]:
            right.legend(fontsize=7)
    fig.tight_layout()
    return fig


VERDICT_COLOURS = {
    "holds": "#4daf4a",
    "mixed": "#ffbf00",
    "fails": "#e41a1c",
    "untestable": "#d9d9d9",
    "missing": "#ffffff",
}


def sensitivity_figure(verdicts, settings: list[str]):
    """Each claim and scope (rows) in each setting (columns, the default first): green where
    it holds, amber where it holds in some seeds, red where it fails, grey where untestable,
    white where the setting's run does not make it."""
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    names = list(VERDICT_COLOURS)
    verdicts = verdicts.assign(scope=verdicts["scope"].fillna(""))
    rows = list(dict.fromkeys(zip(verdicts["claim"], verdicts["scope"], strict=True)))
    index = {row: i for i, row in enumerate(rows)}
    grid = np.full((len(rows), len(settings)), names.index("missing"))
    for record in verdicts.itertuples():
        grid[index[(record.claim, record.scope)], settings.index(record.setting)] = names.index(record.verdict)
    fig, ax = plt.subplots(figsize=(5.5 + 0.45 * len(settings), 1.5 + 0.22 * len(rows)))
    ax.imshow(grid, cmap=ListedColormap(list(VERDICT_COLOURS.values())), vmin=0, vmax=len(names) - 1, aspect="auto")
    ax.set_xticks(range(len(settings)), settings, rotation=45, ha="right", fontsize=7)
    ax.set_yticks(range(len(rows)), [f"{claim} ({scope})" for claim, scope in rows], fontsize=6)
    ax.legend(
        handles=[Patch(color=colour, label=name) for name, colour in VERDICT_COLOURS.items()],
        fontsize=7,
        loc="upper left",
        bbox_to_anchor=(1.01, 1),
    )
    ax.set_title("Claims in each setting", fontsize=9)
    fig.tight_layout()
    return fig


METRIC_LABELS = {"cosine": "cosine similarity", "pearson": "Pearson correlation", "euclidean": "Euclidean distance"}
SIDE_COLOURS = ("tab:blue", "tab:orange")


def _pose_arrows(ax, x, y, theta, colour, length=0.25, **kwargs):
    ax.quiver(
        x,
        y,
        np.cos(theta),
        np.sin(theta),
        color=colour,
        angles="xy",
        scale_units="xy",
        scale=1 / length,
        width=0.006,
        **kwargs,
    )


def _matrix_panel(ax, matrix, metric, labels):
    cmap = "viridis_r" if metric == "euclidean" else "viridis"
    image = ax.imshow(matrix, cmap=cmap)
    ax.set_xticks(range(len(labels)), labels, fontsize=6, rotation=90)
    ax.set_yticks(range(len(labels)), labels, fontsize=6)
    for (i, j), value in np.ndenumerate(matrix):
        ax.text(j, i, f"{value:.2f}", ha="center", va="center", fontsize=5, color="white")
    ax.set_title(METRIC_LABELS[metric], fontsize=8)
    plt.colorbar(image, ax=ax, fraction=0.046)


def grouping_figure(arena: Arena, reference_pose, group_poses: dict, matrices: dict, title: str):
    """Paper grouping figure: per group, positions and headings on the arena and its matrices."""
    fig, axes = plt.subplots(len(group_poses), 4, figsize=(14, 3.4 * len(group_poses)), squeeze=False)
    for row, (grouping, poses) in enumerate(group_poses.items()):
        ax = axes[row, 0]
        draw_arena(ax, arena)
        _pose_arrows(ax, [reference_pose["x"]], [reference_pose["y"]], [reference_pose["theta"]], "black")
        _pose_arrows(ax, poses["x"], poses["y"], poses["theta"], "crimson")
        ax.set_title(f"{grouping} (reference black, members red)", fontsize=8)
        labels = [str(o) for o in poses["obs_id"]]
        for col, metric in enumerate(METRIC_LABELS, start=1):
            _matrix_panel(axes[row, col], matrices[grouping][metric], metric, labels)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def probe_positions_figure(panels: list[tuple[str, Arena, dict]]):
    """Probe positions on each arena they are rendered in, coloured by side of the wall: the
    paper's set filled, the inference set (the one the wall claims rest on) hollow."""
    fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 4.4), squeeze=False)
    for ax, (title, arena, probe_sets) in zip(axes[0], panels, strict=True):
        draw_arena(ax, arena)
        for filled, (probe_set, probes) in zip((True, False), probe_sets.items(), strict=True):
            for colour, (side, group) in zip(SIDE_COLOURS, probes.groupby("side", sort=True), strict=False):
                positions = group.drop_duplicates("stop")
                style = {"color": colour, "s": 30} if filled else {"facecolors": "none", "edgecolors": colour, "s": 22}
                marker = "o" if filled else "s"
                label = f"{side}, {probe_set}"
                ax.scatter(positions["x"], positions["y"], marker=marker, label=label, zorder=3, **style)
        ax.set_title(title, fontsize=9)
        ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def side_matrices_figure(rows: list[tuple[str, Arena, object, dict]]):
    """Paper wall figures: per row, the probe poses at one heading and their 6x6 matrices."""
    fig, axes = plt.subplots(len(rows), 4, figsize=(15, 3.6 * len(rows)), squeeze=False)
    for row, (title, arena, poses, matrices) in enumerate(rows):
        ax = axes[row, 0]
        draw_arena(ax, arena)
        for colour, (side, group) in zip(SIDE_COLOURS, poses.groupby("side", sort=True), strict=False):
            _pose_arrows(ax, group["x"], group["y"], group["theta"], colour, label=side)
        ax.set_title(title, fontsize=8)
        ax.legend(fontsize=6)
        labels = [f"{s[0]}{i}" for s, i in zip(poses["side"], poses["stop"], strict=True)]
        for col, metric in enumerate(METRIC_LABELS, start=1):
            _matrix_panel(axes[row, col], matrices[metric], metric, labels)
    fig.tight_layout()
    return fig


def side_boxplots_figure(values, metrics=("cosine", "euclidean")):
    """Same- vs opposite-side similarity per experiment (paper box plots)."""
    import seaborn as sns

    experiments = list(dict.fromkeys(values["experiment"]))
    fig, axes = plt.subplots(
        len(metrics), len(experiments), figsize=(3.6 * len(experiments), 3.4 * len(metrics)), squeeze=False
    )
    for col, experiment in enumerate(experiments):
        for row, metric in enumerate(metrics):
            ax = axes[row, col]
            subset = values[(values["experiment"] == experiment) & (values["metric"] == metric)].copy()
            subset["side"] = np.where(subset["same_side"], "same side", "opposite side")
            sns.boxplot(
                data=subset,
                x="side",
                y="value",
                order=["same side", "opposite side"],
                ax=ax,
                hue="side",
                palette=dict(zip(["same side", "opposite side"], SIDE_COLOURS, strict=False)),
                legend=False,
            )
            ax.set_title(f"{experiment}", fontsize=9)
            ax.set_xlabel("")
            ax.set_ylabel(METRIC_LABELS[metric])
    fig.tight_layout()
    return fig


def arena_view_figure(name: str, arena: Arena | None, stops, stop_images: list, stop_poses, stop_pose) -> plt.Figure:
    """Paper Fig. environments: the arena from above with the exploration path, and the
    camera images captured at one stop (`stop_poses`: their heading and theta; 8, at
    headings 0..7, in a simulated walk)."""
    fig = plt.figure(figsize=(14, 4.6))
    grid = fig.add_gridspec(2, 6, width_ratios=[2.2, 1, 1, 1, 1, 0.01])
    ax = fig.add_subplot(grid[:, 0])
    draw_arena(ax, arena)
    ax.plot(stops[:, 0], stops[:, 1], color="0.3", linewidth=0.5, alpha=0.6)
    ax.scatter([stop_pose[0]], [stop_pose[1]], color="crimson", s=40, zorder=4, label="stop shown")
    ax.legend(fontsize=7, loc="lower right")
    ax.set_title(f"{name}: exploration path ({len(stops)} stops)", fontsize=9)
    for slot, (image, heading, theta) in enumerate(
        zip(stop_images[:8], stop_poses["heading"], stop_poses["theta"], strict=False)
    ):
        image_ax = fig.add_subplot(grid[slot // 4, 1 + slot % 4])
        image_ax.imshow(image)
        image_ax.set_title(f"heading {heading} (theta {theta:.2f})", fontsize=7)
        image_ax.axis("off")
    fig.tight_layout()
    return fig


def coverage_figure(panels) -> plt.Figure:
    """Per explored arena: the robot's free space (reached within one step: green, never
    reached: red), and the stops the exploration visited."""
    fig, axes = plt.subplots(1, len(panels), figsize=(5 * len(panels), 5), squeeze=False)
    for ax, (name, arena, space, reached_mask, stops, summary) in zip(axes[0], panels, strict=True):
        draw_arena(ax, arena)
        stop_line = f"{summary['n_stops']} stops ({summary['distinct_pose_share']:.0%} distinct)"
        if "infeasible_iterations" in summary:
            stop_line += f", {summary['infeasible_iterations']} refused moves"
        if space is not None:
            image = np.ones((*space.free.shape, 4))
            image[..., 3] = 0.0
            image[space.free & reached_mask] = (0.55, 0.85, 0.55, 0.9)
            image[space.free & ~reached_mask] = (0.95, 0.45, 0.4, 0.9)
            half = space.resolution / 2
            extent = (space.xs[0] - half, space.xs[-1] + half, space.ys[0] - half, space.ys[-1] + half)
            ax.imshow(image, origin="lower", extent=extent, interpolation="nearest", zorder=1)
            heading = f"{name}: {summary['reached_share']:.0%} of {summary['free_area_m2']:.1f} m2 reached"
        else:
            heading = f"{name}: recorded, no arena file (free space unknown)"
        ax.scatter(stops[:, 0], stops[:, 1], s=2, color="0.2", zorder=3)
        ax.set_title(f"{heading}\n{stop_line}", fontsize=9)
    legend = [
        Patch(color=(0.55, 0.85, 0.55), label="free space within one step of a stop"),
        Patch(color=(0.95, 0.45, 0.4), label="free space never reached"),
        Line2D([], [], marker="o", markersize=3, linestyle="", color="0.2", label="stops"),
    ]
    fig.legend(handles=legend, loc="lower center", ncol=3, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    return fig


def activation_example_figure(arena: Arena, pose, image, activation, title: str) -> plt.Figure:
    """Paper Fig. activation example: the pose on the arena, the camera image and every cell's activation."""
    fig = plt.figure(figsize=(14, 4.2))
    grid = fig.add_gridspec(1, 3, width_ratios=[1.2, 1, 3])
    ax = fig.add_subplot(grid[0])
    draw_arena(ax, arena)
    _pose_arrows(ax, [pose["x"]], [pose["y"]], [pose["theta"]], "crimson", length=0.4)
    ax.set_title(
        f"obs {int(pose['obs_id'])}: x={pose['x']:.2f}, y={pose['y']:.2f}, theta={pose['theta']:.2f}", fontsize=8
    )
    image_ax = fig.add_subplot(grid[1])
    image_ax.imshow(image)
    image_ax.axis("off")
    image_ax.set_title("camera image", fontsize=8)
    bars = fig.add_subplot(grid[2])
    bars.bar(np.arange(len(activation)), activation, width=1.0, color="tab:blue")
    bars.set_xlabel("place cell")
    bars.set_ylabel("activation (min-max normalised)")
    bars.set_title(title, fontsize=9)
    fig.tight_layout()
    return fig


def pipeline_figure(sample_images, projected, labels, projected_centres, query_image, query_point, activation, title):
    """Paper Fig. pipeline from real outputs: (a) formation images, features (PCA) clustered into
    place cells; (b) a new image, its place in feature space and its activation pattern."""
    fig = plt.figure(figsize=(15, 7))
    grid = fig.add_gridspec(2, 6)
    for i, image in enumerate(sample_images[:4]):
        ax = fig.add_subplot(grid[0, i])
        ax.imshow(image)
        ax.axis("off")
        ax.set_title("(a) formation image" if i == 0 else "", fontsize=8, loc="left")
    scatter = fig.add_subplot(grid[0, 4:])
    scatter.scatter(projected[:, 0], projected[:, 1], c=labels, cmap="tab20", s=4, alpha=0.6)
    scatter.scatter(
        projected_centres[:, 0],
        projected_centres[:, 1],
        marker="x",
        color="black",
        s=25,
        label="centroids (place cells)",
    )
    scatter.set_title("features (first two principal components), k-means clusters", fontsize=8)
    scatter.set_xlabel("principal component 1", fontsize=7)
    scatter.set_ylabel("principal component 2", fontsize=7)
    scatter.legend(fontsize=7)
    query = fig.add_subplot(grid[1, 0:2])
    query.imshow(query_image)
    query.axis("off")
    query.set_title("(b) new image", fontsize=8, loc="left")
    space = fig.add_subplot(grid[1, 2:4])
    space.scatter(projected_centres[:, 0], projected_centres[:, 1], c=activation, cmap="viridis", s=30, marker="x")
    space.scatter([query_point[0]], [query_point[1]], color="crimson", s=60, marker="*", label="new image")
    space.set_xlabel("principal component 1", fontsize=7)
    space.set_ylabel("principal component 2", fontsize=7)
    space.legend(fontsize=7)
    space.set_title("centroids coloured by activation", fontsize=8)
    bars = fig.add_subplot(grid[1, 4:])
    bars.bar(np.arange(len(activation)), activation, width=1.0)
    bars.set_xlabel("place cell")
    bars.set_ylabel("activation")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def place_field_gallery(arena: Arena, maps, spec, cells, title: str, per_group: int = 4):
    """Rate maps of the best, median and worst cells by spatial information."""
    ranked = cells.sort_values("spatial_information", ascending=False, na_position="last")["cell"].to_numpy()
    middle = len(ranked) // 2
    groups = {
        "highest SI": ranked[:per_group],
        "median SI": ranked[max(0, middle - per_group // 2) : middle - per_group // 2 + per_group],
        "lowest SI": ranked[-per_group:],
    }
    fig, axes = plt.subplots(3, per_group, figsize=(3.0 * per_group, 9), squeeze=False)
    extent = [-spec.extent_m, spec.extent_m, -spec.extent_m, spec.extent_m]
    stats = cells.set_index("cell")
    for row, (label, chosen) in enumerate(groups.items()):
        for col in range(per_group):
            ax = axes[row, col]
            ax.axis("off")
            if col >= len(chosen):
                continue
            cell = int(chosen[col])
            image = ax.imshow(maps[cell], origin="lower", extent=extent, cmap="viridis")
            fig.colorbar(image, ax=ax, shrink=0.7, label="mean activation")
            draw_outline(ax, arena)
            ax.set_title(
                f"{label}: cell {cell}\nSI {stats.loc[cell, 'spatial_information']:.3f} bits, "
                f"{int(stats.loc[cell, 'n_fields'])} field(s)",
                fontsize=7,
            )
    fig.suptitle(f"{title}\n{_rate_map_note(spec)}", fontsize=10)
    fig.tight_layout()
    return fig


def _rate_map_note(spec) -> str:
    """What a rate-map panel shows: its axes are hidden for room."""
    grid = f"rate maps on {spec.bin_size_m:g} m bins, the grid spans +-{spec.extent_m:g} m"
    return f"{grid}; white: bins the walk took no image in"


def ideal_comparison_figure(arena: Arena, panels: list[tuple[str, np.ndarray]], spec, title: str):
    """Rate maps side by side on the same grid: an ideal place cell and a VPCE cell."""
    fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 4.4), squeeze=False)
    extent = [-spec.extent_m, spec.extent_m, -spec.extent_m, spec.extent_m]
    for ax, (label, rate_map) in zip(axes[0], panels, strict=True):
        image = ax.imshow(rate_map, origin="lower", extent=extent, cmap="viridis")
        draw_outline(ax, arena)
        ax.set_title(label, fontsize=8)
        ax.axis("off")
        fig.colorbar(image, ax=ax, shrink=0.7, label="mean activation")
    fig.suptitle(f"{title}\n{_rate_map_note(spec)}", fontsize=10)
    fig.tight_layout()
    return fig


PLACE_FIELD_COLUMNS = {
    "spatial_information": "spatial information (bits)",
    "sparsity": "sparsity",
    "coherence": "coherence",
    "n_fields": "place fields per cell",
    "heading_selectivity": "heading selectivity",
}


def place_field_statistics_figure(per_cell):
    """Distributions over cells of the place-field statistics, by k and method, per arena."""
    import seaborn as sns

    arenas = list(dict.fromkeys(per_cell["arena"]))
    fig, axes = plt.subplots(
        len(arenas),
        len(PLACE_FIELD_COLUMNS),
        figsize=(3.6 * len(PLACE_FIELD_COLUMNS), 3.2 * len(arenas)),
        squeeze=False,
    )
    for row, arena in enumerate(arenas):
        subset = per_cell[per_cell["arena"] == arena]
        for col, (column, label) in enumerate(PLACE_FIELD_COLUMNS.items()):
            ax = axes[row, col]
            sns.boxplot(data=subset, x="k", y=column, hue="method", ax=ax, fliersize=1)
            ax.set_title(f"{arena}: {label}", fontsize=8)
            ax.set_ylabel(label, fontsize=8)
            ax.legend(fontsize=6)
    fig.tight_layout()
    return fig


def decoding_figure(decoding):
    """Median position error against k, per arena and method, for every split (line style)
    and decoder (colour), the raw features as horizontal lines."""
    arenas = list(dict.fromkeys(decoding["arena"]))
    methods = list(dict.fromkeys(decoding["method"]))
    styles = {"per_image": "-", "held_out_walk": "--", "stop_blocks": ":"}
    markers = {"per_image": "o", "held_out_walk": "s", "stop_blocks": "^"}  # told apart in the legend too
    decoders = [d for d in dict.fromkeys(decoding["decoder"]) if d != "raw_features"]
    colours = dict(zip(decoders, plt.rcParams["axes.prop_cycle"].by_key()["color"], strict=False))
    fig, axes = plt.subplots(len(arenas), len(methods), figsize=(5.5 * len(methods), 3.8 * len(arenas)), squeeze=False)
    for row, arena in enumerate(arenas):
        for col, method in enumerate(methods):
            ax = axes[row, col]
            subset = decoding[(decoding["arena"] == arena) & (decoding["method"] == method)]
            for (split, decoder), group in subset[subset["decoder"] != "raw_features"].groupby(["split", "decoder"]):
                group = group.sort_values("k")
                ax.plot(
                    group["k"],
                    group["median_error_m"],
                    marker=markers.get(split, "o"),
                    markersize=3,
                    linestyle=styles.get(split, "-"),
                    color=colours[decoder],
                    label=f"{decoder}, {split}",
                )
            for _, raw in subset[subset["decoder"] == "raw_features"].iterrows():
                ax.axhline(
                    raw["median_error_m"],
                    color="black",
                    linestyle=styles.get(raw["split"], "-"),
                    linewidth=1,
                    label=f"raw_features, {raw['split']}",
                )
            ax.set_xscale("log")
            ax.set_xlabel("k (place cells)")
            ax.set_ylabel("median position error (m)")
            ax.set_title(f"{arena}, {method}", fontsize=9)
            ax.legend(fontsize=6, ncol=2, handlelength=3.5)
    fig.tight_layout()
    return fig

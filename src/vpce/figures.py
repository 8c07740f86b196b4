"""Figures of the paper, drawn from the pipeline's own tables (matplotlib, Agg backend)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Circle, Polygon  # noqa: E402

from vpce.arena import Arena  # noqa: E402
from vpce.io import atomic_output  # noqa: E402


def draw_arena(ax, arena: Arena, wall_colour="0.35") -> None:
    """Perimeter, internal walls (to scale) and landmarks in their colours, on an existing axis."""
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
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def arena_figure(arena: Arena):
    fig, ax = plt.subplots(figsize=(5, 5))
    draw_arena(ax, arena)
    for wall in arena.walls:
        label_at = 0.75 * np.array(wall.start) + 0.25 * np.array(wall.end)
        ax.annotate(wall.name, label_at, fontsize=7, ha="center", va="bottom", color="0.2")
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

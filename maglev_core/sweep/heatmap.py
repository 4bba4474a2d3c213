"""Heatmap PNG of a 2-D sweep: one simulated metric in colour, simulated failures marked, and
the linear stability boundary (margin = 0 from :mod:`.stability`) drawn over it."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from ..atomic import atomic_write


def _edges(x: np.ndarray) -> np.ndarray:
    if x.size == 1:
        return np.array([x[0] - 0.5, x[0] + 0.5])
    mid = 0.5 * (x[1:] + x[:-1])
    return np.concatenate([[2 * x[0] - mid[0]], mid, [2 * x[-1] - mid[-1]]])


def draw(path: Path, names: Sequence[str], labels: Sequence[str], x: np.ndarray, y: np.ndarray,
         value: np.ndarray, value_label: str, stable: np.ndarray, touchdown: np.ndarray,
         linear_margin: np.ndarray | None, title: str, current: tuple[float, float] | None = None) -> None:
    """``value``, ``stable``, ``touchdown`` and ``linear_margin`` are (len(x), len(y)) arrays."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.2, 6.2), dpi=110)
    # colour where the simulation is stable (a touchdown's figures would swamp the scale); grey elsewhere
    ok = np.isfinite(value) & (stable > 0.5) if value_label != "stable" else np.isfinite(value)
    shown = np.where(ok, value, np.nan)
    ax.set_facecolor("0.75")
    if np.any(np.isfinite(shown)):
        mesh = ax.pcolormesh(_edges(x), _edges(y), shown.T, shading="flat", cmap="viridis")
        fig.colorbar(mesh, ax=ax, label=value_label + (" (stable points)" if value_label != "stable" else ""))
    xx, yy = np.meshgrid(x, y, indexing="ij")
    bad = (stable < 0.5) & np.isfinite(stable)
    td = (touchdown > 0.5) & np.isfinite(touchdown)
    if np.any(bad & ~td):
        ax.scatter(xx[bad & ~td], yy[bad & ~td], marker="x", s=14, c="white", lw=0.8,
                   label="simulated: not stable")
    if np.any(td):
        ax.scatter(xx[td], yy[td], marker="s", s=10, facecolors="none", edgecolors="red", lw=0.8,
                   label="simulated: touchdown")
    note = ""
    if linear_margin is not None and x.size > 1 and y.size > 1:
        m = np.where(np.isfinite(linear_margin), linear_margin, 1.0)
        if np.nanmin(m) < 0 < np.nanmax(m):
            ax.contour(xx, yy, m, levels=[0.0], colors="orange", linewidths=2.0)
        else:
            note = " — linear: all stable" if np.nanmax(m) < 0 else " — linear: all unstable"
    if current is not None:
        ax.plot(*current, marker="*", ms=14, mec="black", mfc="gold", ls="none", label="preset value")
    ax.set_xlabel(labels[0])
    ax.set_ylabel(labels[1])
    ax.set_title(title + note, fontsize=10)
    handles, names_ = ax.get_legend_handles_labels()
    if linear_margin is not None:
        from matplotlib.lines import Line2D

        handles.append(Line2D([], [], color="orange", lw=2))
        names_.append("linear stability boundary (max |z| = 1)")
    if handles:
        ax.legend(handles, names_, loc="upper center", bbox_to_anchor=(0.5, -0.11), ncol=2, fontsize=7,
                  frameon=False)
    fig.tight_layout()
    try:
        with atomic_write(path, "wb") as fh:
            fig.savefig(fh, format="png")
    finally:
        plt.close(fig)

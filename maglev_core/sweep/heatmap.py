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


#: the live map's picture (the dashboard's "parameter map" tab): 4.2 × 3.9 in at 100 dpi is
#: 420 × 390 px, about the panel's width at 1280×720 (viser scales an image down, never up),
#: its text 9 pt = 12.5 px there
LIVE_INCHES = (4.2, 3.9)
LIVE_DPI = 100
LIVE_FONT_PT = 9.0
#: the point classes drawn apart from the colour scale (RGB 0…255): not in it, beside it
UNSTABLE_RGB, TOUCHDOWN_RGB, GREW_RGB = (224, 49, 49), (33, 37, 41), (247, 103, 7)


def live_image(res, x_label: str, y_label: str, metric_label: str) -> tuple[np.ndarray, tuple]:
    """The live map (:class:`~maglev_core.sweep.live_map.MapResult`) as an RGB array: the metric
    of the stable points in viridis over :meth:`~.live_map.MapResult.colour_range` (a colour bar
    with the values, an arrow where points lie above it), the other points in their own colours
    (red: linearly unstable, black: touched down, orange: grew or clipped) and not in the scale,
    the best point framed in white, the axes with their ticks. Returns the picture and where its
    grid is: (column of xs[0], column of xs[-1], row of ys[0], row of ys[-1]) in pixels (the
    dashboard paints the current point's ring there)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch, Rectangle

    ok = res.ok
    rng = res.colour_range()
    fs = LIVE_FONT_PT
    fig = plt.figure(figsize=LIVE_INCHES, dpi=LIVE_DPI)
    try:
        ax = fig.add_axes((0.17, 0.27, 0.56, 0.66))     # fixed (tight_layout is slow): room for the labels
        cax = fig.add_axes((0.76, 0.27, 0.03, 0.66))
        xe, ye = _edges(res.xs), _edges(res.ys)
        if rng is not None:
            mesh = ax.pcolormesh(xe, ye, np.where(ok, res.value, np.nan), shading="flat", cmap="viridis",
                                 vmin=rng[0], vmax=rng[1])
            above = bool(np.any(res.value[ok] > rng[1]))
            bar = fig.colorbar(mesh, cax=cax, extend="max" if above else "neither")
            bar.ax.tick_params(labelsize=fs)
            bar.set_label(metric_label, fontsize=fs)
        else:
            cax.set_axis_off()
        cls = np.full(res.shape, np.nan)
        cls[~ok] = 0.0
        cls[res.touchdown] = 1.0
        cls[~res.linear_stable] = 2.0
        rgb = [tuple(c / 255 for c in col) for col in (GREW_RGB, TOUCHDOWN_RGB, UNSTABLE_RGB)]
        ax.pcolormesh(xe, ye, cls, shading="flat", cmap=ListedColormap(rgb), vmin=-0.5, vmax=2.5)
        best = res.best()
        if best is not None:
            i, j = best
            ax.add_patch(Rectangle((xe[i], ye[j]), xe[i + 1] - xe[i], ye[j + 1] - ye[j], fill=False,
                                   edgecolor="white", lw=2.0))
        ax.set_xlim(xe[0], xe[-1])
        ax.set_ylim(ye[0], ye[-1])
        ax.set_xlabel(x_label, fontsize=fs)
        ax.set_ylabel(y_label, fontsize=fs)
        ax.tick_params(labelsize=fs)
        handles = [Patch(color=c) for c in rgb] + [Patch(facecolor="none", edgecolor="0.3")]
        names = ["grew / clipped", "touched down", "linear: unstable", "white frame: best"]
        ax.legend(handles, names, loc="upper center", bbox_to_anchor=(0.62, -0.17), ncol=2, fontsize=fs,
                  frameon=False, handlelength=1.2, columnspacing=1.0)
        fig.canvas.draw()
        img = np.asarray(fig.canvas.buffer_rgba())[:, :, :3].copy()
        h = img.shape[0]
        (c0, r0), (c1, r1) = ax.transData.transform([(res.xs[0], res.ys[0]), (res.xs[-1], res.ys[-1])])
        return img, (float(c0), float(c1), float(h - r0), float(h - r1))
    finally:
        plt.close(fig)

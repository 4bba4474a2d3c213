"""Saving matplotlib figures for ``maglev analyze --plots DIR`` (Agg backend), for both machines."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ..params import ParamError  # noqa: E402


def save(fig, path: Path) -> str:
    """Write ``fig`` to ``path`` (a one-line ParamError if it cannot be written) and close it."""
    try:
        fig.savefig(path, dpi=120)
    except OSError as exc:
        raise ParamError(f"--plots: cannot write {path}: {exc.strerror}") from None
    finally:
        plt.close(fig)
    return str(path)

"""Saving matplotlib figures for ``maglev analyze --plots DIR`` (Agg backend), for both machines."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ..atomic import OutputError, atomic_write  # noqa: E402
from ..params import ParamError  # noqa: E402


def save(fig, path: Path) -> str:
    """Write ``fig`` to ``path`` (a one-line ParamError if it cannot be written) and close it."""
    try:   # complete or absent: a failure or Ctrl-C leaves no half-written PNG
        with atomic_write(Path(path), "wb") as fh:
            fig.savefig(fh, dpi=120, format=Path(path).suffix.lstrip(".") or "png")
    except OutputError as exc:       # already one line naming the file
        raise ParamError(f"--plots: {exc}") from None
    except OSError as exc:
        raise ParamError(f"--plots: cannot write {path}: {exc.strerror or exc}") from None
    finally:
        plt.close(fig)
    return str(path)

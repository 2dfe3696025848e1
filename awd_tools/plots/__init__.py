"""Figures (matplotlib, no display): a run's summary (``run``), an analysed bag's figure set
(``analysis``), the differential rig (``rig``). Every figure is written by :func:`save_new`:
a new file, never an overwrite (awd_tools.outputs)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from awd_tools.outputs import create_new


def save_new(fig: Any, path: str | Path, dpi: int) -> Path:
    """Write ``fig`` as a PNG to the new file ``path`` and close it; OutputError if ``path``
    exists or cannot be written."""
    import matplotlib.pyplot as plt  # noqa: PLC0415

    try:
        return create_new(path, lambda f: fig.savefig(f, format="png", dpi=dpi))
    finally:
        plt.close(fig)

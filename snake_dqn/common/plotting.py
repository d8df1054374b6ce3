"""Matplotlib on the Agg backend with the package's font sizes, and saving a figure as PNG and PDF
atomically."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .files import atomic_write  # noqa: E402

plt.rcParams.update({"font.size": 9, "axes.titlesize": 9, "axes.labelsize": 9, "legend.fontsize": 8})


def save(fig, path_stem: Path) -> list[Path]:
    """Save as PNG and PDF beside each other; returns both paths. A figure with a layout engine
    (constrained layout) is saved as laid out; a tight bounding box, which draws the figure once
    more for each file, only for one without."""
    paths = []
    bbox = None if fig.get_layout_engine() is not None else "tight"
    for suffix in (".png", ".pdf"):
        path = Path(path_stem).with_suffix(suffix)
        atomic_write(path, lambda tmp, s=suffix: fig.savefig(tmp, format=s[1:], dpi=200, bbox_inches=bbox))
        paths.append(path)
    plt.close(fig)
    return paths

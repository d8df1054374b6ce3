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
    """Save as PNG and PDF beside each other; returns both paths."""
    paths = []
    for suffix in (".png", ".pdf"):
        path = Path(path_stem).with_suffix(suffix)
        atomic_write(path, lambda tmp, s=suffix: fig.savefig(tmp, format=s[1:], dpi=200, bbox_inches="tight"))
        paths.append(path)
    plt.close(fig)
    return paths

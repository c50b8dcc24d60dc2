"""How every figure is written: the Agg backend (files, no display) and one resolution."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

DPI = 150


def save(fig, out_dir: Path, name: str) -> Path:
    """Write ``fig`` as ``out_dir/name`` (creating the folder), close it, return the path."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / name
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path

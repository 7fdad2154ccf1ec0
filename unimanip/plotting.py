"""Matplotlib for writing pictures from library code: headless, and a file at the end.

Every picture the project draws (sim views, occupancy and ESDF, perception masks, the
SOSG) uses the non-interactive Agg backend so that nothing needs a display, and
writes one PNG, creating its folder.
"""

from __future__ import annotations

from pathlib import Path


def pyplot():
    """``matplotlib.pyplot`` on the Agg backend (imported on first use: it is slow)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def save_png(fig, out_png: str | Path, tight: bool = True) -> Path:
    """Write ``fig`` to ``out_png`` (folders created), close it, return the path."""
    plt = pyplot()
    out = Path(out_png)
    out.parent.mkdir(parents=True, exist_ok=True)
    try:
        if tight:
            fig.tight_layout()
        fig.savefig(out)
    finally:
        plt.close(fig)
    return out

"""Figures without pyplot's global state, written atomically as PNG."""

from __future__ import annotations

import pathlib

from regmpc.common.archive import atomic_destination


def new_figure(rows: int = 1, columns: int = 1, size: tuple[float, float] = (7.0, 4.0)):
    """A matplotlib figure with a ``rows`` x ``columns`` grid of axes (2-D array), no pyplot state."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=size, dpi=100)
    FigureCanvasAgg(figure)
    return figure, figure.subplots(rows, columns, squeeze=False)


def save_figure(figure, path: str | pathlib.Path) -> pathlib.Path:
    """Lay out ``figure`` and write it as a PNG at ``path``, atomically."""
    destination = pathlib.Path(path)
    if not figure.texts:  # a figure with a note under its panels has laid itself out around it
        figure.tight_layout()
    with atomic_destination(destination) as temporary:
        figure.savefig(temporary, format="png")
    return destination

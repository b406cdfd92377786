"""A small matplotlib picture of a reactor episode so far, as an RGB array (for videos)."""

from __future__ import annotations

import numpy as np
from regmpc_envs.reactor_plant import SAMPLE_TIME


def draw_history(history: list[tuple[np.ndarray, np.ndarray]], targets: np.ndarray) -> np.ndarray:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    observations = np.array([obs for obs, _ in history])
    commands = np.array([command for _, command in history])
    hours = np.arange(len(history)) * SAMPLE_TIME
    figure = Figure(figsize=(6.4, 4.8), dpi=80)
    axes = figure.subplots(2, 2, sharex=True).ravel()
    panels = [(3, "F4 (kmol/h)", targets[0]), (4, "P (kPa)", targets[1]), (6, "A in purge (mol %)", targets[2])]
    for axis, (index, label, target) in zip(axes, panels):
        axis.plot(hours, observations[:, index])
        axis.axhline(target, linestyle="--", color="k", linewidth=0.8)
        axis.set_ylabel(label)
    axes[1].axhline(3000.0, color="r", linewidth=0.8)
    for column, name in enumerate(("feed 1", "feed 2", "purge")):
        axes[3].plot(hours, commands[:, column], label=name)
    axes[3].set_ylabel("valve command (%)")
    axes[3].legend(fontsize=7)
    for axis in axes[2:]:
        axis.set_xlabel("time (h)")
    figure.tight_layout()
    canvas = FigureCanvasAgg(figure)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()

"""The per-episode diagnostics of a RegularizedMPC run drawn in one figure (``regmpc plot diagnostics``)."""

from __future__ import annotations

import pathlib
from typing import Any

import numpy as np
from matplotlib import ticker

from regmpc.common.figures import new_figure, save_figure
from regmpc.regmpc.diagnostics import PREDICTION_STEPS

PANELS = (
    ("return", ("ep_return",), "real return of the episode"),
    ("imagination vs reality (H steps)", ("imagined_return", "real_return_over_horizon"), "mean over executed plans"),
    ("model's k-step error", tuple(f"model_error_{k}" for k in PREDICTION_STEPS), "MSE / variance (log)"),
    ("reward function's error", ("reward_error",), "RMS / reward std"),
    ("regulariser's penalty, executed", ("penalty_executed",), "mean per window"),
    ("planner's gain over its iterations", ("planning_gain",), "last - first best objective (symlog)"),
)


PER_OBSERVATION_STEPS = 10
GROUP_STEPS = (1, 30)  # one step ahead, and the paper's horizon


def _group_panel(axis: Any, history: list[dict[str, Any]], episodes: np.ndarray) -> None:
    """The model's 1- and 30-step error per observation group (``model_error_<k>_<group>``)."""
    axis.set_title("model's error per observation group", fontsize=10)
    prefixes = {k: f"model_error_{k}_" for k in GROUP_STEPS}
    names = sorted(
        {key[len(prefix) :] for row in history for key in row for prefix in prefixes.values() if key.startswith(prefix)}
        - {"per_obs"}
    )
    for colour, name in enumerate(names):
        for k, style in zip(GROUP_STEPS, ("--", "-")):
            values = np.array([row.get(prefixes[k] + name, np.nan) for row in history], dtype=float)
            if np.isfinite(values).any():
                axis.plot(episodes, values, style, color=f"C{colour}", marker="o", markersize=3, label=f"{name}, {k} step(s)")
    if not axis.lines:
        axis.text(0.5, 0.5, "not measured in this run", ha="center", va="center", transform=axis.transAxes)
        return
    axis.set_yscale("log")
    axis.set_xlabel("training episode")
    axis.set_ylabel("MSE / variance (log)", fontsize=8)
    axis.legend(fontsize=7)


def _per_observation_panel(axis: Any, history: list[dict[str, Any]], episodes: np.ndarray, k: int) -> None:
    """The model's k-step error per observation dimension (rows) and episode (columns), log colours."""
    from matplotlib.colors import LogNorm

    axis.set_title(f"model's {k}-step error per observation", fontsize=10)
    key = f"model_error_{k}_per_obs"
    rows = [row.get(key) for row in history]
    width = max((len(values) for values in rows if values), default=0)
    if width == 0:
        axis.text(0.5, 0.5, "not measured in this run", ha="center", va="center", transform=axis.transAxes)
        return
    grid = np.array([values if values else [np.nan] * width for values in rows], dtype=float).T
    positive = grid[np.isfinite(grid) & (grid > 0)]
    norm = LogNorm(vmin=max(positive.min(), 1e-4), vmax=max(positive.max(), 1e-3)) if positive.size else None
    image = axis.imshow(
        np.clip(grid, 1e-4, None),
        aspect="auto",
        origin="lower",
        norm=norm,
        cmap="viridis",
        extent=(episodes[0] - 0.5, episodes[-1] + 0.5, -0.5, width - 0.5),
    )
    axis.figure.colorbar(image, ax=axis, label="MSE / variance")
    axis.set_xlabel("training episode")
    axis.set_ylabel("observation index", fontsize=8)


def episode_history(source: str | pathlib.Path, trusted: bool = False) -> list[dict[str, Any]]:
    """The per-episode rows of a run: a saved RegularizedMPC (.zip) or a ``regmpc bench`` run folder.

    :raises SavedFileError: the file that holds them is damaged."""
    from regmpc.bench.files import read_json_file
    from regmpc.common.archive import SavedFileError

    source = pathlib.Path(source)
    if source.is_dir():
        path = source / "episode_history.json"
        if not path.is_file():
            raise ValueError(
                f"{source} has no episode_history.json (a regmpc bench run folder of a RegularizedMPC agent has one)."
            )
        history = read_json_file(path)
        if not (isinstance(history, list) and all(isinstance(row, dict) and "episode" in row for row in history)):
            raise SavedFileError(path, "it is not a list of episode rows (each with its 'episode').")
        return history
    from regmpc.regmpc import RegularizedMPC

    return RegularizedMPC.load(source, trusted=trusted).episode_history


def plot_diagnostics(history: list[dict[str, Any]], path: str | pathlib.Path, title: str) -> pathlib.Path:
    """Eight panels against the training episode; an episode without a value (the random first one) is a gap."""
    if not history:
        raise ValueError("The run has no finished episode to draw.")
    episodes = np.array([row["episode"] for row in history])
    figure, axes = new_figure(2, 4, size=(18.0, 7.0))
    _per_observation_panel(axes[0, 3], history, episodes, PER_OBSERVATION_STEPS)
    _group_panel(axes[1, 3], history, episodes)
    for axis, (name, keys, unit) in zip(axes[:, :3].ravel(), PANELS):
        for key in keys:
            values = np.array([row.get(key, np.nan) for row in history], dtype=float)
            if np.isfinite(values).any():
                axis.plot(episodes, values, marker="o", markersize=3, label=key)
        if name.startswith("model"):
            axis.set_yscale("log")
        elif name.startswith("planner"):
            axis.set_yscale("symlog", linthresh=1.0)  # the first planned episode's gain dwarfs the rest
            axis.yaxis.set_major_locator(ticker.SymmetricalLogLocator(linthresh=1.0, base=10, subs=(1.0, 3.0)))
            axis.yaxis.set_major_formatter(ticker.FuncFormatter(lambda value, _: f"{value:g}"))  # not -10^0
            axis.axhline(0.0, color="grey", linewidth=0.5)
        axis.set_title(name, fontsize=10)
        axis.set_xlabel("training episode")
        axis.set_ylabel(unit, fontsize=8)
        if axis.lines:
            axis.legend(fontsize=7)
        else:
            axis.text(0.5, 0.5, "not measured in this run", ha="center", va="center", transform=axis.transAxes)
    for axis in axes.ravel():
        axis.xaxis.set_major_locator(ticker.MaxNLocator(integer=True))  # episodes, not 1.5
    axes[0, 3].yaxis.set_major_locator(ticker.MaxNLocator(integer=True))  # observation indices
    figure.suptitle(title, fontsize=11)
    figure.tight_layout()
    return save_figure(figure, path)

"""What a person watching training sees: one table row per episode."""

from __future__ import annotations

import math
import sys
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.logger import HumanOutputFormat, Logger

COLUMNS = (
    ("episode", "episode", "{:>7.0f}"),
    ("timesteps", "steps", "{:>8.0f}"),
    ("ep_return", "return", "{:>10.1f}"),
    ("imagined_return", "imagined(H)", "{:>11.1f}"),
    ("real_return_over_horizon", "real(H)", "{:>9.1f}"),
    ("last_fit_model_val_mse", "model val", "{:>9.4f}"),
    ("plan_ms", "plan ms", "{:>8.1f}"),
)


def episode_row(log: dict[str, list[float]], horizon: int, timesteps: int, episode: int, n_fits: int) -> dict[str, float]:
    """One training episode in numbers: return, length, planned steps, mean planning time, and the
    imagined H-step return of each executed plan beside the real return of the H steps that
    followed (over the steps with H real steps after them).

    :param log: the episode's per-step ``rewards``, and for planned steps ``imagined_return`` and
        ``plan_seconds`` (planning starts mid-episode after the first fit: they align with the end), and
        where known ``planning_gain`` and ``plan_spread`` (the executed plan's particles' spread, see
        ``exploration_bonus``).
    """
    row = {
        "timesteps": float(timesteps),
        "episode": float(episode),
        "ep_return": float(np.sum(log["rewards"])),
        "ep_length": float(len(log["rewards"])),
        "planned_steps": float(len(log["imagined_return"])),
        "n_fits": float(n_fits),
    }
    if log["imagined_return"]:
        row["plan_ms"] = 1000.0 * float(np.mean(log["plan_seconds"]))
        for key in ("planning_gain", "plan_spread"):  # NaN on the steps that had none
            values = np.asarray(log.get(key, []), dtype=float)
            if np.isfinite(values).any():
                row[key] = float(np.nanmean(np.where(np.isfinite(values), values, np.nan)))
        rewards = np.asarray(log["rewards"])[-len(log["imagined_return"]) :]
        if len(rewards) >= horizon:
            real = np.convolve(rewards, np.ones(horizon), mode="valid")
            row["imagined_return"] = float(np.mean(log["imagined_return"][: len(real)]))
            row["real_return_over_horizon"] = float(real.mean())
    return row


def format_row(row: dict[str, float]) -> str:
    cells = []
    for key, _, fmt in COLUMNS:
        value = row.get(key)
        width = len(fmt.format(0.0))
        cells.append(fmt.format(value) if value is not None and math.isfinite(value) else "-".rjust(width))
    return " ".join(cells)


def header() -> str:
    return " ".join(title.rjust(len(fmt.format(0.0))) for _, title, fmt in COLUMNS)


class EpisodeTable(BaseCallback):
    """Prints a row per finished episode of a RegularizedMPC (random-action episodes show "-" for
    the planning columns; "imagined(H)" vs "real(H)" is the model's H-step return of the executed
    plans against what the next H real steps earned)."""

    def __init__(self) -> None:
        super().__init__()
        self._printed = 0

    def _on_training_start(self) -> None:
        print(header(), flush=True)
        self._printed = len(getattr(self.model, "episode_history", []))

    def _on_step(self) -> bool:
        history = getattr(self.model, "episode_history", [])
        while self._printed < len(history):
            print(format_row(history[self._printed]), flush=True)
            self._printed += 1
        return True

    def _on_rollout_end(self) -> None:
        self._on_step()

    def _on_training_end(self) -> None:
        self._on_step()


def has_callback(callback: Any, kind: type) -> bool:
    """Whether ``callback`` (None, one, a list or a CallbackList, nested) holds one of ``kind``."""
    if isinstance(callback, kind):
        return True
    children = callback if isinstance(callback, list) else getattr(callback, "callbacks", [])
    return any(has_callback(child, kind) for child in children)


def drop_stdout_table(logger: Logger) -> None:
    """Remove SB3's stdout table (the "stdout" format made with ``sys.stdout``) from ``logger``'s outputs."""
    logger.output_formats = [
        output for output in logger.output_formats if not (isinstance(output, HumanOutputFormat) and output.file is sys.stdout)
    ]

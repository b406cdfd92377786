"""The statistics of a campaign's report: interquartile means over seeds with stratified-bootstrap
intervals and the per-episode bands of learning curves (rliable), and how a cell prints them."""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

import numpy as np

BOOTSTRAP_REPS = 2000
BOOTSTRAP_SEED = 0  # the resampling's own stream: a report regenerated from the same runs prints the same intervals


@contextlib.contextmanager
def _seeded_bootstrap() -> Iterator[None]:
    """NumPy's global generator seeded with BOOTSTRAP_SEED for one bootstrap, and given back as it was after it.

    rliable's StratifiedBootstrap draws its resampling indices from the global generator (``np.random.choice``),
    not from a ``random_state`` it is given, so that is the stream to seed."""
    state = np.random.get_state()
    np.random.seed(BOOTSTRAP_SEED)
    try:
        yield
    finally:
        np.random.set_state(state)


def interquartile_mean(scores: np.ndarray) -> float:
    """The 25% trimmed mean of all of ``scores``: rliable's ``aggregate_iqm`` (scipy's ``trim_mean`` with
    ``axis=None``), element for element the same partition and mean, without scipy's argument handling,
    which costs about 0.5 ms a call: a bootstrap calls it BOOTSTRAP_REPS times a cell."""
    flat = np.ravel(scores)
    cut = int(0.25 * flat.size)
    kept = np.partition(flat, (cut, flat.size - cut - 1))[cut : flat.size - cut]
    return float(np.mean(kept))  # integers averaged as floats, as scipy does


def interval(scores: np.ndarray) -> tuple[float, float, float]:
    """IQM of ``scores`` (one per seed) and its 95% stratified-bootstrap interval (rliable)."""
    from rliable import library

    if len(scores) == 1:  # one seed: no spread to resample
        return float(scores[0]), float("nan"), float("nan")
    with _seeded_bootstrap():
        point, bands = library.get_interval_estimates(
            {"run": scores.reshape(-1, 1)},
            lambda x: np.array([interquartile_mean(x)]),
            reps=BOOTSTRAP_REPS,
        )
    return float(point["run"][0]), float(bands["run"][0, 0]), float(bands["run"][1, 0])


def episode_means(samples: np.ndarray) -> np.ndarray:
    """rliable's ``aggregate_mean`` of every episode of ``samples`` (runs, tasks, episodes) -> (episodes,), at once."""
    return np.mean(np.mean(samples, axis=0), axis=0)


def curve_band(returns: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean over seeds per episode of ``returns`` (seeds, episodes) and its 95% bootstrap band (rliable)."""
    from rliable import library

    mean = returns.mean(0)
    if len(returns) == 1:
        return mean, mean, mean

    with _seeded_bootstrap():
        _, bands = library.get_interval_estimates({"run": returns[:, None, :]}, episode_means, reps=BOOTSTRAP_REPS)
    return mean, bands["run"][0], bands["run"][1]


def trailing_mean(returns: np.ndarray, window: int) -> np.ndarray:
    """Each episode's mean over it and the ``window - 1`` before it (fewer at the start), per seed of
    ``returns`` (seeds, episodes) -> (seeds, episodes): the paper's Fig. 6 plots the last 20 episodes' mean.

    :raises ValueError: ``window`` is below 1."""
    if window < 1:
        raise ValueError(f"A curve's window is a number of episodes, at least 1; got {window}.")
    sums = np.cumsum(returns, axis=1)
    earlier = np.zeros_like(sums)
    earlier[:, window:] = sums[:, :-window]
    counts = np.minimum(np.arange(1, returns.shape[1] + 1), window)
    return (sums - earlier) / counts


def cell(value: tuple[float, float, float], decimals: int = 0) -> str:
    """``(point, low, high)`` as a table cell: ``"12 [10, 14]"``, the point alone without an interval."""
    point, low, high = value
    return f"{point:.{decimals}f}" if np.isnan(low) else f"{point:.{decimals}f} [{low:.{decimals}f}, {high:.{decimals}f}]"

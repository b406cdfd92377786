"""One progress-bar style for everything regmpc draws: tqdm's rich front end, the one SB3's
``progress_bar=True`` uses, so fitting, planning and evaluation bars nest under SB3's bar instead
of fighting it in the terminal."""

from __future__ import annotations

import warnings
from collections.abc import Iterable
from typing import Any

from tqdm import TqdmExperimentalWarning
from tqdm.rich import tqdm


def progress_bar(iterable: Iterable[Any] | None = None, *, enabled: bool = True, **tqdm_kwargs: Any) -> tqdm:
    """A rich progress bar over ``iterable`` (or with ``total=``), drawn only when ``enabled``.

    :param tqdm_kwargs: tqdm's own keywords (``total``, ``desc``, ``unit``, ``leave``).
    """
    with warnings.catch_warnings():
        # tqdm.rich calls itself experimental; SB3 silences the same warning for its bar.
        warnings.simplefilter("ignore", TqdmExperimentalWarning)
        return tqdm(iterable, disable=not enabled, **tqdm_kwargs)

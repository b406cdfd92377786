"""The optional dependencies (``pip install 'regmpc[extra]'``), asked for where a feature needs one."""

from __future__ import annotations


def require_extra(module: str, extra: str, what: str) -> None:
    """:raises ValueError: ``module`` is not installed, naming the extra that brings it."""
    import importlib.util

    if importlib.util.find_spec(module) is None:
        raise ValueError(f"{what} needs {module}, which is not installed: pip install 'regmpc[{extra}]'.")

"""The shipped rl-zoo-style configs (``regmpc.zoo_configs/<algo>.yml``): finding one, reading an
environment's entry, and turning an entry into constructor settings. The one place the agent
(``from_config``), the command line, the benchmark runner and the plots look settings up."""

from __future__ import annotations

import pathlib
from typing import Any

import numpy as np

# Keys of a zoo YAML entry that configure the experiment, not the algorithm's constructor.
ZOO_ONLY_KEYS = ("n_timesteps", "n_envs", "normalize", "env_wrapper", "callback", "env_kwargs", "frame_stack", "policy")
NOISE_KEYS = ("noise_type", "noise_std")  # the zoo's way to ask for action noise (made by action_noise)


def shipped_config(algo: str) -> pathlib.Path | None:
    """The YAML this package ships for zoo algorithm ``algo`` (``regmpc.zoo_configs/<algo>.yml``), or None."""
    from importlib import resources

    path = pathlib.Path(str(resources.files("regmpc.zoo_configs").joinpath(f"{algo}.yml")))
    return path if path.is_file() else None


def _entries(path: pathlib.Path) -> dict[str, Any]:
    import yaml

    if not path.is_file():
        raise FileNotFoundError(f"No config file {path}.")
    try:
        entries = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as error:
        raise ValueError(f"{path} is not valid YAML: {' '.join(str(error).split())}") from error
    if not isinstance(entries, dict):
        raise ValueError(f"{path} must map environment ids to settings; it holds a {type(entries).__name__}.")
    return entries


def load_config(path: str | pathlib.Path, env_id: str) -> dict[str, Any]:
    """The hyperparameters of ``env_id`` (or the ``default`` entry) in an rl-zoo-style YAML file.

    :raises FileNotFoundError: no such file. :raises ValueError: neither key is in the file.
    """
    path = pathlib.Path(path)
    entries = _entries(path)
    for key in (env_id, "default"):
        if key in entries:
            entry = entries[key]
            if not isinstance(entry, dict):
                raise ValueError(
                    f"{path}: the entry {key!r} must be a mapping of settings, got {type(entry).__name__} {entry!r}."
                )
            return dict(entry)
    raise ValueError(f"{path} has no entry for {env_id} and no 'default' entry; it has: {', '.join(map(str, entries))}.")


def has_own_entry(algo: str, env_id: str) -> bool:
    """Whether the shipped config of ``algo`` has an entry for ``env_id`` itself (not only ``default``)."""
    config = shipped_config(algo)
    return config is not None and env_id in _entries(config)


def config_settings(algo: str, env_id: str) -> dict[str, Any]:
    """The shipped zoo config's constructor settings for ``algo`` on ``env_id`` (its ``default``
    entry for an id without one; empty without either), the experiment's keys left out."""
    config = shipped_config(algo)
    if config is None:
        return {}
    try:
        entry = load_config(config, env_id)
    except ValueError:
        return {}
    return {key: value for key, value in entry.items() if key not in ZOO_ONLY_KEYS}


def with_action_noise(settings: dict[str, Any], n_actions: int) -> dict[str, Any]:
    """``settings`` with the zoo's ``noise_type`` / ``noise_std`` (std 0.1 unless given) replaced by SB3's
    ``action_noise`` for ``n_actions`` actions; unchanged without a ``noise_type``."""
    settings = dict(settings)
    noise_type, noise_std = settings.pop("noise_type", None), settings.pop("noise_std", 0.1)
    if noise_type is not None:
        settings["action_noise"] = action_noise(noise_type, noise_std, n_actions)
    return settings


def action_noise(noise_type: str, noise_std: float, n_actions: int) -> Any:
    """The zoo's ``noise_type`` / ``noise_std`` as SB3's action noise."""
    from stable_baselines3.common.noise import NormalActionNoise, OrnsteinUhlenbeckActionNoise

    kinds = {"normal": NormalActionNoise, "ornstein-uhlenbeck": OrnsteinUhlenbeckActionNoise}
    if noise_type not in kinds:
        raise ValueError(f"noise_type must be one of {', '.join(kinds)}, got {noise_type!r}.")
    return kinds[noise_type](np.zeros(n_actions), noise_std * np.ones(n_actions))

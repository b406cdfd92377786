"""The agent archive's format: what ``data`` holds (settings, progress, spaces, the reward and
termination functions by reference) and the checks a file from someone else must pass before
anything is built from it: only the keys the format defines, each of the form it defines."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.noise import ActionNoise, NormalActionNoise

from regmpc.common.archive import ARCHIVE_MARKER, box_from_json, from_json
from regmpc.common.checks import LIMITS, check_integer, is_number_list
from regmpc.common.rewards import get_reward_spec
from regmpc.regmpc.policies import MPCSettings

AGENT_FORMAT = "regmpc-agent-2"
# The constructor's settings a saved agent keeps (beside the reward and termination functions): the
# policy's planning settings, one list with MPCSettings, and the training settings the agent reads at every fit.
FUNCTIONS = ("reward_fn", "termination_fn")
TRAINING_SETTINGS = (
    "regularizer_epochs",
    "model_epochs",
    "fit_samples",
    "reg_weight_warmup",
    "reg_weight_fade",
    "learning_rate",
    "batch_size",
    "model_val_fraction",
    "buffer_size",
    "action_noise",
    "replay_buffer_kwargs",
    "seed",
    "verbose",
    "stats_window_size",
)
SETTINGS = (*(name for name in MPCSettings.names() if name not in FUNCTIONS), *TRAINING_SETTINGS)
ATTRIBUTE = {"stats_window_size": "_stats_window_size"}  # where SB3 keeps a setting under another name
# The constructor's keywords an archive does not keep as settings, and why (tests/test_saved_files.py
# checks that every keyword is saved or named here).
NOT_SETTINGS = {
    "policy": "the class's own policy (MPCPolicy) is the only one",
    "env": "given to load, or set later with set_env",
    "device": "given to load",
    "policy_kwargs": "refused unless empty: the parts' settings are their *_kwargs",
    "learning_starts": "kept with the progress",
    "train_freq": "kept in its own entry, as SB3's (frequency, unit)",
    "reward_fn": "kept by where to find it again (FUNCTIONS), or pickled",
    "termination_fn": "kept by where to find it again (FUNCTIONS), or pickled",
    "_init_setup_model": "how load builds the agent",
    "legacy_settings": "0.1's flat keywords, translated into the *_kwargs that are saved",
    "tensorboard_log": "a folder of the machine that saved it, which a file from elsewhere must not choose: pass it to load",
}
PROGRESS = (
    "num_timesteps",
    "_episode_num",
    "_n_updates",
    "n_model_fits",
    "episode_history",
    "last_fit_metrics",
    "learning_starts",
)
# An agent saved before a setting existed keeps planning and fitting as it did when it was saved.
OLD_FILE_DEFAULTS = {"planning_dtype": "float32", "fit_dtype": "float32"}


def noise_to_json(noise: ActionNoise | None) -> Any:
    """SB3's Gaussian action noise as data; any other kind cannot be (TypeError: it is pickled)."""
    if noise is None:
        return None
    if type(noise) is NormalActionNoise:
        return {"NormalActionNoise": {"mean": noise._mu.tolist(), "sigma": noise._sigma.tolist()}}
    raise TypeError(f"{type(noise).__name__} is not plain data")


def noise_from_json(data: Any, n_actions: int) -> ActionNoise | None:
    """:raises ValueError: not what :func:`noise_to_json` writes for ``n_actions`` actions."""
    if data is None:
        return None
    noise = data.get("NormalActionNoise") if isinstance(data, dict) and set(data) == {"NormalActionNoise"} else None
    if not isinstance(noise, dict) or set(noise) != {"mean", "sigma"}:
        raise ValueError(f"action_noise is saved as {{'NormalActionNoise': {{mean, sigma}}}} or null, got {data!r:.100}")
    arrays = [
        np.asarray(noise[key], dtype=float) if is_number_list(noise[key], n_actions, finite=True) else None
        for key in ("mean", "sigma")
    ]
    if arrays[0] is None or arrays[1] is None:
        raise ValueError(f"action_noise's mean and sigma must be {n_actions} finite numbers each")
    return NormalActionNoise(arrays[0], arrays[1])


def is_agent_archive(data: dict[str, Any]) -> bool:
    """Whether ``data`` (an archive's JSON) is in this format, not 0.1's SB3-pickled one."""
    return data.get("format") == AGENT_FORMAT


def function_from_reference(reference: Any, name: str, env: Any) -> Any:
    """The reward or termination function a saved reference points to: a registered reward's part,
    or an environment's own, made only from an id registered here.

    :raises ValueError: a reference of another form, or to something not registered here.
    """
    if reference is None:
        return None
    if isinstance(reference, dict) and set(reference) in ({"registered"}, {"registered", "part"}):
        spec = get_reward_spec(reference["registered"]) if isinstance(reference["registered"], str) else None
        part = reference.get("part", name)
        if spec is None or part not in FUNCTIONS:
            raise ValueError(f"the saved {name} is {reference!r:.200}, which names no registered reward here")
        return getattr(spec, part)
    if isinstance(reference, dict) and set(reference) == {"env", "kwargs"} and isinstance(reference["kwargs"], dict):
        env_id = reference["env"]
        # Only an id registered here: Gymnasium imports the module named in a "module:EnvId" id, and the
        # id comes from the file.
        if not isinstance(env_id, str) or ":" in env_id or env_id not in gym.registry:
            raise ValueError(f"the saved {name} comes from environment {env_id!r:.100}, which is not registered here")
        part = FUNCTIONS.index(name)
        if env is not None:
            return env.env_method("torch_reward_functions", indices=[0])[0][part]
        made = gym.make(env_id, **reference["kwargs"])
        functions = made.unwrapped.torch_reward_functions()  # type: ignore[attr-defined]
        made.close()
        return functions[part]
    raise ValueError(f"an unknown reference {reference!r:.200} for {name}")


def _check_keys(where: str, value: Any, allowed: tuple[str, ...], required: tuple[str, ...] = ()) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise ValueError(f"its {where} is a JSON {type(value).__name__}, not an object")
    unknown = sorted(set(value) - set(allowed))
    if unknown:
        raise ValueError(f"its {where} hold {', '.join(map(repr, unknown))}, which this format does not define")
    missing = [key for key in required if key not in value]
    if missing:
        raise ValueError(f"its {where} lack {', '.join(map(repr, missing))}")
    return value


def check_progress(progress: dict[str, Any]) -> None:
    """:raises ValueError: a progress counter that is not a count, or a history that is not rows of numbers."""
    for name in ("num_timesteps", "_episode_num", "_n_updates", "n_model_fits", "learning_starts"):
        if name in progress:
            check_integer(f"progress {name}", progress[name], 0, LIMITS["buffer_size"][1] * LIMITS["n_envs"][1])
    history = progress.get("episode_history", [])
    metrics = progress.get("last_fit_metrics", {})
    rows = history if isinstance(history, list) else None
    if rows is None or not all(isinstance(row, dict) for row in rows) or not isinstance(metrics, dict):
        raise ValueError("its progress's episode_history must be a list of rows, last_fit_metrics an object")
    for row in [*rows, metrics]:
        if not all(isinstance(value, int | float | str | list | None) for value in row.values()):
            raise ValueError("its progress's episode rows and fit metrics hold values other than numbers")


DATA_KEYS = ("format", "algorithm", ARCHIVE_MARKER, "env_id", "n_envs", "spaces", "train_freq", "settings", "functions")
"""What an archive's ``data`` holds, besides ``progress`` and ``pickled``."""


def read_data(data: dict[str, Any], custom_objects: dict[str, Any]) -> dict[str, Any]:
    """The archive's ``data``, checked for the keys and the types this format defines, with its
    spaces and noise made; the settings' values are checked by the agent's constructor.

    :raises ValueError: a key the format does not define, or a value of the wrong form.
    """
    _check_keys("data", data, (*DATA_KEYS, "progress", "pickled", "system_info"), DATA_KEYS)
    system_info = data.get("system_info", {})
    if not (
        isinstance(system_info, dict) and len(system_info) <= 100 and all(isinstance(v, str) for v in system_info.values())
    ):
        raise ValueError("its system_info is not an object of strings")
    settings = _check_keys("settings", data["settings"], SETTINGS)
    progress = _check_keys("progress", data.get("progress", {}), PROGRESS)
    functions = _check_keys("functions", data["functions"], FUNCTIONS)
    pickled = data.get("pickled", [])
    if not isinstance(pickled, list) or not all(name in SETTINGS or name in FUNCTIONS for name in pickled):
        raise ValueError(f"its list of pickled entries {pickled!r:.200} names entries this format does not pickle")
    if not (data["env_id"] is None or (isinstance(data["env_id"], str) and len(data["env_id"]) <= 200)):
        raise ValueError(f"its env_id {data['env_id']!r:.100} is not an environment id")
    n_envs = check_integer("n_envs", data["n_envs"])
    spaces_data = _check_keys("spaces", data["spaces"], ("observation", "action"), ("observation", "action"))
    observation_space, action_space = box_from_json(spaces_data["observation"]), box_from_json(spaces_data["action"])
    train_freq = data["train_freq"]
    if not (isinstance(train_freq, list) and len(train_freq) == 2 and train_freq[1] in ("step", "episode")):
        raise ValueError(f"its train_freq {train_freq!r:.100} is not [count, 'step' or 'episode']")
    check_integer("train_freq", train_freq[0], 1, LIMITS["buffer_size"][1])
    check_progress(progress)
    settings = from_json(settings)
    settings["action_noise"] = noise_from_json(settings.get("action_noise"), int(np.prod(action_space.shape)))
    return {
        "settings": settings,
        "progress": from_json(progress),
        "functions": functions,
        "pickled": [name for name in pickled if name not in custom_objects],
        "spaces": (observation_space, action_space),
        "n_envs": n_envs,
        "env_id": data["env_id"],
        "train_freq": tuple(train_freq),
    }

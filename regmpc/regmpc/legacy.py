"""The one translation of regmpc 0.1's flat settings (``icem_beta=2.5``, ``dae_window=2``,
``policy_kwargs=dict(net_arch=...)``) into 0.2's parts' ``*_kwargs``, for old zoo YAML, old code
and archives saved by 0.1. Each old name goes where its part takes it; names the chosen part does
not use are dropped, as 0.1 ignored them."""

from __future__ import annotations

import json
import pickletools
import warnings
import zipfile
from typing import Any

import numpy as np
from stable_baselines3.common.noise import NormalActionNoise

from regmpc.common.callers import user_stacklevel
from regmpc.common.parts import accepted_keywords
from regmpc.models import DYNAMICS, REGULARIZERS
from regmpc.planning import planner_class, planner_settings
from regmpc.planning.cem import CEMPlanner

# old flat keyword -> the planner's keyword
PLANNER_NAMES = {
    "population_size": "population_size",
    "n_elites": "n_elites",
    "planner_iterations": "iterations",
    "cem_momentum": "momentum",
    "planner_lr": "learning_rate",
    "n_restarts": "n_restarts",
    "cem_init_iterations": "cem_init_iterations",
    "mppi_temperature": "temperature",
    "mppi_noise_std": "noise_std",
    "icem_beta": "beta",
    "icem_decay": "decay",
    "icem_keep_elites": "keep_elites",
}
REGULARIZER_NAMES = {"dae_window": "window", "dae_noise_std": "noise_std", "dae_stop_gradient": "stop_gradient"}
DYNAMICS_NAMES = {"ensemble_size": "ensemble_size", "recurrent_window": "window", "recurrent_scaling": "scaling"}
RENAMED = {"dae_epochs": "regularizer_epochs"}
NOISE_NAMES = ("exploration_noise_std",)  # becomes action_noise=NormalActionNoise (the agent knows the action shape)
POLICY_KWARGS_NAMES = ("net_arch", "dae_net_arch", "activation_fn")
LEGACY_NAMES = (*PLANNER_NAMES, *REGULARIZER_NAMES, *DYNAMICS_NAMES, *RENAMED, *NOISE_NAMES)
# Modules of 0.1 whose functions archives refer to by name, and where those functions live now.
MOVED_MODULES = {
    "regmpc.rewards": "regmpc.common.rewards",
    "regmpc.buffers": "regmpc.common.buffers",
    "regmpc.policies": "regmpc.regmpc.policies",
}


def has_legacy_settings(settings: dict[str, Any]) -> bool:
    policy_kwargs = settings.get("policy_kwargs") or {}
    return any(name in settings for name in LEGACY_NAMES) or any(name in policy_kwargs for name in POLICY_KWARGS_NAMES)


def translate_settings(settings: dict[str, Any], warn: bool = True) -> dict[str, Any]:
    """0.1's flat settings in ``settings`` moved into ``planner_kwargs``, ``regularizer_kwargs`` and
    ``dynamics_kwargs`` (entries already there win); the rest returned unchanged.

    :param settings: constructor keywords or a saved agent's attributes, with ``planner``,
        ``regularizer`` and ``dynamics`` when they differ from the defaults "cem", "dae", "probabilistic".
    """
    if not has_legacy_settings(settings):
        return settings
    if warn:
        given = sorted(name for name in LEGACY_NAMES if name in settings)
        given += [f"policy_kwargs[{name!r}]" for name in POLICY_KWARGS_NAMES if name in (settings.get("policy_kwargs") or {})]
        warnings.warn(
            f"regmpc 0.1 settings {', '.join(given)} are deprecated: pass planner_kwargs, regularizer_kwargs and "
            "dynamics_kwargs, action_noise (see README, 'Hyperparameters'). They were translated this time.",
            DeprecationWarning,
            stacklevel=user_stacklevel(),
        )
    settings = dict(settings)
    planner = settings.get("planner", "cem")
    regularizer = settings.get("regularizer", "dae")
    dynamics = settings.get("dynamics", "probabilistic")
    policy_kwargs = dict(settings.pop("policy_kwargs", None) or {})
    net_arch = policy_kwargs.pop("net_arch", None)
    dae_net_arch = policy_kwargs.pop("dae_net_arch", None)
    activation = policy_kwargs.pop("activation_fn", None)
    settings["policy_kwargs"] = policy_kwargs

    planner_kwargs: dict[str, Any] = {}
    accepted = planner_settings(planner)
    for old, new in PLANNER_NAMES.items():
        value = settings.pop(old, None)
        if value is None:
            continue
        if new in accepted:
            planner_kwargs[new] = value
        elif "cem_kwargs" in accepted and new in accepted_keywords(CEMPlanner):
            planner_kwargs.setdefault("cem_kwargs", {})[new] = value  # Adam's CEM initialisation
    settings["planner_kwargs"] = {**planner_kwargs, **(settings.get("planner_kwargs") or {})} or None
    planner_class(planner)  # an unknown name fails here with the list of planners

    regularizer_kwargs: dict[str, Any] = {}
    regularizer_cls = REGULARIZERS.get(regularizer)
    regularizer_accepts = accepted_keywords(regularizer_cls) if regularizer_cls is not None else {}
    for old, new in REGULARIZER_NAMES.items():
        value = settings.pop(old, None)
        if value is not None and new in regularizer_accepts:
            regularizer_kwargs[new] = value
    # 0.1: the DAE had the dynamics MLP's widths unless dae_net_arch said otherwise, and its activation.
    dae_widths = dae_net_arch if dae_net_arch is not None else (net_arch if dynamics != "recurrent" else None)
    if dae_widths is not None and "hidden_sizes" in regularizer_accepts:
        regularizer_kwargs["hidden_sizes"] = list(dae_widths)
    if activation is not None and "activation" in regularizer_accepts:
        regularizer_kwargs["activation"] = activation
    settings["regularizer_kwargs"] = {**regularizer_kwargs, **(settings.get("regularizer_kwargs") or {})} or None

    dynamics_kwargs: dict[str, Any] = {}
    dynamics_accepts = accepted_keywords(DYNAMICS[dynamics]) if dynamics in DYNAMICS else {}
    for old, new in DYNAMICS_NAMES.items():
        value = settings.pop(old, None)
        if value is not None and new in dynamics_accepts and not (new == "ensemble_size" and value == 1):
            dynamics_kwargs[new] = value
    if net_arch is not None:
        dynamics_kwargs["hidden_sizes"] = list(net_arch)
    if activation is not None and "activation" in dynamics_accepts:
        dynamics_kwargs["activation"] = activation
    settings["dynamics_kwargs"] = {**dynamics_kwargs, **(settings.get("dynamics_kwargs") or {})} or None

    for old, new in RENAMED.items():
        if old in settings:
            settings.setdefault(new, settings.pop(old))
    for old in NOISE_NAMES:  # the agent builds the noise from its own copy of the value
        settings.pop(old, None)
    return settings


def translate_agent_attributes(attributes: dict[str, Any], from_constructor: bool) -> None:
    """Move 0.1's flat settings among an agent's ``attributes`` (from its constructor, with a deprecation
    warning, or from an archive saved by 0.1) into the parts' ``*_kwargs``, in place; 0.1's
    ``exploration_noise_std`` becomes ``action_noise``, a ``NormalActionNoise`` of the shape of
    ``attributes["action_space"]``."""
    if not has_legacy_settings(attributes):
        return
    names = (*LEGACY_NAMES, "planner", "regularizer", "dynamics", "policy_kwargs", "regularizer_epochs")
    old = {name: attributes[name] for name in names if name in attributes}
    # From the constructor the *_kwargs given beside the old names win; a 0.1 archive has no *_kwargs, and
    # what the constructor put there (PETS's ensemble) must not win over the file's settings.
    if from_constructor:
        old.update({name: attributes[name] for name in ("planner_kwargs", "regularizer_kwargs", "dynamics_kwargs")})
    translated = translate_settings(old, warn=from_constructor)
    noise_std = attributes.get("exploration_noise_std") or 0.0
    if noise_std > 0 and attributes.get("action_noise") is None:
        shape = attributes["action_space"].shape or (1,)
        attributes["action_noise"] = NormalActionNoise(np.zeros(shape), noise_std * np.ones(shape))
    for name in LEGACY_NAMES:
        attributes.pop(name, None)
    attributes.update(translated)


def _global_reference(serialized: str) -> tuple[str, str] | None:
    """(module, name) when a cloudpickled entry is nothing but a reference to an importable
    function, read from its opcodes without unpickling it; else None."""
    import base64

    try:
        opcodes = list(pickletools.genops(base64.b64decode(serialized)))
    except Exception:  # not a pickle we can read: leave it to the loader
        return None
    strings = [str(arg) for op, arg, _ in opcodes if op.name in ("SHORT_BINUNICODE", "BINUNICODE", "UNICODE")]
    names = {op.name for op, _, _ in opcodes}
    plain_reference = {"PROTO", "FRAME", "SHORT_BINUNICODE", "BINUNICODE", "UNICODE", "MEMOIZE", "STACK_GLOBAL", "STOP"}
    if names <= plain_reference and "STACK_GLOBAL" in names and len(strings) == 2:
        return strings[0], strings[1]
    return None


def moved_objects(path: Any) -> dict[str, Any]:
    """``custom_objects`` for SB3's load that replace an archive's references to functions in 0.1's
    modules (``regmpc.rewards.pendulum_reward``) with the same functions where they live now."""
    import importlib

    try:
        with zipfile.ZipFile(path) as archive:
            data = json.loads(archive.read("data"))
    except (OSError, KeyError, ValueError, zipfile.BadZipFile):
        return {}
    replacements = {}
    for key, item in data.items():
        if not (isinstance(item, dict) and ":serialized:" in item):
            continue
        reference = _global_reference(item[":serialized:"])
        if reference is not None and reference[0] in MOVED_MODULES:
            replacements[key] = getattr(importlib.import_module(MOVED_MODULES[reference[0]]), reference[1])
    return replacements

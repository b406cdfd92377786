"""The RL Zoo bridge: RegularizedMPC inside rl_zoo3 as algorithms "regmpc" (CEM) and "regmpc_adam"
(the same class; its config picks the Adam planner), with an Optuna sampler for ``-optimize``.

rl_zoo3 has no plugin mechanism: its ``--algo`` choices come from the shared ``rl_zoo3.ALGOS``
dict when the parser is built, so the algorithms are inserted there before the zoo's own
``train()`` / ``enjoy()`` run (the route rl_zoo3 documents for custom algorithms).
"""

from __future__ import annotations

import runpy
import sys
from typing import Any

from regmpc.pets import PETS
from regmpc.regmpc import RegularizedMPC

ZOO_ALGORITHMS: dict[str, type[RegularizedMPC]] = {"regmpc": RegularizedMPC, "regmpc_adam": RegularizedMPC, "pets": PETS}
ZOO_COMMANDS = ("train", "enjoy", "record-video", "plots")


def sample_regmpc_params(trial: Any, n_actions: int, n_envs: int, additional_args: dict) -> dict[str, Any]:
    """Optuna search space over the settings the paper found most important (penalty weight, DAE
    noise, Adam learning rate) plus horizon and training epochs. Names are constructor keywords."""
    params: dict[str, Any] = {
        "reg_weight": trial.suggest_float("reg_weight", 1e-3, 3.0, log=True),
        "dae_noise_std": trial.suggest_float("dae_noise_std", 0.05, 0.5, log=True),
        "horizon": trial.suggest_categorical("horizon", [10, 20, 30]),
        "model_epochs": trial.suggest_categorical("model_epochs", [5, 20, 50, 100]),
    }
    if additional_args.get("planner", "cem") == "adam":
        params["planner_lr"] = trial.suggest_float("planner_lr", 1e-3, 1.0, log=True)
    return params


def sample_regmpc_adam_params(trial: Any, n_actions: int, n_envs: int, additional_args: dict) -> dict[str, Any]:
    return sample_regmpc_params(trial, n_actions, n_envs, {**additional_args, "planner": "adam"})


def convert_regmpc_params(sampled_params: dict[str, Any]) -> dict[str, Any]:
    """Sampled names are already constructor keywords."""
    return dict(sampled_params)


def register_with_zoo() -> None:
    """Make "regmpc", "regmpc_adam" and "pets" known to rl_zoo3 (training, loading, plots and Optuna)."""
    import rl_zoo3
    import rl_zoo3.hyperparams_opt as hyperparams_opt

    samplers = {"regmpc": sample_regmpc_params, "regmpc_adam": sample_regmpc_adam_params, "pets": sample_regmpc_params}
    for name, algorithm in ZOO_ALGORITHMS.items():
        sampler = samplers[name]
        rl_zoo3.ALGOS[name] = algorithm
        hyperparams_opt.HYPERPARAMS_SAMPLER[name] = sampler
        hyperparams_opt.HYPERPARAMS_CONVERTER[name] = convert_regmpc_params


def run_zoo(command: str, arguments: list[str]) -> None:
    """Run rl_zoo3's ``command`` (train, enjoy, record-video, plots) with ``arguments`` as its command line."""
    if command not in ZOO_COMMANDS:
        raise ValueError(f"Unknown zoo command {command!r}; choose one of {', '.join(ZOO_COMMANDS)}.")
    register_with_zoo()
    from rl_zoo3.enjoy import enjoy
    from rl_zoo3.plots.all_plots import all_plots
    from rl_zoo3.train import train

    saved_argv = sys.argv
    sys.argv = [f"rl_zoo3 {command}", *arguments]
    try:
        if command == "train":
            train()
        elif command == "enjoy":
            enjoy()
        elif command == "plots":
            all_plots()
        else:
            runpy.run_module("rl_zoo3.record_video", run_name="__main__")
    finally:
        sys.argv = saved_argv

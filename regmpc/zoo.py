"""The RL Zoo bridge: RegularizedMPC inside rl_zoo3 as algorithms "regmpc" (CEM), "regmpc_adam",
"regmpc_mppi", "regmpc_icem" and "regmpc_random" (the same class; each one's config picks its
planner) and "pets", with an Optuna sampler for ``-optimize``.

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

# zoo algorithm -> (class, the planner its configs use)
ZOO_ALGORITHMS: dict[str, tuple[type[RegularizedMPC], str]] = {
    "regmpc": (RegularizedMPC, "cem"),
    "regmpc_adam": (RegularizedMPC, "adam"),
    "regmpc_mppi": (RegularizedMPC, "mppi"),
    "regmpc_icem": (RegularizedMPC, "icem"),
    "regmpc_random": (RegularizedMPC, "random"),
    "pets": (PETS, "cem"),
}
ZOO_COMMANDS = ("train", "enjoy", "record-video", "plots")


def sample_regmpc_params(trial: Any, n_actions: int, n_envs: int, additional_args: dict) -> dict[str, Any]:
    """Optuna search space over the settings the paper found most important (penalty weight, DAE
    noise, Adam learning rate) plus horizon, training epochs and the planner's own main setting.
    Names are constructor keywords."""
    params: dict[str, Any] = {
        "reg_weight": trial.suggest_float("reg_weight", 1e-3, 3.0, log=True),
        "dae_noise_std": trial.suggest_float("dae_noise_std", 0.05, 0.5, log=True),
        "horizon": trial.suggest_categorical("horizon", [10, 20, 30]),
        "model_epochs": trial.suggest_categorical("model_epochs", [5, 20, 50, 100]),
    }
    planner = additional_args.get("planner", "cem")
    if planner == "adam":
        params["planner_lr"] = trial.suggest_float("planner_lr", 1e-3, 1.0, log=True)
    elif planner == "mppi":
        params["mppi_temperature"] = trial.suggest_float("mppi_temperature", 0.01, 10.0, log=True)
    elif planner == "icem":
        params["icem_beta"] = trial.suggest_float("icem_beta", 0.0, 3.0)
    return params


def sampler_for(planner: str) -> Any:
    """The Optuna sampler rl_zoo3 calls for an algorithm that plans with ``planner``."""

    def sample(trial: Any, n_actions: int, n_envs: int, additional_args: dict) -> dict[str, Any]:
        return sample_regmpc_params(trial, n_actions, n_envs, {**additional_args, "planner": planner})

    return sample


def convert_regmpc_params(sampled_params: dict[str, Any]) -> dict[str, Any]:
    """Sampled names are already constructor keywords."""
    return dict(sampled_params)


def register_with_zoo() -> None:
    """Make the algorithms of ``ZOO_ALGORITHMS`` known to rl_zoo3 (training, loading, plots and Optuna)."""
    import rl_zoo3
    import rl_zoo3.hyperparams_opt as hyperparams_opt

    for name, (algorithm, planner) in ZOO_ALGORITHMS.items():
        rl_zoo3.ALGOS[name] = algorithm
        hyperparams_opt.HYPERPARAMS_SAMPLER[name] = sampler_for(planner)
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

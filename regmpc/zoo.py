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

from regmpc.common.configs import shipped_config
from regmpc.common.extras import require_extra
from regmpc.common.parts import accepted_keywords
from regmpc.models import REGULARIZERS
from regmpc.pets import PETS
from regmpc.planning import planner_class, planner_names
from regmpc.regmpc import RegularizedMPC


def zoo_algorithms() -> dict[str, tuple[type[RegularizedMPC], str]]:
    """zoo algorithm -> (class, the planner its configs use): "regmpc" plans with CEM, "regmpc_<name>"
    with every other registered planner, "pets" is PETS with CEM."""
    algorithms: dict[str, tuple[type[RegularizedMPC], str]] = {"regmpc": (RegularizedMPC, "cem")}
    algorithms.update({f"regmpc_{name}": (RegularizedMPC, name) for name in planner_names() if name != "cem"})
    algorithms["pets"] = (PETS, "cem")
    return algorithms


ZOO_COMMANDS = ("train", "enjoy", "record-video", "plots")
NESTED = ("planner_kwargs", "regularizer_kwargs")
_trial_config: dict[str, Any] = {}  # the hyperparameters of the trial being sampled (see register_with_zoo)


class _Prefixed:
    """An Optuna trial whose parameter names get ``prefix`` (so a planner names its own settings)."""

    def __init__(self, trial: Any, prefix: str) -> None:
        self.trial, self.prefix = trial, prefix

    def __getattr__(self, method: str) -> Any:
        suggest = getattr(self.trial, method)
        return lambda name, *args, **kwargs: suggest(f"{self.prefix}{name}", *args, **kwargs)


def sample_regmpc_params(trial: Any, n_actions: int, n_envs: int, additional_args: dict) -> dict[str, Any]:
    """Optuna search space over the settings the paper found most important (penalty weight, DAE
    noise) plus horizon, training epochs and the planner's own (its ``sample_settings``). The
    config's ``planner_kwargs`` and ``regularizer_kwargs`` are kept, the sampled keys replaced."""
    config = additional_args.get("config", _trial_config)
    planner = additional_args.get("planner", "cem")
    sampled: dict[str, Any] = {
        "reg_weight": trial.suggest_float("reg_weight", 1e-3, 3.0, log=True),
        "horizon": trial.suggest_categorical("horizon", [10, 15, 20, 30]),
        "model_epochs": trial.suggest_categorical("model_epochs", [5, 20, 50, 100, 200]),
    }
    regularizer = REGULARIZERS.get(config.get("regularizer", "dae"))
    if regularizer is not None and "noise_std" in accepted_keywords(regularizer):  # a denoiser
        sampled["regularizer_kwargs"] = {"noise_std": trial.suggest_float("dae_noise_std", 0.05, 0.5, log=True)}
    sampled["planner_kwargs"] = planner_class(planner).sample_settings(_Prefixed(trial, "planner_kwargs."))
    for key in NESTED:
        sampled[key] = {**(config.get(key) or {}), **sampled.get(key, {})}
    return sampled


def sampler_for(planner: str) -> Any:
    """The Optuna sampler rl_zoo3 calls for an algorithm that plans with ``planner``."""

    def sample(trial: Any, n_actions: int, n_envs: int, additional_args: dict) -> dict[str, Any]:
        return sample_regmpc_params(trial, n_actions, n_envs, {**additional_args, "planner": planner})

    return sample


def convert_regmpc_params(trial_params: dict[str, Any]) -> dict[str, Any]:
    """A trial's parameters as constructor keywords: ``planner_kwargs.<key>`` and ``dae_noise_std``
    go into their dicts."""
    params: dict[str, Any] = {}
    for name, value in trial_params.items():
        if name == "dae_noise_std":
            params.setdefault("regularizer_kwargs", {})["noise_std"] = value
        elif name.startswith("planner_kwargs."):
            params.setdefault("planner_kwargs", {})[name.split(".", 1)[1]] = value
        else:
            params[name] = value
    return params


def register_with_zoo() -> None:
    """Make the algorithms of :func:`zoo_algorithms` known to rl_zoo3 (training, loading, plots and Optuna)."""
    import rl_zoo3
    import rl_zoo3.hyperparams_opt as hyperparams_opt
    from rl_zoo3.exp_manager import ExperimentManager

    for name, (algorithm, planner) in zoo_algorithms().items():
        rl_zoo3.ALGOS[name] = algorithm
        hyperparams_opt.HYPERPARAMS_SAMPLER[name] = sampler_for(planner)
        hyperparams_opt.HYPERPARAMS_CONVERTER[name] = convert_regmpc_params  # type: ignore[assignment]
    if not getattr(ExperimentManager.objective, "keeps_config", False):
        # rl_zoo3 shallow-updates the config with a trial's samples; the sampler needs the config to
        # merge nested settings (planner_kwargs), and rl_zoo3 hands it nothing but the trial.
        objective = ExperimentManager.objective

        def objective_keeping_config(self: Any, trial: Any) -> float:
            _trial_config.clear()
            _trial_config.update(self._hyperparams)
            return objective(self, trial)

        objective_keeping_config.keeps_config = True  # type: ignore[attr-defined]
        ExperimentManager.objective = objective_keeping_config  # type: ignore[method-assign]


def with_shipped_config(arguments: list[str]) -> list[str]:
    """``arguments`` of ``zoo train`` with ``-conf <shipped YAML>`` added when they name none."""
    if any(argument in ("-conf", "--conf-file") or argument.startswith("--conf-file=") for argument in arguments):
        return arguments
    algo = next((arguments[i + 1] for i, a in enumerate(arguments[:-1]) if a == "--algo"), None)
    config = shipped_config(algo) if algo else None
    return [*arguments, "-conf", str(config)] if config is not None else arguments


def run_zoo(command: str, arguments: list[str]) -> None:
    """Run rl_zoo3's ``command`` (train, enjoy, record-video, plots) with ``arguments`` as its command
    line; ``train`` reads this package's shipped config for the algorithm unless ``-conf`` names one."""
    if command not in ZOO_COMMANDS:
        raise ValueError(f"Unknown zoo command {command!r}; choose one of {', '.join(ZOO_COMMANDS)}.")
    require_extra("rl_zoo3", "zoo", "regmpc zoo")
    if command == "train":
        arguments = with_shipped_config(arguments)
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
            try:
                all_plots()
            except IndexError as error:  # numpy's AxisError, from runs evaluated with one episode
                raise ValueError(
                    f"rl_zoo3's plots failed ({error}): it needs evaluations of at least 2 episodes (train with "
                    "--eval-episodes 2 or more); `regmpc plot curves` draws runs evaluated with one."
                ) from error
        else:
            runpy.run_module("rl_zoo3.record_video", run_name="__main__")
    finally:
        sys.argv = saved_argv

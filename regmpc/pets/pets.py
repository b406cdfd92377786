"""PETS (Chua et al. 2018) as a baseline beside RegularizedMPC: the same agent loop, models, planners
and rewards, configured as PETS is: a bootstrapped ensemble of probabilistic networks, particles
propagated by trajectory sampling, CEM, few epochs per episode, no regulariser (add one with
``regularizer="dae"`` to get the paper's Table 1 combinations)."""

from __future__ import annotations

from typing import Any

from stable_baselines3.common.type_aliases import GymEnv

from regmpc.regmpc import MPCPolicy, RegularizedMPC

ENSEMBLE_SIZE = 5


class PETS(RegularizedMPC):
    """Probabilistic ensembles with trajectory sampling.

    :param dynamics_kwargs: the ensemble's settings; ``ensemble_size`` defaults to PETS's 5
        networks, each trained on its own bootstrap resample.
    :param n_particles: particles per candidate sequence (PETS: 20).
    :param propagation: "ts_inf" (PETS's default), "ts1" or "expectation".
    :param model_epochs: passes over the data after every episode (PETS: 5).
    :param regularizer: "none" by default; "dae" or "gaussian" compose with the ensemble.

    Every other keyword is RegularizedMPC's.
    """

    @classmethod
    def config_name(cls, planner: str) -> str:
        return "pets" if planner == "cem" else f"pets_{planner}"

    def __init__(
        self,
        policy: str | type[MPCPolicy] | GymEnv = "MlpPolicy",
        env: GymEnv | str | None = None,
        dynamics_kwargs: dict[str, Any] | None = None,
        n_particles: int = 20,
        propagation: str = "ts_inf",
        model_epochs: int = 5,
        regularizer: str = "none",
        **kwargs: Any,
    ) -> None:
        if "ensemble_size" not in kwargs:  # 0.1's flat keyword, translated by RegularizedMPC
            dynamics_kwargs = {"ensemble_size": ENSEMBLE_SIZE, **(dynamics_kwargs or {})}
        super().__init__(
            policy,
            env,
            dynamics_kwargs=dynamics_kwargs,
            n_particles=n_particles,
            propagation=propagation,
            model_epochs=model_epochs,
            regularizer=regularizer,
            **kwargs,
        )

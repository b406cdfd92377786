"""Dynamics models and regularisers by name, each built from its ``*_kwargs`` with its own defaults."""

from __future__ import annotations

from typing import Any

from regmpc.common.parts import build_part
from regmpc.models.base import Dynamics
from regmpc.models.dae import DenoisingAutoencoder
from regmpc.models.dynamics import ProbabilisticDynamics
from regmpc.models.gaussian import GaussianDensity
from regmpc.models.gp import GaussianProcessDynamics
from regmpc.models.recurrent import RecurrentDynamics
from regmpc.models.regularizer import WindowRegularizer

DYNAMICS: dict[str, type[Dynamics]] = {
    "probabilistic": ProbabilisticDynamics,
    "recurrent": RecurrentDynamics,
    "gp": GaussianProcessDynamics,
}
REGULARIZERS: dict[str, type[WindowRegularizer] | None] = {
    "dae": DenoisingAutoencoder,
    "gaussian": GaussianDensity,
    "none": None,
}


def _named(table: dict[str, Any], kind: str, name: str) -> Any:
    if name not in table:
        raise ValueError(f"Unknown {kind} {name!r}; choose one of {', '.join(table)}.")
    return table[name]


def make_dynamics(
    name: str, obs_dim: int, act_dim: int, learn_reward: bool, dynamics_kwargs: dict[str, Any] | None
) -> Dynamics:
    """ "probabilistic": the paper's MLP of the state change (PETS's ensemble with ``ensemble_size``);
    "recurrent": an LSTM over the history (the reactor's model); "gp": Gaussian processes (PETS's GP-E)."""
    cls = _named(DYNAMICS, "dynamics", name)
    fixed = dict(obs_dim=obs_dim, act_dim=act_dim, learn_reward=learn_reward)
    return build_part(cls, f"dynamics_kwargs for dynamics={name!r}", dynamics_kwargs, **fixed)


def make_regularizer(
    name: str, obs_dim: int, act_dim: int, regularizer_kwargs: dict[str, Any] | None
) -> WindowRegularizer | None:
    """The regulariser called ``name``: "dae" (the paper's method), "gaussian" (its baseline) or "none"
    (no penalty: None; it ignores ``regularizer_kwargs``, so one configuration runs with and without
    its regulariser)."""
    cls = _named(REGULARIZERS, "regularizer", name)
    if cls is None:
        return None
    return build_part(
        cls, f"regularizer_kwargs for regularizer={name!r}", regularizer_kwargs, obs_dim=obs_dim, act_dim=act_dim
    )

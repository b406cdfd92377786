"""The policy's parts built from the constructor's settings: the dynamics model, the regulariser and
the planner, each chosen by name with a clear error for an unknown one."""

from __future__ import annotations

from collections.abc import Sequence

from torch import nn

from regmpc.models import DenoisingAutoencoder, GaussianDensity, ProbabilisticDynamics, WindowRegularizer
from regmpc.models.recurrent import RecurrentDynamics
from regmpc.planning import (
    PLANNERS,
    AdamPlanner,
    CEMPlanner,
    ICEMPlanner,
    MPPIPlanner,
    Planner,
    RandomShootingPlanner,
)

DYNAMICS = ("probabilistic", "recurrent")


def make_dynamics(
    name: str,
    obs_dim: int,
    act_dim: int,
    net_arch: Sequence[int],
    ensemble_size: int,
    learn_reward: bool,
    activation: type[nn.Module],
    recurrent_scaling: str,
) -> ProbabilisticDynamics | RecurrentDynamics:
    """ "probabilistic": the paper's MLP (``net_arch`` hidden widths); "recurrent": an LSTM with
    ``len(net_arch)`` layers of ``net_arch[0]`` units and a linear readout (the reactor's model)."""
    if name == "probabilistic":
        return ProbabilisticDynamics(obs_dim, act_dim, net_arch, ensemble_size, learn_reward, activation)
    if name != "recurrent":
        raise ValueError(f"Unknown dynamics {name!r}; choose one of {', '.join(DYNAMICS)}.")
    if ensemble_size != 1:
        raise ValueError(f"dynamics='recurrent' is a single network: ensemble_size must be 1, got {ensemble_size}.")
    if learn_reward:
        raise ValueError(
            "dynamics='recurrent' predicts the measurements only: pass reward_fn=(obs, action, next_obs) -> reward, "
            "or use an environment with a registered reward."
        )
    if len(set(net_arch)) != 1:
        raise ValueError(f"dynamics='recurrent' takes net_arch as layers of one width, e.g. [80], got {list(net_arch)}.")
    return RecurrentDynamics(obs_dim, act_dim, net_arch[0], len(net_arch), recurrent_scaling)


REGULARIZERS = ("dae", "gaussian", "none")
# Per-planner defaults for the shared keywords (None there): (iterations, population, elites).
PLANNER_DEFAULTS = {
    "cem": (5, 500, 50),
    "adam": (10, 500, 50),  # population and elites of the optional CEM iterations before Adam
    "mppi": (5, 500, 50),
    "random": (1, 500, 50),
    "icem": (3, 300, 10),
}


def make_regularizer(
    name: str,
    obs_dim: int,
    act_dim: int,
    window: int,
    hidden_sizes: Sequence[int],
    noise_std: float,
    stop_gradient: bool,
    activation: type[nn.Module],
) -> WindowRegularizer | None:
    if name == "dae":
        return DenoisingAutoencoder(obs_dim, act_dim, window, hidden_sizes, noise_std, stop_gradient, activation)
    if name == "gaussian":
        return GaussianDensity(obs_dim, act_dim, window)
    if name == "none":
        return None
    raise ValueError(f"Unknown regularizer {name!r}; choose one of {', '.join(REGULARIZERS)}.")


def make_planner(
    name: str,
    population_size: int | None,
    n_elites: int | None,
    iterations: int | None,
    cem_momentum: float,
    planner_lr: float,
    n_restarts: int,
    cem_init_iterations: int,
    mppi_temperature: float = 1.0,
    mppi_noise_std: float = 0.5,
    icem_beta: float = 2.0,
    icem_decay: float = 1.25,
    icem_keep_elites: float = 0.3,
) -> Planner:
    if name not in PLANNERS:
        raise ValueError(f"Unknown planner {name!r}; choose one of {', '.join(PLANNERS)}.")
    default_iterations, default_population, default_elites = PLANNER_DEFAULTS[name]
    iterations = default_iterations if iterations is None else iterations
    population_size = default_population if population_size is None else population_size
    n_elites = default_elites if n_elites is None else n_elites
    if name == "icem":
        return ICEMPlanner(population_size, n_elites, iterations, icem_beta, icem_decay, icem_keep_elites, cem_momentum)
    if name == "cem":
        return CEMPlanner(population_size, n_elites, iterations, cem_momentum)
    if name == "mppi":
        return MPPIPlanner(population_size, iterations, mppi_temperature, mppi_noise_std)
    if name == "random":
        return RandomShootingPlanner(population_size)
    cem = CEMPlanner(population_size, n_elites, max(cem_init_iterations, 1), cem_momentum)
    return AdamPlanner(planner_lr, iterations, n_restarts, cem_init_iterations, cem)

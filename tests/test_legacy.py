"""What regmpc 0.1 users wrote keeps working: archives it saved, its flat keywords, its zoo YAML."""

import json
import pathlib

import gymnasium as gym
import numpy as np
import pytest
import torch
import yaml

from regmpc import PETS, RegularizedMPC
from regmpc.planning import cem

DATA = pathlib.Path(__file__).parent / "data"
EXPECTED = json.loads((DATA / "regmpc_0.1_expected_actions.json").read_text())
OBS = np.array([[0.6, 0.8, -0.5], [-1.0, 0.0, 0.3]], dtype=np.float32)


def rejection_sampled_normal_(noise: torch.Tensor, generator: torch.Generator | None = None) -> torch.Tensor:
    return torch.nn.init.trunc_normal_(noise, 0.0, 1.0, -2.0, 2.0, generator=generator)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_archives_saved_by_0_1_load_and_plan_as_they_did(name, monkeypatch):
    # Saved by regmpc 0.1 (one of each planner, regulariser and model kind), with the actions that
    # version planned from OBS after torch.manual_seed(123): the same code path gives the same numbers.
    # CEM has drawn its noise by inverting the CDF since 0.4; with 0.1's sampler put back, its draws too.
    monkeypatch.setattr(cem, "truncated_normal_", rejection_sampled_normal_)
    cls = PETS if name.startswith("pets") else RegularizedMPC
    with pytest.raises(ValueError, match=r"pickled.*trusted=True"):
        cls.load(DATA / f"regmpc_0.1_{name}.zip")
    # seed=None: plan from torch's global generator, as 0.1 did (a seeded agent owns its generator)
    agent = cls.load(DATA / f"regmpc_0.1_{name}.zip", trusted=True, seed=None)
    torch.manual_seed(123)
    actions, _ = agent.predict(OBS, deterministic=True)
    np.testing.assert_allclose(actions, np.array(EXPECTED[name]), atol=1e-6)
    assert not any(hasattr(agent, old) for old in ("planner_iterations", "icem_beta", "dae_window", "dae_epochs"))


OLD_AND_NEW = [
    (
        dict(planner="icem", population_size=60, n_elites=6, icem_beta=1.5, cem_momentum=0.2, dae_window=2, dae_epochs=3),
        dict(
            planner="icem",
            planner_kwargs=dict(population_size=60, n_elites=6, beta=1.5, momentum=0.2),
            regularizer_kwargs=dict(window=2),
            regularizer_epochs=3,
        ),
    ),
    (
        dict(
            planner="adam",
            planner_lr=0.05,
            population_size=32,
            n_elites=4,
            cem_init_iterations=2,
            policy_kwargs=dict(net_arch=[16]),
        ),
        dict(
            planner="adam",
            planner_kwargs=dict(learning_rate=0.05, cem_init_iterations=2, cem_kwargs=dict(population_size=32, n_elites=4)),
            dynamics_kwargs=dict(hidden_sizes=[16]),
            regularizer_kwargs=dict(hidden_sizes=[16]),
        ),
    ),
    (
        dict(dynamics="recurrent", recurrent_window=12, recurrent_scaling="standard", regularizer="gaussian", dae_window=3),
        dict(
            dynamics="recurrent",
            dynamics_kwargs=dict(window=12, scaling="standard"),
            regularizer="gaussian",
            regularizer_kwargs=dict(window=3),
        ),
    ),
]


@pytest.mark.parametrize("old, new", OLD_AND_NEW)
def test_flat_0_1_keywords_are_translated_with_a_deprecation_warning(old, new):
    with pytest.warns(DeprecationWarning, match="deprecated: pass planner_kwargs"):
        translated = RegularizedMPC("Pendulum-v1", horizon=15, **old)
    current = RegularizedMPC("Pendulum-v1", horizon=15, **new)
    assert translated.policy.settings == current.policy.settings
    assert planner_state(translated.policy.planner) == planner_state(current.policy.planner)


def planner_state(planner) -> dict:
    return {key: vars(value) if hasattr(value, "plan") else value for key, value in vars(planner).items()}


@pytest.mark.parametrize("cls", [RegularizedMPC, PETS])
def test_the_deprecation_warning_points_at_the_callers_line(cls):
    import warnings

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        cls("Pendulum-v1", population_size=40, n_elites=4)  # a user's script: Python shows it when this is __main__
    (warning,) = [w for w in caught if issubclass(w.category, DeprecationWarning)]
    assert warning.filename == __file__


def test_pets_0_1_keywords():
    with pytest.warns(DeprecationWarning):
        agent = PETS("Pendulum-v1", ensemble_size=3, n_particles=6, population_size=40, n_elites=4)
    assert agent.policy.dynamics.ensemble_size == 3 and agent.policy.planner.population_size == 40


ZOO_0_1 = """
regmpc/Reacher7DoF-v0:
  n_timesteps: !!float 1.5e4
  policy: MlpPolicy
  planner: adam
  horizon: 25
  planner_iterations: 5
  planner_lr: 1.0
  cem_init_iterations: 2
  population_size: 400
  n_elites: 40
  model_epochs: 300
  reg_weight: 0.01
  dae_noise_std: 0.1
"""


def test_a_0_1_zoo_entry_builds_the_agent_the_shipped_one_does():
    from regmpc.common.configs import ZOO_ONLY_KEYS

    old = {key: value for key, value in yaml.safe_load(ZOO_0_1)["regmpc/Reacher7DoF-v0"].items() if key not in ZOO_ONLY_KEYS}
    shipped = yaml.safe_load((DATA.parent.parent / "zoo_configs" / "regmpc_adam.yml").read_text())["regmpc/Reacher7DoF-v0"]
    new = {key: value for key, value in shipped.items() if key not in ZOO_ONLY_KEYS}
    with pytest.warns(DeprecationWarning):
        from_old = RegularizedMPC(gym.make("regmpc/Reacher7DoF-v0"), **old, _init_setup_model=False)
    from_new = RegularizedMPC(gym.make("regmpc/Reacher7DoF-v0"), **new, _init_setup_model=False)
    for key in ("planner", "planner_kwargs", "regularizer_kwargs", "horizon", "model_epochs", "reg_weight"):
        assert getattr(from_old, key) == getattr(from_new, key), key

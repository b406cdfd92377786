"""Tuned settings from one line: ``from_config`` builds the shipped zoo entry for an id and planner,
and a bare constructor on an id with a shipped entry says once how to get it."""

import logging

import pytest
from stable_baselines3.common.noise import NormalActionNoise

import regmpc.regmpc.shipped as shipped_module
from regmpc import PETS, RegularizedMPC
from regmpc.common.configs import config_settings, with_action_noise


def test_from_config_builds_the_shipped_entry_of_the_id_and_planner():
    agent = RegularizedMPC.from_config("HalfCheetah-v5", planner="adam")
    shipped = config_settings("regmpc_adam", "HalfCheetah-v5")
    assert agent.planner == "adam" and agent.horizon == shipped["horizon"] == 15
    assert agent.n_particles == 5 and agent.propagation == "ts_inf" and agent.dynamics_kwargs == {"ensemble_size": 5}
    assert agent.reward_origin["reward_fn"] == {"registered": "HalfCheetah-v5/upright-shaped"}
    assert agent.learning_starts == 1000 and agent.env_id == "HalfCheetah-v5"


def test_keywords_replace_the_shipped_settings_and_an_id_without_an_entry_gets_the_default():
    agent = RegularizedMPC.from_config("HalfCheetah-v5", planner="adam", horizon=10, reg_weight=0.5)
    assert agent.horizon == 10 and agent.reg_weight == 0.5 and agent.n_particles == 5
    pendulum = RegularizedMPC.from_config("Pendulum-v1")
    assert pendulum.planner == "cem" and pendulum.horizon == 15
    assert pendulum.planner_kwargs == {"population_size": 100, "n_elites": 10, "iterations": 3}


def test_a_planner_without_a_shipped_config_is_refused():
    with pytest.raises(ValueError, match=r"ships no PETS config for planner 'adam' \(no zoo_configs/pets_adam.yml\)"):
        PETS.from_config("Pendulum-v1", planner="adam")


def test_the_zoo_noise_keys_become_sb3_action_noise():
    settings = with_action_noise({"noise_type": "normal", "noise_std": 0.2, "horizon": 5}, 3)
    assert settings["horizon"] == 5 and "noise_type" not in settings and "noise_std" not in settings
    assert isinstance(settings["action_noise"], NormalActionNoise) and list(settings["action_noise"]._sigma) == [0.2] * 3


def test_a_bare_constructor_on_an_id_with_a_shipped_entry_says_once_how_to_get_it(monkeypatch, caplog):
    monkeypatch.setattr(shipped_module, "_HINTED", set())
    with caplog.at_level(logging.WARNING, logger="regmpc"):
        RegularizedMPC("HalfCheetah-v5")
        RegularizedMPC("HalfCheetah-v5")
        RegularizedMPC("HalfCheetah-v5", horizon=10)  # settings given: not bare
        RegularizedMPC.from_config("HalfCheetah-v5", planner="adam")
        RegularizedMPC("Pendulum-v1")  # no entry of its own
    said = [record.getMessage() for record in caplog.records]
    assert len(said) == 1, said
    assert "RegularizedMPC.from_config('HalfCheetah-v5', planner='cem') or" in said[0]
    assert "RegularizedMPC.from_config('HalfCheetah-v5', planner='adam')" in said[0]


def test_the_front_pages_first_example_builds_the_benchmarked_agent():
    import pathlib

    from regmpc.bench.grid import load_grid

    grid = pathlib.Path(__file__).parent.parent / "benchmarks" / "grids" / "halfcheetah.yml"
    benchmarked = next(spec for spec in load_grid(grid) if spec.agent == "adam_dae")  # the README's headline row
    readme = (pathlib.Path(__file__).parent.parent / "README.md").read_text()
    assert 'RegularizedMPC.from_config("HalfCheetah-v5", planner="adam")' in readme and "agent.learn(10_000" in readme
    assert benchmarked.timesteps == 10_000
    agent = RegularizedMPC.from_config("HalfCheetah-v5", planner="adam")
    for name, value in benchmarked.settings.items():
        if name != "reward_fn":
            assert getattr(agent, name) == value, name
    assert agent.reward_origin["reward_fn"] == {"registered": benchmarked.settings["reward_fn"]}

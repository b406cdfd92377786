"""fit_samples bounds each fit's work: passes fall as the data grows, the setting is saved, bad values refused;
train_freq fits mid-episode."""

import gymnasium as gym
import pytest
from stable_baselines3.common.env_util import make_vec_env

from regmpc import RegularizedMPC
from tests.helpers import TINY_AGENT, short_pendulum


def test_passes_fall_with_the_data_and_never_below_one():
    agent = RegularizedMPC("Pendulum-v1", **{**TINY_AGENT, "model_epochs": 50}, fit_samples=1000)
    assert [agent._passes(50, n) for n in (10, 20, 100, 999, 1000, 5000)] == [50, 50, 10, 1, 1, 1]
    assert RegularizedMPC("Pendulum-v1", **TINY_AGENT)._passes(50, 10**6) == 50  # None: no bound


def test_a_bounded_fit_makes_fewer_passes_of_both_model_and_regulariser(monkeypatch):
    agent = RegularizedMPC(short_pendulum(50), **{**TINY_AGENT, "model_epochs": 40}, regularizer_epochs=30, fit_samples=200)
    seen = []
    fit = agent.policy.fit

    def recording_fit(buffer, epochs, *args, regularizer_epochs=None, **kwargs):
        seen.append((buffer.size(), epochs, regularizer_epochs))
        return fit(buffer, epochs, *args, regularizer_epochs=regularizer_epochs, **kwargs)

    monkeypatch.setattr(agent.policy, "fit", recording_fit)
    agent.learn(100)  # two 50-step episodes: a fit after each
    assert seen == [(50, 4, 4), (100, 2, 2)]


def test_fit_samples_is_saved_and_checked(tmp_path):
    RegularizedMPC("Pendulum-v1", **TINY_AGENT, fit_samples=5000).save(tmp_path / "a")
    assert RegularizedMPC.load(tmp_path / "a.zip").fit_samples == 5000
    for bad in (0, 2.5, "100"):
        with pytest.raises(ValueError, match=r"fit_samples .* must be an integer in \[1, "):
            RegularizedMPC("Pendulum-v1", **TINY_AGENT, fit_samples=bad)


def test_train_freq_in_steps_fits_inside_an_episode_and_is_saved(monkeypatch, tmp_path):
    agent = RegularizedMPC(short_pendulum(50), **TINY_AGENT, train_freq=[20, "step"], learning_starts=20)  # YAML: a list
    seen = []
    fit = agent.policy.fit

    def recording_fit(buffer, *args, **kwargs):
        seen.append(buffer.size())
        return fit(buffer, *args, **kwargs)

    monkeypatch.setattr(agent.policy, "fit", recording_fit)
    agent.learn(100)
    assert seen == [20, 40, 60, 80, 100]  # every 20 steps, across the 50-step episodes' ends
    assert [row["ep_length"] for row in agent.episode_history] == [50, 50]  # fits inside an episode do not cut its row
    agent.save(tmp_path / "a")
    assert _freq(RegularizedMPC.load(tmp_path / "a.zip")) == (20, "step")
    assert _freq(RegularizedMPC.load(tmp_path / "a.zip", train_freq=(1, "episode"))) == (1, "episode")  # given to load
    assert _freq(RegularizedMPC("Pendulum-v1", **TINY_AGENT)) == (1, "episode")  # the default: the paper's


def test_train_freq_refuses_what_sb3_cannot_count():
    for bad in (0, 2.5, (5, "epoch"), (1, 2, 3)):
        with pytest.raises(ValueError, match="train_freq"):
            RegularizedMPC("Pendulum-v1", **TINY_AGENT, train_freq=bad)
    two_envs = make_vec_env(lambda: gym.make("Pendulum-v1", max_episode_steps=20), n_envs=2)
    with pytest.raises(ValueError, match="one environment only"):
        RegularizedMPC(two_envs, **TINY_AGENT, train_freq=(1, "episode"))
    assert _freq(RegularizedMPC(two_envs, **TINY_AGENT, train_freq=10)) == (10, "step")


def _freq(agent: RegularizedMPC) -> tuple[int, str]:
    return agent.train_freq.frequency, agent.train_freq.unit.value  # type: ignore[union-attr]

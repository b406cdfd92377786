"""fit_samples bounds each fit's work: passes fall as the data grows, the setting is saved, bad values refused."""

import pytest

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

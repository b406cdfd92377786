"""reg_weight_warmup and reg_weight_fade: the penalty weight of the first planned episodes rises to reg_weight,
and falls to 0 over the fade's fits; the settings are saved, bad values are refused, and without them every planned
episode has the whole weight."""

import pytest

from regmpc import RegularizedMPC
from tests.helpers import TINY_AGENT, short_pendulum


def weights_planned_with(agent: RegularizedMPC, steps: int, monkeypatch) -> list[float]:
    seen = []
    plan = agent.policy.plan

    def recording_plan(*args, **kwargs):
        weight = agent.policy.settings.reg_weight
        if not seen or seen[-1] != weight:
            seen.append(weight)
        return plan(*args, **kwargs)

    monkeypatch.setattr(agent.policy, "plan", recording_plan)
    agent.learn(steps)
    return seen


def test_the_weight_rises_over_the_warmup_episodes_then_stays(monkeypatch):
    agent = RegularizedMPC(short_pendulum(4), **TINY_AGENT, reg_weight=0.6, reg_weight_warmup=2)
    # A random episode, then planned episodes after fits 1, 2, 3 and 4: 1/3, 2/3, then the whole weight.
    assert weights_planned_with(agent, 20, monkeypatch) == pytest.approx([0.2, 0.4, 0.6])
    assert agent.reg_weight == 0.6 and agent.policy.settings.reg_weight == pytest.approx(0.6)


def test_without_a_warmup_every_planned_episode_has_the_whole_weight(monkeypatch):
    agent = RegularizedMPC(short_pendulum(4), **TINY_AGENT, reg_weight=0.6)
    assert weights_planned_with(agent, 12, monkeypatch) == [0.6]


def test_reg_weight_warmup_is_saved_and_checked(tmp_path):
    RegularizedMPC("Pendulum-v1", **TINY_AGENT, reg_weight_warmup=3).save(tmp_path / "a")
    loaded = RegularizedMPC.load(tmp_path / "a.zip")
    assert loaded.reg_weight_warmup == 3 and loaded.reg_weight == RegularizedMPC("Pendulum-v1", **TINY_AGENT).reg_weight
    for bad in (-1, 1.5, "2", None):
        with pytest.raises(ValueError, match=r"reg_weight_warmup must be an integer in \[0, "):
            RegularizedMPC("Pendulum-v1", **TINY_AGENT, reg_weight_warmup=bad)


def test_the_weight_fades_to_zero_between_the_fade_fits_then_stays_there(monkeypatch):
    agent = RegularizedMPC(short_pendulum(4), **TINY_AGENT, reg_weight=0.6, reg_weight_fade=(1, 3))
    # A random episode, then planned episodes after fits 1, 2, 3 and 4: the whole weight, half, then none.
    assert weights_planned_with(agent, 20, monkeypatch) == pytest.approx([0.6, 0.3, 0.0])
    assert agent.reg_weight == 0.6


def test_a_fade_multiplies_the_warmup(monkeypatch):
    agent = RegularizedMPC(short_pendulum(4), **TINY_AGENT, reg_weight=0.6, reg_weight_warmup=1, reg_weight_fade=[2, 4])
    # Fits 1-4: the ramp 1/2, 1, 1, 1 times the fade 1, 1, 1/2, 0.
    assert weights_planned_with(agent, 20, monkeypatch) == pytest.approx([0.3, 0.6, 0.3, 0.0])


def test_reg_weight_fade_is_saved_and_checked(tmp_path):
    RegularizedMPC("Pendulum-v1", **TINY_AGENT, reg_weight_fade=[10, 20]).save(tmp_path / "a")
    assert RegularizedMPC.load(tmp_path / "a.zip").reg_weight_fade == (10, 20)
    for bad in ((3, 3), (4, 2), (-1, 2), (1, 2, 3), (1.5, 2), "12", 5, (0, 10**7)):
        with pytest.raises(ValueError, match=r"reg_weight_fade must be None or \(first, last\): two fits"):
            RegularizedMPC("Pendulum-v1", **TINY_AGENT, reg_weight_fade=bad)


def test_a_loaded_agent_plans_with_the_weight_its_fits_had_reached(tmp_path, monkeypatch):
    agent = RegularizedMPC(short_pendulum(4), **TINY_AGENT, reg_weight=0.6, reg_weight_fade=(1, 3))
    weights_planned_with(agent, 12, monkeypatch)  # a random episode and two planned ones: two fits, then a third
    assert agent.n_model_fits == 3 and agent.policy.settings.reg_weight == pytest.approx(0.0)
    agent.save(tmp_path / "a")
    loaded = RegularizedMPC.load(tmp_path / "a.zip")
    assert loaded.reg_weight == 0.6 and loaded.policy.settings.reg_weight == pytest.approx(0.0)

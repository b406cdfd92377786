"""A planning setting changed on a built agent takes effect at the next plan, or is refused with what can change."""

import numpy as np
import pytest

from regmpc import RegularizedMPC
from tests.helpers import TINY_AGENT


@pytest.fixture()
def agent():
    return RegularizedMPC("Pendulum-v1", **{**TINY_AGENT, "n_particles": 2}, seed=0)


def test_a_changed_penalty_weight_reaches_the_policy_and_changes_the_plan(agent):
    agent.learn(60)  # a fitted model and DAE, so the penalty is not zero
    obs = agent.env.reset()
    before = agent.predict(obs, deterministic=True)[0]
    agent.reg_weight = 1000.0
    assert agent.policy.settings.reg_weight == 1000.0 and agent.reg_weight == 1000.0
    after = agent.predict(obs, deterministic=True)[0]
    assert not np.allclose(before, after)
    agent.reg_weight = TINY_AGENT.get("reg_weight", 0.1)
    np.testing.assert_allclose(agent.predict(obs, deterministic=True)[0], before)


def test_particles_and_propagation_change_and_are_checked_as_at_construction(agent):
    agent.n_particles, agent.propagation = 3, "ts1"
    assert (agent.policy.settings.n_particles, agent.policy.settings.propagation) == (3, "ts1")
    with pytest.raises(ValueError, match="n_particles"):
        agent.n_particles = 0
    assert agent.n_particles == 3 and agent.policy.settings.n_particles == 3  # a refused change leaves both as they were


FIXED = [("horizon", 9), ("planner", "adam"), ("regularizer", "none"), ("dynamics_kwargs", {})]


@pytest.mark.parametrize("name, value", FIXED)
def test_what_the_built_networks_or_plan_state_depend_on_is_refused(agent, name, value):
    before = getattr(agent, name)
    with pytest.raises(ValueError, match=f"{name} cannot change once the policy is built.*reg_weight"):
        setattr(agent, name, value)
    assert getattr(agent, name) == before


def test_setting_the_same_value_again_is_no_change(agent):
    agent.horizon = agent.horizon
    agent.planner = str(agent.planner)


def test_before_the_policy_is_built_every_setting_can_be_set():
    agent = RegularizedMPC("Pendulum-v1", **TINY_AGENT, _init_setup_model=False)
    agent.horizon = 7
    agent._setup_model()
    assert agent.policy.settings.horizon == 7

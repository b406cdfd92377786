"""`regmpc plot optimisation` (the paper's Fig. 3): per iteration, the best candidate's imagined
return is the model's, its real return the simulator's from the same state."""

import copy
import json

import gymnasium as gym
import numpy as np
import pytest
import torch

from regmpc import RegularizedMPC
from regmpc.app.cli import main
from regmpc.app.optimisation_plot import play_to, shipped_planners, trace_optimisation
from regmpc.app.plots import execute_open_loop
from tests.helpers import small_planner, tiny_networks

SHORT = dict(horizon=5, model_epochs=3, batch_size=32, learning_starts=50, **tiny_networks([16]))


@pytest.fixture(scope="module")
def agent():
    env = gym.make("Pendulum-v1", max_episode_steps=50)
    agent = RegularizedMPC(env, planner_kwargs=small_planner("cem"), **SHORT, seed=0)
    agent.learn(100)
    return agent


def test_each_iteration_is_scored_by_the_model_and_by_the_simulator_from_the_same_state(agent):
    planners = {"CEM": ("cem", {"population_size": 16, "n_elites": 4, "iterations": 3}), "Adam": ("adam", {"iterations": 3})}
    env = gym.make("Pendulum-v1")
    traces = trace_optimisation(agent, env, planners, step=5, seed=1)
    assert [(trace.planner, trace.regularised) for trace in traces] == [
        ("CEM", True),
        ("CEM", False),
        ("Adam", True),
        ("Adam", False),
    ]
    assert [len(trace.imagined) for trace in traces] == [3, 3, 4, 4]  # Adam also scores its start
    for trace in traces:
        assert np.isfinite(trace.imagined).all() and np.isfinite(trace.real).all()
    # Adam's first evaluation is of the same restarts with and without the penalty; its best by
    # imagined return alone is the unregularised run's.
    assert traces[3].imagined[0] >= traces[2].imagined[0] - 1e-5
    obs = torch.as_tensor(play_to(agent, env, 5, seed=1), dtype=torch.float32).reshape(1, -1)
    model_return = agent.policy.objective(obs, reg_weight=0.0)
    for trace in traces:
        for iteration in (0, -1):
            plan = trace.plans[iteration]
            _, info = model_return(torch.as_tensor(plan).reshape(1, 1, *plan.shape))
            assert trace.imagined[iteration] == pytest.approx(float(info["rewards"].sum()), rel=1e-4, abs=1e-4)
            state = copy.deepcopy(env)  # play_to left env at step 5 of the seeded episode
            real = np.nansum(execute_open_loop(state, agent.policy.unscale_action(plan)))
            assert trace.real[iteration] == pytest.approx(real)


def test_the_command_draws_and_writes_the_traces(agent, tmp_path, capsys):
    path = tmp_path / "agent.zip"
    agent.save(path)
    output, traces = tmp_path / "optimisation.png", tmp_path / "traces.json"
    args = ["plot", "optimisation", str(path), "--env", "Pendulum-v1", "--step", "3", "--iterations", "2"]
    assert main([*args, "-o", str(output), "--json", str(traces)]) == 0
    assert output.stat().st_size > 20_000 and "wrote" in capsys.readouterr().out
    written = json.loads(traces.read_text())
    assert [len(trace["real"]) for trace in written] == [2, 2, 3, 3]


def test_shipped_planners_take_the_configs_settings_and_the_iterations_asked_for():
    planners = shipped_planners("HalfCheetah-v5", 40)
    assert planners["CEM"] == ("cem", {"population_size": 200, "n_elites": 20, "iterations": 40})
    assert planners["Adam"] == ("adam", {"iterations": 40, "learning_rate": 0.1})
    with pytest.raises(ValueError, match="--iterations must be at least 1"):
        shipped_planners("HalfCheetah-v5", 0)


def test_an_agent_without_a_regulariser_is_refused():
    env = gym.make("Pendulum-v1", max_episode_steps=50)
    plain = RegularizedMPC(env, regularizer="none", **SHORT, seed=0)
    with pytest.raises(ValueError, match="no regulariser to compare against"):
        trace_optimisation(plain, env, {"CEM": ("cem", {})})

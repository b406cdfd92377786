import logging

import pytest
import torch

from regmpc.models import DenoisingAutoencoder, GaussianDensity, StatelessStep
from regmpc.planning import (
    AdamPlanner,
    CEMPlanner,
    ICEMPlanner,
    MPPIPlanner,
    RandomShootingPlanner,
    TrajectoryObjective,
    make_planner,
)
from regmpc.planning.mppi import mppi_weights

LOW, HIGH = -torch.ones(1), torch.ones(1)


def step_integrator(obs, action):
    return obs + action, None


integrator = StatelessStep(step_integrator)


def reach_two(obs, action, next_obs):
    return -((next_obs[:, 0] - 2.0) ** 2)


def _planners():
    return {
        "cem": CEMPlanner(population_size=400, n_elites=40, iterations=15),
        "adam": AdamPlanner(learning_rate=0.1, iterations=150, n_restarts=4),
        "adam+cem": AdamPlanner(learning_rate=0.1, iterations=100, n_restarts=2, cem_init_iterations=3),
    }


@pytest.mark.parametrize("name", list(_planners()))
def test_planner_finds_known_optimum_and_respects_bounds(name):
    # x' = x + a from x = 0, reward -(x' - 2)^2, |a| <= 1: the optimum is a = (1, 1, 0, 0, 0).
    objective = TrajectoryObjective(torch.zeros(3, 1), integrator, reach_two)
    plan, info = _planners()[name].plan(objective, torch.zeros(3, 5, 1), LOW, HIGH)
    assert plan.shape == (3, 5, 1)
    assert (plan >= -1).all() and (plan <= 1).all()
    returns, info_at_plan = objective(plan.unsqueeze(1))
    assert (returns > -1.0 - 0.05).all()  # the optimum's return is -1
    assert (plan[:, 0, 0] > 0.95).all()  # the first step must push against the bound
    assert (info_at_plan["observations"][:, 0, 2:, 0] - 2.0).abs().max() < 0.25
    assert not info["failed"].any()


@pytest.mark.parametrize("name", ["cem", "adam"])
@pytest.mark.parametrize("regularizer_class", [DenoisingAutoencoder, GaussianDensity])
def test_regularised_optimum_moves_toward_the_data(name, regularizer_class):
    # The data only ever saw small actions around x = 0; the reward wants large ones.
    kwargs = {"hidden_sizes": (32, 32), "noise_std": 0.3} if regularizer_class is DenoisingAutoencoder else {}
    regularizer = regularizer_class(1, 1, window=1, **kwargs)
    data = torch.cat([0.3 * torch.randn(3000, 1, 1), 0.1 * torch.randn(3000, 1, 1)], dim=-1)
    regularizer.fit(data, **({"epochs": 30, "batch_size": 128, "learning_rate": 3e-3} if kwargs else {}))

    def plan_with(weight):
        objective = TrajectoryObjective(torch.zeros(2, 1), integrator, reach_two, regularizer=regularizer, reg_weight=weight)
        torch.manual_seed(0)
        plan, _ = _planners()[name].plan(objective, torch.zeros(2, 3, 1), LOW, HIGH)
        return plan

    free, regularised = plan_with(0.0), plan_with(5.0)
    assert regularised.abs().mean() < 0.6 * free.abs().mean()


@pytest.mark.parametrize("name", ["cem", "adam"])
def test_non_finite_candidates_are_discarded(name):
    def objective(actions):
        returns = -((actions - 0.5) ** 2).sum((-1, -2))
        return torch.where(actions[..., 0, 0] > 0.8, torch.full_like(returns, float("nan")), returns), {}

    plan, info = _planners()[name].plan(objective, torch.zeros(2, 4, 1), LOW, HIGH)
    assert torch.isfinite(plan).all()
    assert (plan - 0.5).abs().max() < 0.1
    assert not info["failed"].any()


@pytest.mark.parametrize("name", ["cem", "adam"])
def test_all_non_finite_falls_back_to_the_initial_plan(name, caplog):
    def objective(actions):
        return actions.sum((-1, -2)) * float("nan"), {}

    initial = torch.rand(2, 4, 1) * 2 - 1
    with caplog.at_level(logging.WARNING, logger="regmpc"):
        plan, info = _planners()[name].plan(objective, initial, LOW, HIGH)
    assert torch.equal(plan, initial)
    assert info["failed"].all()
    assert "previous plan" in caplog.text


def test_imagined_termination_stops_rewards():
    def alive_bonus(obs, action, next_obs):
        return torch.ones(obs.shape[0])

    def above_one(obs, action, next_obs):
        return next_obs[:, 0] > 1.0

    objective = TrajectoryObjective(torch.zeros(1, 1), integrator, alive_bonus, above_one)
    actions = torch.full((1, 1, 5, 1), 0.4)  # x = 0.4, 0.8, 1.2 (terminates on the third step)
    returns, info = objective(actions)
    assert returns.item() == pytest.approx(3.0)
    assert info["rewards"][0, 0].tolist() == [1.0, 1.0, 1.0, 0.0, 0.0]


def test_objective_uses_env_units_for_the_reward():
    def control_cost(obs, action, next_obs):
        return -action[:, 0]

    objective = TrajectoryObjective(torch.zeros(1, 1), integrator, control_cost, unscale_action=lambda a: 10 * a)
    returns, _ = objective(torch.full((1, 1, 2, 1), 0.5))
    assert returns.item() == pytest.approx(-10.0)


def test_bad_planner_settings_are_rejected():
    with pytest.raises(ValueError, match="n_elites"):
        CEMPlanner(population_size=10, n_elites=20)
    with pytest.raises(ValueError, match="learning_rate"):
        AdamPlanner(learning_rate=0.0)
    with pytest.raises(ValueError, match="restart_scale"):
        AdamPlanner(restart_scale=0.0)


@pytest.mark.parametrize("scale", [1.0, 0.1])
def test_adams_random_restarts_start_within_restart_scale_of_the_middle(scale):
    starts = []

    def record_first_call(actions):  # (problems, restarts, H, A); scored by the negative squared action
        if not starts:
            starts.append(actions.detach().clone())
        return -(actions**2).sum(dim=(-2, -1)), {}

    low, high = torch.tensor([0.0, -4.0]), torch.tensor([2.0, 4.0])
    warm_start = torch.full((3, 6, 2), 1.0)
    AdamPlanner(iterations=1, n_restarts=50, restart_scale=scale).plan(record_first_call, warm_start, low, high)
    random = starts[0][:, 1:] - (low + high) / 2
    half_width = (high - low) / 2
    assert (random.abs() <= scale * half_width).all()
    assert (random.abs().amax(dim=(0, 1, 2)) > 0.9 * scale * half_width).all()  # spread over the whole scaled box
    assert torch.equal(starts[0][:, 0], warm_start)


def test_mppi_weights_are_the_softmax_of_returns_at_the_temperature():
    returns = torch.tensor([[1.0, 2.0, float("nan"), 0.5]])
    weights = mppi_weights(returns, temperature=0.5)
    finite = torch.tensor([1.0, 2.0, 0.5])
    expected = torch.exp(finite / 0.5) / torch.exp(finite / 0.5).sum()
    torch.testing.assert_close(weights[0, [0, 1, 3]], expected)
    assert weights[0, 2] == 0.0


@pytest.mark.parametrize(
    "planner, worst_return",
    [
        (MPPIPlanner(population_size=500, iterations=15, temperature=0.05, noise_std=0.3), -1.1),
        (RandomShootingPlanner(20000), -2.0),
    ],
    ids=["mppi", "random"],
)
def test_mppi_and_random_shooting_approach_the_optimum_within_bounds(planner, worst_return):
    objective = TrajectoryObjective(torch.zeros(2, 1), integrator, reach_two)
    plan, info = planner.plan(objective, torch.zeros(2, 5, 1), LOW, HIGH)
    assert (plan >= -1).all() and (plan <= 1).all() and not info["failed"].any()
    returns, _ = objective(plan.unsqueeze(1))
    assert (returns > worst_return).all()  # the optimum is -1; doing nothing scores -20


@pytest.mark.parametrize(
    "planner", [MPPIPlanner(100, 3), RandomShootingPlanner(100), ICEMPlanner(50, 5)], ids=["mppi", "random", "icem"]
)
def test_sampling_planners_survive_non_finite_candidates(planner, caplog):
    initial = torch.rand(2, 4, 1) * 2 - 1

    def all_nan(actions):
        return torch.full(actions.shape[:2], float("nan")), {}

    with caplog.at_level(logging.WARNING, logger="regmpc"):
        plan, info = planner.plan(all_nan, initial, LOW, HIGH)
    assert torch.equal(plan, initial) and info["failed"].all()
    assert "previous plan" in caplog.text

    def half_nan(actions):
        returns = -((actions - 0.5) ** 2).sum((-1, -2))
        return torch.where(actions[..., 0, 0] > 0.8, torch.full_like(returns, float("nan")), returns), {}

    plan, info = planner.plan(half_nan, torch.zeros(2, 4, 1), LOW, HIGH)
    assert torch.isfinite(plan).all() and not info["failed"].any()
    assert (plan[:, 0, 0] <= 0.8).all()  # built from finite candidates only


def test_cems_noise_is_the_standard_normal_truncated_at_two_and_follows_the_generator():
    from regmpc.planning.cem import truncated_normal_

    draws = truncated_normal_(torch.empty(200_000), torch.Generator().manual_seed(0))
    assert draws.abs().max() <= 2.0
    # The standard normal truncated to [-2, 2]: mean 0, variance 1 - 4 phi(2) / (2 Phi(2) - 1) = 0.7737.
    assert abs(float(draws.mean())) < 0.005 and abs(float(draws.var()) - 0.7737) < 0.005
    inside_one = float((draws.abs() < 1).float().mean())
    assert abs(inside_one - 0.6827 / 0.9545) < 0.005
    again = truncated_normal_(torch.empty(200_000), torch.Generator().manual_seed(0))
    assert torch.equal(draws, again)


def test_cems_iterations_never_read_a_value_back_from_the_device(monkeypatch):
    # Meta tensors have shapes but no values: any host read (float(), .item(), bool()) inside the
    # iterations raises. The check for failed rows after them is the planning step's one read.
    from regmpc.planning import cem

    monkeypatch.setattr(cem, "fall_back_where_failed", lambda plan, initial, failed: (plan, failed))
    low, high = -torch.ones(2, device="meta"), torch.ones(2, device="meta")
    planner = CEMPlanner(population_size=20, n_elites=4, iterations=3)
    plan, info = planner.plan(lambda a: (-(a**2).sum((-1, -2)), {}), torch.zeros(1, 5, 2, device="meta"), low, high)
    assert plan.device.type == "meta" and info["iteration_best"].shape == (3, 1)  # no early stop off the CPU


@pytest.mark.parametrize("planner", ["cem", "icem"])
def test_elites_as_many_as_the_population_are_refused(planner):
    with pytest.raises(ValueError, match=r"1 <= n_elites < population_size \(elites as many as the population would select"):
        make_planner(planner, dict(population_size=10, n_elites=10))


def test_cem_executing_its_best_sample_plans_a_candidate_it_scored_and_no_worse_than_any_iteration():
    objective = TrajectoryObjective(torch.zeros(3, 1), integrator, reach_two)
    generator = torch.Generator().manual_seed(0)
    planner = CEMPlanner(population_size=64, n_elites=8, iterations=3, execute="best")
    plan, info = planner.plan(objective, torch.zeros(3, 5, 1), LOW, HIGH, generator=generator)
    returns, _ = objective(plan.unsqueeze(1))
    torch.testing.assert_close(returns[:, 0], info["iteration_best"].max(dim=0).values)
    with pytest.raises(ValueError, match='executes "mean" or "best"'):
        CEMPlanner(execute="median")

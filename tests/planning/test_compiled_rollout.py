"""planning_compile: the compiled rollout scores and differentiates as the eager one does, with the same
drawn noise; where compiling fails it warns once and plans eagerly."""

import shutil
import warnings

import pytest
import torch

import regmpc.planning.objective as objective_module
from regmpc import RegularizedMPC
from regmpc.models import ProbabilisticDynamics, StatelessStep
from regmpc.models.dae import DenoisingAutoencoder
from regmpc.models.propagation import ParticleStep
from regmpc.planning.objective import ParticleObjective, TrajectoryObjective
from tests.helpers import TINY_AGENT


def objective(compile: bool, seed: int, reg_weight: float = 0.5) -> ParticleObjective:
    torch.manual_seed(0)
    model = ProbabilisticDynamics(3, 2, hidden_sizes=(16, 16), ensemble_size=2)
    dae = DenoisingAutoencoder(3, 2, hidden_sizes=(16,))
    generator = torch.Generator().manual_seed(seed)
    inner = TrajectoryObjective(
        torch.randn(1, 3),
        StatelessStep(ParticleStep(model, "ts_inf", 2, generator)),
        reward_fn=lambda obs, action, next_obs: -(next_obs**2).sum(-1) - 0.1 * (action**2).sum(-1),
        regularizer=dae,
        reg_weight=reg_weight,
        compile=compile,
    )
    return ParticleObjective(inner, 2)


def scores_and_gradient(score, actions: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    actions = actions.detach().requires_grad_(True)
    with torch.enable_grad():
        returns = score(actions)[0]
        (gradient,) = torch.autograd.grad(returns.sum(), actions)
    return returns.detach(), gradient


def test_the_compiled_rollout_gives_the_eager_returns_and_gradients(monkeypatch):
    monkeypatch.setattr(objective_module, "_COMPILED", {})
    actions = torch.rand(1, 3, 4, 2) * 2 - 1
    eager, compiled = objective(False, seed=7), objective(True, seed=7)
    for _ in range(2):  # the second call reuses the compiled graph with fresh noise, as the eager one draws it
        expected, expected_gradient = scores_and_gradient(eager, actions)
        got, gradient = scores_and_gradient(compiled, actions)
        torch.testing.assert_close(got, expected, rtol=1e-4, atol=1e-5)
        torch.testing.assert_close(gradient, expected_gradient, rtol=1e-4, atol=1e-5)
    if shutil.which("c++") or shutil.which("g++"):  # inductor's CPU kernels need one; without it the eager fallback ran
        assert "failed" not in objective_module._COMPILED
    with torch.no_grad():  # calls autograd does not record run eagerly, on the same draws
        torch.testing.assert_close(compiled(actions)[0], eager(actions)[0])


def test_a_new_penalty_weight_reuses_the_compiled_rollout(monkeypatch):
    # reg_weight_fade changes the weight after every fit: each new value must not compile the rollout again.
    monkeypatch.setattr(objective_module, "_COMPILED", {})
    actions = torch.rand(1, 3, 4, 2) * 2 - 1
    scores_and_gradient(objective(True, seed=7, reg_weight=0.5), actions)
    with torch._dynamo.config.patch(error_on_recompile=True):
        for weight in (0.4, 0.3, 0.05):
            got, gradient = scores_and_gradient(objective(True, seed=7, reg_weight=weight), actions)
            expected, expected_gradient = scores_and_gradient(objective(False, seed=7, reg_weight=weight), actions)
            torch.testing.assert_close(got, expected, rtol=1e-4, atol=1e-5)
            torch.testing.assert_close(gradient, expected_gradient, rtol=1e-4, atol=1e-5)
    assert "failed" not in objective_module._COMPILED or not (shutil.which("c++") or shutil.which("g++"))


def test_a_failed_compilation_warns_once_and_plans_eagerly(monkeypatch):
    def broken_compile(function, **kwargs):
        def compiled(*args):
            raise RuntimeError("no C++ compiler")

        return compiled

    monkeypatch.setattr(objective_module, "_COMPILED", {})
    monkeypatch.setattr(torch, "compile", broken_compile)
    actions = torch.rand(1, 3, 4, 2) * 2 - 1
    eager, compiled = objective(False, seed=1), objective(True, seed=1)
    with pytest.warns(RuntimeWarning, match="compiling the planning rollout failed; planning eagerly .*no C.. compiler"):
        got = scores_and_gradient(compiled, actions)
    torch.testing.assert_close(got, scores_and_gradient(eager, actions))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        scores_and_gradient(compiled, actions)  # no second warning


def test_planning_compile_is_checked_and_saved(tmp_path):
    with pytest.raises(ValueError, match="planning_compile must be True or False, got 'yes'"):
        RegularizedMPC("Pendulum-v1", **TINY_AGENT, planning_compile="yes")
    RegularizedMPC("Pendulum-v1", **TINY_AGENT, planning_compile=True).save(tmp_path / "agent.zip")
    assert RegularizedMPC.load(tmp_path / "agent.zip").planning_compile is True


def test_adam_scores_its_last_iterate_recorded_only_for_an_objective_that_compiles_recorded_calls():
    from regmpc.planning.gradient import projected_adam

    assert objective(True, seed=0).compiles_recorded_calls and not objective(False, seed=0).compiles_recorded_calls
    recorded = []

    def score(actions: torch.Tensor) -> torch.Tensor:
        recorded.append(torch.is_grad_enabled())
        return -((actions - 0.3) ** 2).sum((-2, -1))

    start, low, high = torch.zeros(2, 3, 4, 1), -torch.ones(1), torch.ones(1)
    results = {}
    for record_last in (False, True):
        recorded.clear()
        results[record_last] = projected_adam(score, start, low, high, 5, 0.1, record_last=record_last)
        assert recorded == [True] * 5 + [record_last]
    for plain, recorded_last in zip(results[False], results[True]):
        assert torch.equal(plain, recorded_last)

import torch

from regmpc.models import ProbabilisticDynamics
from regmpc.models.propagation import ParticleStep


def _nonlinear_system(n: int) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    obs = torch.rand(n, 2) * 4 - 2
    act = torch.rand(n, 1) * 2 - 1
    next_obs = torch.stack([obs[:, 0] + 0.3 * torch.sin(obs[:, 1]) * act[:, 0], obs[:, 1] * 0.9 + 0.2 * obs[:, 0] ** 2], dim=1)
    return obs, act, next_obs


def test_model_fits_known_nonlinear_system():
    obs, act, next_obs = _nonlinear_system(3000)
    model = ProbabilisticDynamics(2, 1, hidden_sizes=(64, 64))
    metrics = model.fit(obs, act, next_obs, epochs=60, batch_size=128, learning_rate=3e-3)
    test_obs, test_act, test_next = _nonlinear_system(500)
    with torch.no_grad():
        predicted, reward = model(test_obs, test_act)
    assert reward is None
    change_variance = (test_next - test_obs).var(0).mean()
    assert ((predicted - test_next) ** 2).mean() < 0.02 * change_variance
    assert metrics["val_mse"] < 0.05
    assert torch.isfinite(torch.tensor(metrics["nll"]))


def test_untrained_model_predicts_finite_states_of_the_right_shape():
    model = ProbabilisticDynamics(3, 2, hidden_sizes=(16,))
    obs = torch.randn(7, 3)
    next_obs, _ = model(obs, torch.zeros(7, 2))
    assert next_obs.shape == (7, 3)
    assert torch.isfinite(next_obs).all()


def test_learned_reward_and_ensemble_shapes():
    obs, act, next_obs = _nonlinear_system(400)
    reward = -(obs**2).sum(-1)
    model = ProbabilisticDynamics(2, 1, hidden_sizes=(32, 32), ensemble_size=3, learn_reward=True)
    model.fit(obs, act, next_obs, reward, epochs=40, batch_size=64, learning_rate=3e-3)
    with torch.no_grad():
        predicted, predicted_reward = model(obs[:5], act[:5])
        per_member, member_reward = model(obs[:5].expand(3, -1, -1), act[:5].expand(3, -1, -1))
    assert predicted.shape == (3, 5, 2) and predicted_reward is not None and predicted_reward.shape == (3, 5)
    assert per_member.shape == (3, 5, 2) and member_reward is not None
    assert torch.allclose(predicted, per_member)
    assert (predicted_reward - reward[:5]).abs().mean() < 0.3 * reward.abs().mean()
    # Bootstrapped members see different data, so they disagree somewhere.
    assert (predicted[0] - predicted[1]).abs().max() > 1e-4


def test_log_variance_stays_within_learned_bounds():
    model = ProbabilisticDynamics(2, 1, hidden_sizes=(8,))
    inputs = torch.randn(1, 50, 3) * 100
    _, logvar = model.normalized_outputs(inputs)
    # Soft bounds (PETS): a softplus past the bound, so at most a hair beyond it.
    assert (logvar <= model.max_logvar + 1e-3).all() and (logvar >= model.min_logvar - 1e-3).all()


def test_learning_a_reward_without_rewards_is_an_error():
    model = ProbabilisticDynamics(2, 1, hidden_sizes=(8,), learn_reward=True)
    obs, act, next_obs = _nonlinear_system(20)
    try:
        model.fit(obs, act, next_obs, epochs=1)
    except ValueError as error:
        assert "reward" in str(error)
    else:
        raise AssertionError("fit without rewards should fail for a reward-learning model")


def test_planning_step_equals_the_mean_prediction():
    obs, act, next_obs = _nonlinear_system(300)
    for ensemble_size, learn_reward in ((1, False), (1, True), (3, True)):
        model = ProbabilisticDynamics(2, 1, hidden_sizes=(16, 16), ensemble_size=ensemble_size, learn_reward=learn_reward)
        model.fit(obs * 3 + 1, act, next_obs * 3 + 1, -(obs**2).sum(-1), epochs=2, batch_size=64)
        step = model.mean_step()
        with torch.no_grad():
            expected, expected_reward = model(obs[:20] * 3 + 1, act[:20])
            actual, actual_reward = step(obs[:20] * 3 + 1, act[:20])
        torch.testing.assert_close(actual, expected, rtol=1e-4, atol=1e-4)
        if learn_reward:
            torch.testing.assert_close(actual_reward, expected_reward, rtol=1e-4, atol=1e-4)
        else:
            assert actual_reward is None


def test_planning_step_passes_gradients_to_actions_only():
    model = ProbabilisticDynamics(2, 1, hidden_sizes=(8,))
    action = torch.zeros(4, 1, requires_grad=True)
    next_obs, _ = model.mean_step()(torch.ones(4, 2), action)
    (gradient,) = torch.autograd.grad(next_obs.sum(), action)
    assert gradient.abs().sum() > 0
    assert all(p.grad is None for p in model.parameters())


def test_weight_decay_shrinks_the_weights():
    obs, act, next_obs = _nonlinear_system(500)
    fitted = {}
    for decay in (0.0, 0.1):
        torch.manual_seed(0)
        model = ProbabilisticDynamics(2, 1, hidden_sizes=(32,), weight_decay=decay)
        model.fit(obs, act, next_obs, epochs=5, batch_size=100, learning_rate=1e-2, generator=torch.Generator().manual_seed(1))
        fitted[decay] = model
    weight_norm = {decay: sum(float(w.norm()) for w in model.net.weights) for decay, model in fitted.items()}
    assert weight_norm[0.1] < 0.9 * weight_norm[0.0]


def test_weight_decay_must_be_a_non_negative_number():
    for bad in (-1e-4, float("nan"), "0.1", True):
        try:
            ProbabilisticDynamics(2, 1, weight_decay=bad)  # type: ignore[arg-type]
        except ValueError as error:
            assert "weight_decay must be a number >= 0" in str(error)
        else:
            raise AssertionError(f"weight_decay={bad!r} was accepted")


def test_a_feature_the_data_never_changed_stays_fixed_in_imagination():
    # A goal fixed within each of two episodes, as Reacher's: the network may output anything for its
    # change away from the data, but the model must not move it (a moved goal diverged rollouts to inf).
    obs, act, next_obs = _nonlinear_system(400)
    goal = torch.where(torch.arange(400) < 200, 0.100, 0.101)[:, None]
    model = ProbabilisticDynamics(3, 1, hidden_sizes=(16, 16), ensemble_size=2)
    model.fit(torch.cat([obs, goal], 1), act, torch.cat([next_obs, goal], 1), epochs=3, batch_size=64)
    start = torch.tensor([[0.5, -0.5, 0.9]])  # a goal hundreds of its spreads away from the data
    with torch.no_grad():
        predicted, _ = model(start, torch.zeros(1, 1))
        for step in (ParticleStep(model, "expectation", 1), ParticleStep(model, "ts_inf", 2)):
            state = start.expand(2, -1)
            for _ in range(25):
                state, _ = step(state, torch.zeros(2, 1))
            assert (state[:, 2] == 0.9).all()
    assert (predicted[:, 0, 2] == 0.9).all()


def test_an_input_the_data_barely_moved_does_not_blow_up_the_prediction_when_it_moves():
    # Pusher's object grazed in a random episode (spread 3e-6 m), then pushed a centimetre: divided by
    # its spread, that input is thousands of sigmas and the one-episode model's error reached 1e5-1e10.
    torch.manual_seed(0)
    obs, act, next_obs = _nonlinear_system(400)
    grazed = 0.45 + 3e-6 * torch.randn(400, 1)
    model = ProbabilisticDynamics(3, 1, hidden_sizes=(32, 32))
    model.fit(torch.cat([obs, grazed], 1), act, torch.cat([next_obs, grazed], 1), epochs=20, batch_size=64)
    start = torch.cat([obs[:50], torch.full((50, 1), 0.45)], 1)
    with torch.no_grad():
        at_data, _ = model(start, act[:50])
        pushed, _ = model(start + torch.tensor([0.0, 0.0, 0.01]), act[:50])
    assert (pushed[:, :2] - at_data[:, :2]).abs().max() < 0.1

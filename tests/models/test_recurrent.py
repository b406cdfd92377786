import torch

from regmpc.models.recurrent import RecurrentDynamics, RecurrentPlanningStep
from regmpc.planning import TrajectoryObjective


def _delayed_system(n: int, steps: int) -> tuple[torch.Tensor, torch.Tensor]:
    """x' = 0.9 x + 0.5 u(t - 2): the effect of a control shows two steps late, so the model needs memory."""
    controls = torch.rand(n, steps, 1) * 2 - 1
    states = torch.zeros(n, steps + 1, 1)
    for t in range(steps):
        states[:, t + 1] = 0.9 * states[:, t] + (0.5 * controls[:, t - 2] if t >= 2 else 0.0)
    return states, controls


def test_lstm_learns_a_delayed_system():
    states, controls = _delayed_system(160, 60)
    model = RecurrentDynamics(1, 1, [32], scaling="standard")
    metrics = model.fit(states, controls, epochs=25, window=30, batch_size=64, learning_rate=3e-3)
    assert metrics["val_mse"] < 0.05
    test_states, test_controls = _delayed_system(8, 60)
    with torch.no_grad():
        predicted = model.rollout(test_states[:, :11], test_controls[:, :10], test_controls[:, 10:40])
    error = ((predicted - test_states[:, 11:41]) ** 2).mean()
    assert error < 0.05 * test_states.var()


def test_step_matches_the_fused_lstm_and_derivative_scaling():
    model = RecurrentDynamics(3, 2, [8, 8])
    x = torch.randn(4, 1, 5)
    with torch.no_grad():
        output, _ = model.lstm(x)
        expected = x[:, 0, :3] + model.readout(output[:, 0])
        actual, _ = model.step_scaled(x[:, 0, :3], x[:, 0, 3:], None)
    torch.testing.assert_close(actual, expected)
    # A slow variable (small steps) and a fast one: derivative scaling equalises their step sizes.
    t = torch.arange(101.0)
    observations = torch.stack([100 * torch.sin(t / 50), torch.sin(t), torch.cos(t / 3)], -1).unsqueeze(0)
    model.fit_scaling(observations[:, :-1], torch.randn(1, 100, 2), observations[:, 1:])
    steps = (model.scale_obs(observations)[0, 1:] - model.scale_obs(observations)[0, :-1]).std(0)
    torch.testing.assert_close(steps, steps.mean().expand(3), rtol=1e-4, atol=1e-4)


def test_fit_on_windows_and_plan_from_a_warmed_up_state():
    states, controls = _delayed_system(160, 60)
    # Windows of 20 transitions, as a replay buffer's transition_windows cuts them.
    starts = torch.arange(0, 41, 10)
    index = starts[:, None] + torch.arange(20)
    windows = (states[:, index].flatten(0, 1), controls[:, index].flatten(0, 1), states[:, index + 1].flatten(0, 1))
    model = RecurrentDynamics(1, 1, [32], scaling="standard")
    metrics = model.fit_windows(*windows, epochs=25, batch_size=64, learning_rate=3e-3)
    assert metrics["val_mse"] < 0.05

    test_states, test_controls = _delayed_system(3, 30)
    history_obs, history_actions = test_states[:, :10], test_controls[:, :10]
    valid = torch.ones(3, 10, dtype=torch.bool)
    valid[1, :4] = False  # row 1 has a shorter history: its first four steps must not count
    state = model.warm_state(history_obs, history_actions, valid)
    step = RecurrentPlanningStep(model, state)
    future = test_controls[:, 10:20].unsqueeze(1).repeat(1, 2, 1, 1)  # two identical candidates per start
    objective = TrajectoryObjective(test_states[:, 10], step, reward_fn=lambda o, a, n: -(n[:, 0] ** 2))
    _, info = objective(future)
    with torch.no_grad():
        full = model.rollout(test_states[:, :11], test_controls[:, :10], test_controls[:, 10:20])
        short = model.rollout(test_states[1:2, 4:11], test_controls[1:2, 4:10], test_controls[1:2, 10:20])
    imagined = info["observations"][:, :, 1:]
    torch.testing.assert_close(imagined[:, 0], imagined[:, 1])
    torch.testing.assert_close(imagined[[0, 2], 0], full[[0, 2]], atol=1e-5, rtol=1e-4)
    torch.testing.assert_close(imagined[1, 0], short[0], atol=1e-5, rtol=1e-4)
    error = ((imagined[:, 0] - test_states[:, 11:21]) ** 2).mean()
    assert error < 0.05 * test_states.var()

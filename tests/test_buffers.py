import numpy as np
from gymnasium import spaces

from regmpc.common.buffers import EpisodeReplayBuffer


def _buffer(size: int, n_envs: int = 1) -> EpisodeReplayBuffer:
    obs_space = spaces.Box(-np.inf, np.inf, (2,), np.float32)
    act_space = spaces.Box(-1, 1, (1,), np.float32)
    return EpisodeReplayBuffer(size, obs_space, act_space, device="cpu", n_envs=n_envs, handle_timeout_termination=False)


def _fill(buffer: EpisodeReplayBuffer, episode_lengths: list[int], n_envs: int = 1) -> None:
    step = 0
    for episode, length in enumerate(episode_lengths):
        for t in range(length):
            obs = np.full((n_envs, 2), [episode, t], dtype=np.float32) + np.arange(n_envs)[:, None] * 1000
            done = np.full(n_envs, t == length - 1)
            buffer.add(obs, obs + 0.5, np.full((n_envs, 1), 0.1, np.float32), np.zeros(n_envs), done, [{}] * n_envs)
            step += 1


def _assert_windows_stay_in_episodes(windows: np.ndarray) -> None:
    episodes, times = windows[:, :, 0], windows[:, :, 1]
    assert (episodes == episodes[:, :1]).all(), "a window crosses an episode boundary"
    assert (np.diff(times, axis=1) == 1).all(), "window steps are not consecutive"


def test_windows_never_cross_episodes():
    buffer = _buffer(100)
    _fill(buffer, [5, 3, 7, 2])
    windows = buffer.windows(3).numpy()
    _assert_windows_stay_in_episodes(windows)
    assert len(windows) == (5 - 2) + (3 - 2) + (7 - 2) + 0
    assert windows.shape[1:] == (3, 3)


def test_windows_after_the_ring_buffer_wraps():
    buffer = _buffer(10)
    _fill(buffer, [6, 6, 6])  # 18 steps into 10 slots: the oldest kept step is mid-episode
    windows = buffer.windows(4).numpy()
    _assert_windows_stay_in_episodes(windows)
    # Kept: episode 1 steps 2..5 (one window) and episode 2 steps 0..5 (three windows).
    assert len(windows) == 1 + 3


def test_windows_per_env_column():
    buffer = _buffer(50, n_envs=2)
    _fill(buffer, [4, 4], n_envs=2)
    windows = buffer.windows(2).numpy()
    assert len(windows) == 2 * 2 * 3
    assert (np.abs(windows[:, 1, 0] - windows[:, 0, 0]) < 1).all()  # never mixes the two envs (offset 1000)


def test_transitions_are_chronological_and_complete():
    buffer = _buffer(10)
    _fill(buffer, [6, 6])
    data = buffer.transitions()
    assert data["observations"].shape == (10, 2)
    assert data["next_observations"].shape == (10, 2) and data["actions"].shape == (10, 1)
    np.testing.assert_allclose(data["observations"][:, 1].numpy(), [2, 3, 4, 5, 0, 1, 2, 3, 4, 5])
    assert data["dones"].sum() == 2

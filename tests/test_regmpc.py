"""RegularizedMPC as a Stable-Baselines3 user meets it."""

import logging
import subprocess
import sys
import zipfile

import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3 import SAC
from stable_baselines3.common.callbacks import CheckpointCallback, EvalCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.logger import KVWriter, Logger
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv

from regmpc import MPCPolicy, RegularizedMPC
from tests.helpers import small_planner, tiny_networks


def tiny(planner: str = "cem", regularizer: str = "dae") -> dict:
    networks = tiny_networks([32, 32])
    if regularizer != "dae":  # the Gaussian has no network
        networks.pop("regularizer_kwargs")
    return dict(
        planner=planner,
        horizon=8,
        planner_kwargs=small_planner(planner, population=64, elites=8, iterations=5 if planner != "adam" else 10, restarts=5),
        regularizer=regularizer,
        model_epochs=5,
        batch_size=32,
        **networks,
    )


def short_pendulum(steps: int = 50):
    return Monitor(gym.make("Pendulum-v1", max_episode_steps=steps))


def test_constructor_forms():
    by_id = RegularizedMPC("Pendulum-v1", **tiny())
    with_policy = RegularizedMPC("MlpPolicy", "Pendulum-v1", **tiny())
    keywords = RegularizedMPC(policy="MPCPolicy", env=gym.make("Pendulum-v1"), **tiny("adam"))
    for agent in (by_id, with_policy, keywords):
        assert isinstance(agent.policy, MPCPolicy)
        assert agent.env_id == "Pendulum-v1"
        assert agent.learning_starts == 200  # one episode
        assert agent.policy.settings.reward_fn is not None
    assert keywords.policy.planner.name == "adam"


@pytest.mark.parametrize(
    "env_id, space",
    [("CartPole-v1", "action space is Discrete"), ("FrozenLake-v1", "observation space is Discrete")],
)
def test_unsupported_spaces_are_rejected(env_id, space):
    with pytest.raises(ValueError, match=f"supports Box.*{space}"):
        RegularizedMPC(env_id)


def test_bad_settings_are_rejected():
    with pytest.raises(ValueError, match="planner"):
        RegularizedMPC("Pendulum-v1", **{**tiny(), "planner": "newton"})
    with pytest.raises(ValueError, match="regularizer"):
        RegularizedMPC("Pendulum-v1", **tiny(regularizer="vae"))
    with pytest.raises(ValueError, match="needs an environment"):
        RegularizedMPC("MlpPolicy")


def test_unknown_reward_is_learned_with_a_warning():
    # 50-step episodes: a random episode this short cannot reach the goal and end early, which at the
    # default 999 steps sometimes left the whole budget to random episodes and no plan to inspect.
    with pytest.warns(UserWarning, match="learn the reward"):
        agent = RegularizedMPC(gym.make("MountainCarContinuous-v0", max_episode_steps=50), **tiny())
    assert agent.policy.settings.reward_fn is None and agent.policy.dynamics.learn_reward
    agent.learn(50 + 20)  # one random episode, a fit, then MPC with the learned reward
    assert agent.n_model_fits >= 1
    assert np.isfinite(agent.policy.last_plan_info["imagined_return"].numpy()).all()


def test_predict_before_learning_and_in_batches():
    agent = RegularizedMPC("Pendulum-v1", **tiny(), seed=1)
    single, state = agent.predict(np.zeros(3, dtype=np.float32))
    assert single.shape == (1,) and state[0].shape == (1, 8, 1)
    batch, state = agent.predict(np.zeros((4, 3), dtype=np.float32), deterministic=True)
    assert batch.shape == (4, 1) and (np.abs(batch) <= 2.0).all()
    assert state[0].shape == (4, 8, 1)


def test_warm_start_shifts_and_resets_on_episode_start():
    agent = RegularizedMPC("Pendulum-v1", **tiny(), seed=0)
    obs = np.zeros((2, 3), dtype=np.float32)
    _, state = agent.predict(obs)
    shifted = state[0]
    assert np.all(shifted[:, -1] == 0.0)
    initial = agent.policy.state_layout.unpack(state, np.array([False, True]), 2, agent.device).initial_plans.numpy()
    np.testing.assert_array_equal(initial[0], shifted[0])
    np.testing.assert_array_equal(initial[1], np.zeros_like(shifted[1]))
    with pytest.raises(ValueError, match="shape"):
        agent.predict(np.zeros((3, 3), dtype=np.float32), state=state)


def test_shifted_plan_is_the_previous_plan_minus_its_first_step():
    agent = RegularizedMPC("Pendulum-v1", **tiny(), seed=0)
    policy = agent.policy
    obs = torch.zeros(1, 3)
    plan, _ = policy.plan(obs, torch.zeros(1, 8, 1))
    policy.plan = lambda o, initial, elites=None, history=None, exploring=False: (
        plan,
        {"imagined_return": torch.zeros(1), "plan_seconds": 0.0},
    )  # type: ignore
    action, state = policy.predict(np.zeros(3, dtype=np.float32), deterministic=True)
    np.testing.assert_allclose(action, policy.unscale_action(plan[0, 0].numpy()), rtol=1e-6)
    np.testing.assert_allclose(state[0][0, :-1], plan[0, 1:].numpy())


def test_learning_improves_on_random_actions():
    env_id = "Pendulum-v1"
    agent = RegularizedMPC(
        env_id,
        horizon=15,
        planner_kwargs=dict(population_size=150, n_elites=15),
        model_epochs=50,
        batch_size=32,
        **tiny_networks([64, 64]),
        seed=0,
    )
    agent.learn(600)
    eval_env = Monitor(gym.make(env_id))
    eval_env.reset(seed=123)
    mpc_mean, _ = evaluate_policy(agent, eval_env, n_eval_episodes=1, deterministic=True)
    eval_env.reset(seed=123)
    random_returns = []
    for _ in range(4):
        eval_env.reset()
        done, total = False, 0.0
        while not done:
            _obs, reward, terminated, truncated, _ = eval_env.step(eval_env.action_space.sample())
            total += float(reward)
            done = terminated or truncated
        random_returns.append(total)
    assert mpc_mean > np.mean(random_returns) + 500, (mpc_mean, random_returns)  # random: about -1200


def test_callbacks_and_logging(tmp_path):
    agent = RegularizedMPC(short_pendulum(), **tiny(), seed=0, tensorboard_log=str(tmp_path / "tb"))
    eval_callback = EvalCallback(
        short_pendulum(),
        eval_freq=50,
        n_eval_episodes=1,
        log_path=str(tmp_path / "eval"),
        best_model_save_path=str(tmp_path / "best"),
        verbose=0,
    )
    checkpoint = CheckpointCallback(save_freq=100, save_path=str(tmp_path / "checkpoints"), name_prefix="mpc")
    agent.learn(200, callback=[eval_callback, checkpoint], progress_bar=True)
    assert agent.n_model_fits == 4  # after each 50-step episode
    evaluations = np.load(tmp_path / "eval" / "evaluations.npz")
    assert evaluations["results"].shape == (4, 1)
    assert (tmp_path / "best" / "best_model.zip").exists()
    assert sorted(p.name for p in (tmp_path / "checkpoints").iterdir()) == ["mpc_100_steps.zip", "mpc_200_steps.zip"]
    assert any((tmp_path / "tb").rglob("events.out.tfevents.*"))
    assert isinstance(RegularizedMPC.load(tmp_path / "checkpoints" / "mpc_200_steps.zip"), RegularizedMPC)


def test_episode_log_records_imagined_and_real_returns():
    dumps: list[dict] = []

    class Recorder(KVWriter):
        def write(self, key_values, key_excluded, step=0):
            dumps.append(dict(key_values))

    agent = RegularizedMPC(short_pendulum(), **tiny(), seed=0)
    agent.set_logger(Logger(folder=None, output_formats=[Recorder()]))
    agent.learn(150, log_interval=1)
    assert len(dumps) == 3  # one table per episode
    records = dumps[-1]
    for key in (
        "train/model_nll",
        "train/model_val_mse",
        "train/regularizer_loss",
        "rollout/plan_ms",
        "rollout/imagined_return",
        "rollout/real_return_over_horizon",
        "rollout/ep_return",
    ):
        assert key in records and np.isfinite(records[key]), key


def test_evaluate_policy_on_two_envs():
    agent = RegularizedMPC("Pendulum-v1", **tiny(), seed=0)
    vec_env = make_vec_env(lambda: gym.make("Pendulum-v1", max_episode_steps=20), n_envs=2)
    mean, std = evaluate_policy(agent, vec_env, n_eval_episodes=4)
    assert np.isfinite(mean) and np.isfinite(std)


def test_learn_with_two_envs():
    vec_env = DummyVecEnv([short_pendulum, short_pendulum])
    agent = RegularizedMPC(vec_env, **tiny(), seed=0)
    agent.learn(200)
    assert agent.n_model_fits >= 2


def _same_actions(a: RegularizedMPC, b: RegularizedMPC, obs: np.ndarray) -> None:
    a.set_random_seed(7)
    expected, _ = a.predict(obs, deterministic=True)
    b.set_random_seed(7)
    actual, _ = b.predict(obs, deterministic=True)
    np.testing.assert_allclose(actual, expected, rtol=1e-6)


@pytest.mark.parametrize("planner, regularizer", [("cem", "dae"), ("adam", "gaussian"), ("cem", "none")])
def test_save_load_round_trip(tmp_path, planner, regularizer):
    agent = RegularizedMPC(short_pendulum(), **tiny(planner, regularizer), seed=0)
    agent.learn(100)
    path = tmp_path / "agent.zip"
    agent.save(path)
    loaded = RegularizedMPC.load(path)
    obs = np.random.default_rng(0).normal(size=(3, 3)).astype(np.float32)
    _same_actions(agent, loaded, obs)
    for key, value in agent.policy.state_dict().items():
        torch.testing.assert_close(loaded.policy.state_dict()[key], value)
    assert loaded.n_model_fits == agent.n_model_fits and loaded.planner == planner
    with_env = RegularizedMPC.load(path, env=short_pendulum())
    with_env.learn(50, reset_num_timesteps=False)


def test_load_in_a_fresh_process(tmp_path):
    agent = RegularizedMPC("Pendulum-v1", **tiny(), seed=0)
    agent.save(tmp_path / "agent")
    obs = np.array([[0.5, 0.5, 0.1]], dtype=np.float32)
    agent.set_random_seed(3)
    expected, _ = agent.predict(obs, deterministic=True)
    script = (
        "import numpy as np, sys; from regmpc import RegularizedMPC;"
        f"a = RegularizedMPC.load(r'{tmp_path / 'agent.zip'}'); a.set_random_seed(3);"
        "print(repr(float(a.predict(np.array([[0.5, 0.5, 0.1]], dtype=np.float32), deterministic=True)[0][0, 0])))"
    )
    output = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True).stdout
    assert float(output.strip().splitlines()[-1]) == pytest.approx(float(expected[0, 0]), rel=1e-5)


def test_bad_files_fail_clearly(tmp_path):
    not_zip = tmp_path / "notes.zip"
    not_zip.write_text("hello")
    with pytest.raises(ValueError, match="not a saved RegularizedMPC agent: not a readable zip"):
        RegularizedMPC.load(not_zip)
    with pytest.raises(FileNotFoundError, match="No saved RegularizedMPC"):
        RegularizedMPC.load(tmp_path / "missing.zip")
    agent = RegularizedMPC("Pendulum-v1", **tiny())
    agent.save(tmp_path / "good.zip")
    truncated = tmp_path / "truncated.zip"
    truncated.write_bytes((tmp_path / "good.zip").read_bytes()[:-200])
    with pytest.raises(ValueError, match="RegularizedMPC"):
        RegularizedMPC.load(truncated)
    SAC("MlpPolicy", "Pendulum-v1", buffer_size=100).save(tmp_path / "sac.zip")
    with pytest.raises(ValueError, match="not saved by RegularizedMPC"):
        RegularizedMPC.load(tmp_path / "sac.zip")


def test_failed_save_keeps_the_old_file(tmp_path, monkeypatch):
    agent = RegularizedMPC("Pendulum-v1", **tiny())
    path = tmp_path / "agent.zip"
    agent.save(path)
    before = path.read_bytes()

    def broken(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(zipfile.ZipFile, "writestr", broken)
    with pytest.raises(OSError, match="disk full"):
        agent.save(path)
    monkeypatch.undo()
    assert path.read_bytes() == before
    assert path.stat().st_mode & 0o044  # readable by others, as files written under a usual umask are
    assert sorted(p.name for p in tmp_path.iterdir()) == ["agent.zip"]


def test_replay_buffer_resume(tmp_path):
    agent = RegularizedMPC(short_pendulum(), **tiny(), seed=0)
    agent.learn(100)
    agent.save(tmp_path / "agent")
    agent.save_replay_buffer(tmp_path / "buffer")
    resumed = RegularizedMPC.load(tmp_path / "agent", env=short_pendulum())
    resumed.load_replay_buffer(tmp_path / "buffer")
    assert resumed.replay_buffer is not None and resumed.replay_buffer.size() == 100
    resumed.learn(50, reset_num_timesteps=False)
    assert resumed.replay_buffer.size() == 150 and resumed.n_model_fits == agent.n_model_fits + 1


def test_non_finite_model_never_crashes(caplog):
    agent = RegularizedMPC("Pendulum-v1", **tiny(), seed=0)
    with torch.no_grad():
        agent.policy.dynamics.net.biases[-1].fill_(float("nan"))
    with caplog.at_level(logging.WARNING, logger="regmpc"):
        action, _ = agent.predict(np.zeros(3, dtype=np.float32))
    assert np.isfinite(action).all()
    assert "previous plan" in caplog.text


@pytest.mark.parametrize("planner", ["mppi", "random"])
def test_other_planners_run_closed_loop_with_the_dae(planner):
    agent = RegularizedMPC(short_pendulum(), **tiny(planner, "dae"), seed=0)
    agent.learn(100)
    assert agent.n_model_fits == 2 and agent.policy.planner.name == planner
    actions, _ = agent.predict(np.zeros((2, 3), dtype=np.float32), deterministic=True)
    assert actions.shape == (2, 1) and (np.abs(actions) <= 2.0).all()


def test_a_registered_reward_is_chosen_by_name_and_saved_by_reference(tmp_path):
    from regmpc.common.rewards import half_cheetah_upright_reward

    agent = RegularizedMPC("HalfCheetah-v5", reward_fn="HalfCheetah-v5/upright", horizon=3, learning_starts=10)
    assert agent.reward_fn is half_cheetah_upright_reward and agent.termination_fn is None
    agent.save(tmp_path / "agent")
    assert RegularizedMPC.load(tmp_path / "agent").reward_fn is half_cheetah_upright_reward
    with pytest.raises(ValueError, match=r"'HalfCheetah-v5/uprite' names no registered reward; the registered ones are .*Ant"):
        RegularizedMPC("HalfCheetah-v5", reward_fn="HalfCheetah-v5/uprite")


@pytest.mark.parametrize("verbose", [1, 2])
def test_training_prints_a_row_per_episode_and_sb3s_table_only_at_verbose_2(verbose, capsys):
    agent = RegularizedMPC(short_pendulum(), **tiny(), verbose=verbose, seed=0)
    agent.learn(150)
    said = capsys.readouterr().out.splitlines()
    rows = [line for line in said if line.split() and line.split()[0].isdigit()]
    assert [row.split()[:2] for row in rows] == [["1", "50"], ["2", "100"], ["3", "150"]]
    assert sum("imagined(H)" in line for line in said) == 1  # one header
    assert any("rollout/" in line for line in said) == (verbose == 2)


def test_a_progress_bar_shows_the_fits_too(monkeypatch):
    agent = RegularizedMPC(short_pendulum(), **tiny(), seed=0)
    fit, shown = agent.policy.fit, []
    monkeypatch.setattr(agent.policy, "fit", lambda *a, progress=False, **k: shown.append(progress) or fit(*a, **k))
    agent.learn(100, progress_bar=True)
    agent.learn(50, reset_num_timesteps=False)
    assert shown == [True, True, False]  # the step bar stands still while a fit runs: the fit draws its epochs

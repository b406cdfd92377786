"""How the package sits in the SB3 / RL Zoo / Gymnasium ecosystem (issue 14)."""

import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.noise import NormalActionNoise

from regmpc import RegularizedMPC
from regmpc.app.cli import main
from regmpc.common.configs import shipped_config
from regmpc.version import __version__
from regmpc.zoo import with_shipped_config, zoo_algorithms
from tests.helpers import small_planner, tiny_networks

TINY = dict(horizon=6, planner_kwargs=small_planner("cem", 32, 4, 3), model_epochs=3, batch_size=32, **tiny_networks([32]))


def test_gymnasium_module_prefix_registers_the_environments():
    code = "import gymnasium as gym; env = gym.make('regmpc_envs:regmpc/CartpoleSwingup-v0'); env.reset(seed=0); print('ok')"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert result.stdout.strip() == "ok", result.stderr


def test_every_zoo_algorithm_with_a_shipped_config_finds_it():
    for algo in zoo_algorithms():
        config = shipped_config(algo)
        assert config is not None and config.name == f"{algo}.yml", algo
    arguments = ["--algo", "regmpc_adam", "--env", "Pendulum-v1"]
    assert with_shipped_config(arguments) == [*arguments, "-conf", str(shipped_config("regmpc_adam"))]
    assert with_shipped_config([*arguments, "-conf", "mine.yml"]) == [*arguments, "-conf", "mine.yml"]


def test_action_noise_perturbs_the_executed_actions_of_planned_steps():
    noisy = RegularizedMPC(
        Monitor(gym.make("Pendulum-v1", max_episode_steps=40)),
        **TINY,
        seed=0,
        action_noise=NormalActionNoise(np.zeros(1), 10.0 * np.ones(1)),
    )
    quiet = RegularizedMPC(Monitor(gym.make("Pendulum-v1", max_episode_steps=40)), **TINY, seed=0)
    for agent in (noisy, quiet):
        agent.learn(80)  # one random episode, then one planned
    planned = {name: agent.replay_buffer.actions[40:80, 0, 0] for name, agent in (("noisy", noisy), ("quiet", quiet))}
    assert (np.abs(planned["noisy"]) == 1.0).mean() > 0.8  # sigma 10 on scaled actions: clipped to the bounds
    assert (np.abs(planned["quiet"]) == 1.0).mean() < 0.5


def test_exploration_noise_std_of_0_1_becomes_action_noise():
    with pytest.warns(DeprecationWarning, match="exploration_noise_std"):
        agent = RegularizedMPC("Pendulum-v1", **TINY, exploration_noise_std=0.3)
    assert isinstance(agent.action_noise, NormalActionNoise) and agent.action_noise._sigma.tolist() == [0.3]


def test_action_noise_round_trips_through_a_saved_file(tmp_path):
    agent = RegularizedMPC("Pendulum-v1", **TINY, action_noise=NormalActionNoise(np.zeros(1), 0.2 * np.ones(1)))
    agent.save(tmp_path / "agent")
    loaded = RegularizedMPC.load(tmp_path / "agent")  # plain data: no trust needed
    assert isinstance(loaded.action_noise, NormalActionNoise) and loaded.action_noise._sigma.tolist() == [0.2]


def test_a_missing_extra_is_one_line_naming_it(monkeypatch, capsys):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "rl_zoo3" else real(name, *a))
    assert main(["zoo", "train", "--algo", "regmpc", "--env", "Pendulum-v1"]) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert "pip install 'regmpc[zoo]'" in line


def test_version_and_zoo_help_name_everything(capsys):
    with pytest.raises(SystemExit):
        main(["--version"])
    assert capsys.readouterr().out.strip() == f"regmpc {__version__}"
    with pytest.raises(SystemExit):
        main(["zoo", "--help"])
    help_text = " ".join(capsys.readouterr().out.split())
    for algo in zoo_algorithms():
        assert algo in help_text


def test_the_built_wheel_trains_from_its_shipped_config_and_evaluates_the_result(tmp_path):
    import zipfile

    from tests.helpers import build_and_unpack_wheel

    wheel, site = build_and_unpack_wheel(tmp_path)
    assert "regmpc/zoo_configs/regmpc.yml" in zipfile.ZipFile(wheel).namelist()
    work = tmp_path / "elsewhere"  # no zoo_configs/ folder here: the configs must come from the wheel
    work.mkdir()

    def regmpc(*arguments: str) -> subprocess.CompletedProcess:
        code = "import sys; sys.path.insert(0, sys.argv[1]); from regmpc.app.cli import main; sys.exit(main(sys.argv[2:]))"
        return subprocess.run([sys.executable, "-c", code, str(site), *arguments], capture_output=True, text=True, cwd=work)

    # The shipped regmpc.yml has a 'default' entry; -params shrinks it to a smoke budget.
    train = regmpc(
        "zoo",
        "train",
        "--algo",
        "regmpc",
        "--env",
        "Pendulum-v1",
        "-n",
        "220",
        "-f",
        "logs",
        "-params",
        "model_epochs:2",
        "planner_kwargs:dict(population_size=32, n_elites=4)",
        "horizon:5",
    )
    assert train.returncode == 0, train.stderr[-2000:]
    saved = work / "logs" / "regmpc" / "Pendulum-v1_1" / "Pendulum-v1.zip"
    assert saved.exists()
    evaluate = regmpc("evaluate", str(saved), "--env", "Pendulum-v1", "--episodes", "1", "--no-progress")
    assert evaluate.returncode == 0 and "mean return" in evaluate.stdout, evaluate.stderr[-2000:]


def test_training_curves_are_read_with_sb3s_monitor_loader(tmp_path):
    from regmpc.app.plots import run_curve

    run = tmp_path / "run"
    run.mkdir()
    env = Monitor(gym.make("Pendulum-v1", max_episode_steps=10), filename=str(run / "0"))
    env.action_space.seed(0)
    for seed in range(3):
        env.reset(seed=seed)
        done = False
        while not done:
            _, _, terminated, truncated, _ = env.step(env.action_space.sample())
            done = terminated or truncated
    env.close()
    steps, returns = run_curve(run)
    np.testing.assert_array_equal(steps, [10, 20, 30])
    np.testing.assert_allclose(returns, env.get_episode_rewards(), rtol=1e-5)


@pytest.mark.slow
def test_the_wheel_in_a_fresh_venv_trains_and_evaluates(tmp_path):
    """The whole install a user makes (`make slow`; minutes: it installs every dependency)."""
    from tests.helpers import build_and_unpack_wheel

    wheel, _ = build_and_unpack_wheel(tmp_path)
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    pip = [str(venv / "bin" / "python"), "-m", "pip", "install", "-q"]
    subprocess.run([*pip, "torch==2.13.0"], check=True)  # the CPU build first, as the Makefile does
    subprocess.run([*pip, f"regmpc[zoo] @ {wheel.resolve().as_uri()}"], check=True)
    work = tmp_path / "elsewhere"
    work.mkdir()
    regmpc = str(venv / "bin" / "regmpc")
    train = subprocess.run(
        [
            regmpc,
            "train",
            "--env",
            "Pendulum-v1",
            "-n",
            "220",
            "--save",
            "agent.zip",
            "--no-progress",
            "-params",
            "model_epochs:2",
            "planner_kwargs:dict(population_size=32, n_elites=4)",
            "horizon:5",
        ],
        capture_output=True,
        text=True,
        cwd=work,
    )
    assert train.returncode == 0, train.stderr[-2000:]
    evaluate = subprocess.run(
        [regmpc, "evaluate", "agent.zip", "--env", "Pendulum-v1", "--episodes", "1", "--no-progress"],
        capture_output=True,
        text=True,
        cwd=work,
    )
    assert evaluate.returncode == 0 and "mean return" in evaluate.stdout, evaluate.stderr[-2000:]


def test_a_single_evaluation_is_drawn_as_a_point(tmp_path, monkeypatch):
    import regmpc.app.plots as plots

    drawn = {}
    monkeypatch.setattr(plots, "save_figure", lambda figure, path: drawn.setdefault("figure", figure))
    plots.plot_learning_curves({"regmpc": [(np.array([1000.0]), np.array([-150.0]))]}, tmp_path / "c.png")
    (line, *_) = drawn["figure"].axes[0].get_lines()
    assert line.get_marker() == "o" and list(line.get_ydata()) == [-150.0] * len(line.get_ydata())


def test_plot_help_names_every_figure(capsys):
    from regmpc.app.cli import main

    with pytest.raises(SystemExit):
        main(["--help"])
    said = capsys.readouterr().out
    assert all(name in said for name in ("curves", "imagination", "optimisation", "diagnostics"))


def test_making_half_cheetah_prints_no_mujoco_deprecation_and_writes_no_log_file(tmp_path):
    script = (
        "from regmpc import RegularizedMPC; RegularizedMPC('HalfCheetah-v5', horizon=5).predict(__import__('numpy').zeros(17))"
    )
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=tmp_path)
    assert result.returncode == 0, result.stderr[-2000:]
    assert "settotalmass" not in result.stdout + result.stderr and not (tmp_path / "MUJOCO_LOG.TXT").exists()

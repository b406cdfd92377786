"""Each subcommand of `regmpc`, end to end on a tiny budget."""

import json
import subprocess
import sys

import numpy as np
import pytest
from stable_baselines3 import SAC

from regmpc.app.cli import main

TINY_CONFIG = """
Pendulum-v1:
  n_timesteps: 250
  policy: MlpPolicy
  horizon: 5
  planner_kwargs: {population_size: 32, n_elites: 4}
  model_epochs: 2
  learning_starts: 100
  dynamics_kwargs: {hidden_sizes: [32]}
  regularizer_kwargs: {hidden_sizes: [32]}
"""


def is_png(path, min_bytes=5_000):
    data = path.read_bytes()
    return data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > min_bytes


@pytest.fixture(scope="module")
def workspace(tmp_path_factory):
    folder = tmp_path_factory.mktemp("cli")
    (folder / "tiny.yml").write_text(TINY_CONFIG)
    (folder / "tiny_train.yml").write_text(TINY_CONFIG)
    return folder


@pytest.fixture(scope="module")
def trained(workspace):
    path = workspace / "agent.zip"
    logs = str(workspace / "train_logs")
    code = main(["train", "--env", "Pendulum-v1", "-conf", str(workspace / "tiny_train.yml"), "--save", str(path), "-f", logs])
    assert code == 0 and path.exists()
    return path


def test_train_prints_a_table_per_episode(workspace, capsys):
    path = workspace / "adam.zip"
    code = main(
        [
            "train",
            "--env",
            "Pendulum-v1",
            "--planner",
            "adam",
            "-n",
            "250",
            "-conf",
            str(workspace / "tiny_train.yml"),
            "--save",
            str(path),
            "-f",
            str(workspace / "train_logs"),
            "--no-progress",
            "-params",  # a zoo flag, passed through: Adam's own settings replace the config's CEM ones
            "planner_kwargs:dict(iterations=3, n_restarts=2)",
        ]
    )
    out = capsys.readouterr().out
    assert code == 0 and path.exists()
    assert "Training regmpc_adam on Pendulum-v1" in out and "imagined(H)" in out
    assert len([line for line in out.splitlines() if line.strip().startswith(("1 ", "2 "))]) == 2  # one row per episode


def test_evaluate_a_saved_agent_with_json(trained, workspace, capsys):
    report = workspace / "eval.json"
    code = main(["evaluate", str(trained), "--env", "Pendulum-v1", "--episodes", "2", "--json", str(report), "--no-progress"])
    out = capsys.readouterr().out
    assert code == 0 and "mean return" in out and "per episode:" in out
    summary = json.loads(report.read_text())
    assert len(summary["returns"]) == 2 and summary["mean"] == pytest.approx(np.mean(summary["returns"]))


def test_evaluate_a_model_free_zip_with_video(workspace):
    SAC("MlpPolicy", "InvertedPendulum-v5", buffer_size=100).save(workspace / "sac.zip")
    videos = workspace / "videos"
    code = main(
        [
            "evaluate",
            str(workspace / "sac.zip"),
            "--env",
            "InvertedPendulum-v5",
            "--algo",
            "sac",
            "--episodes",
            "1",
            "--video",
            str(videos),
            "--no-progress",
            "--trusted",  # SB3's own archives pickle their settings
        ]
    )
    assert code == 0
    (video,) = videos.glob("*.mp4")
    assert video.stat().st_size > 1000


@pytest.mark.parametrize(
    "arguments, message",
    [
        (["evaluate", "{agent}", "--env", "Pendulum-v1", "--algo", "sac"], "saved by regmpc, not sac"),
        (["evaluate", "{workspace}/tiny.yml", "--env", "Pendulum-v1"], "not a saved agent"),
        (["evaluate", "{workspace}/missing.zip", "--env", "Pendulum-v1"], "No saved agent"),
        (["evaluate", "{agent}", "--env", "NoSuchEnv-v0"], "Unknown environment id"),
        (["evaluate", "{agent}", "--env", "MountainCarContinuous-v0"], "The agent was made for the observation space Box"),
        (
            ["train", "--env", "MountainCarContinuous-v0", "--conf", "{workspace}/tiny.yml"],
            "no entry for MountainCarContinuous-v0",
        ),
    ],
)
def test_bad_input_gets_one_clear_line(arguments, message, trained, workspace, capsys):
    filled = [a.format(agent=trained, workspace=workspace) for a in arguments]
    assert main(filled) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("regmpc: error:") and message in err[0]


ZOO_TRAIN = ["zoo", "train", "--algo", "regmpc", "--env", "Pendulum-v1", "-conf", "tiny.yml"]
ZOO_TRAIN += ["-f", "logs", "--eval-freq", "100", "--eval-episodes", "1", "--seed"]


def test_zoo_train_enjoy_and_plots(workspace, monkeypatch, capsys):
    monkeypatch.chdir(workspace)
    assert main([*ZOO_TRAIN, "1"]) == 0
    run = workspace / "logs" / "regmpc" / "Pendulum-v1_1"
    for name in ("0.monitor.csv", "evaluations.npz", "best_model.zip", "Pendulum-v1.zip", "Pendulum-v1/config.yml"):
        assert (run / name).exists(), name
    assert main(["zoo", "enjoy", "--algo", "regmpc", "--env", "Pendulum-v1", "-f", "logs", "-n", "210", "--no-render"]) == 0
    assert "Mean reward" in capsys.readouterr().out
    assert main([*ZOO_TRAIN, "2"]) == 0  # a second seed, for the spread
    figure = workspace / "curves.png"
    assert (
        main(["plot", "curves", "--log-folder", "logs", "--env", "Pendulum-v1", "--algos", "regmpc", "-o", str(figure)]) == 0
    )
    assert is_png(figure)
    assert main(["plot", "curves", "--log-folder", "logs", "--env", "Pendulum-v1", "--algos", "sac"]) == 2
    # rl_zoo3's own results table reads the same runs
    assert main(["zoo", "plots", "-a", "regmpc", "-e", "Pendulum-v1", "-f", "logs", "--no-display"]) == 0


def test_plot_imagination(trained, workspace):
    figure = workspace / "imagination.png"
    assert main(["plot", "imagination", str(trained), "--env", "Pendulum-v1", "--step", "3", "-o", str(figure)]) == 0
    assert is_png(figure)


def test_demo_on_a_smoke_budget(workspace):
    output = workspace / "demo"
    assert main(["demo", "--output", str(output), "--timesteps", "210", "--no-progress"]) == 0
    summary = json.loads((output / "summary.json").read_text())
    assert len(summary["evaluation_returns"]) == 3 and len(summary["training_returns"]) == 2
    assert is_png(output / "learning_curve.png") and is_png(output / "imagination_vs_reality.png")
    assert (output / "pendulum_regmpc.zip").exists()


def test_module_entry_point():
    result = subprocess.run([sys.executable, "-m", "regmpc", "--help"], capture_output=True, text=True, check=True)
    for command in ("train", "evaluate", "zoo", "plot", "demo"):
        assert command in result.stdout


def test_zoo_optimize_with_a_shared_study(workspace, monkeypatch):
    monkeypatch.chdir(workspace)
    storage = workspace / "study.log"
    arguments = [
        "zoo",
        "train",
        "--algo",
        "regmpc",
        "--env",
        "Pendulum-v1",
        "-conf",
        "tiny.yml",
        "-optimize",
        "--n-trials",
        "1",
        "--n-jobs",
        "1",
        "-n",
        "210",
        "--n-evaluations",
        "1",
        "--sampler",
        "random",
        "--pruner",
        "none",
        "-f",
        "opt_logs",
        "--storage",
        str(storage),
        "--study-name",
        "shared",
    ]
    assert main(arguments) == 0
    assert main(arguments) == 0  # a second worker joins the same study through the storage
    import optuna

    study = optuna.load_study(
        study_name="shared", storage=optuna.storages.JournalStorage(optuna.storages.journal.JournalFileBackend(str(storage)))
    )
    assert len(study.trials) == 2 and {"reg_weight", "dae_noise_std"} <= set(study.trials[0].params)


def test_train_with_tensorboard(workspace):
    logs = workspace / "tb"
    code = main(
        [
            "train",
            "--env",
            "Pendulum-v1",
            "-n",
            "210",
            "-conf",
            str(workspace / "tiny_train.yml"),
            "-f",
            str(workspace / "train_logs"),
            "-tb",
            str(logs),
            "--no-progress",
        ]
    )
    assert code == 0 and any(logs.rglob("events.out.tfevents.*"))


def test_zoo_trains_pets(workspace, monkeypatch):
    monkeypatch.chdir(workspace)
    arguments = ["zoo", "train", "--algo", "pets", "--env", "Pendulum-v1", "-conf", "tiny.yml", "-f", "pets_logs"]
    assert main([*arguments, "-params", "dynamics_kwargs:dict(ensemble_size=2, hidden_sizes=[32])", "n_particles:4"]) == 0
    assert (workspace / "pets_logs" / "pets" / "Pendulum-v1_1" / "Pendulum-v1.zip").exists()

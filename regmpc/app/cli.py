"""The ``regmpc`` command: train, evaluate, zoo, plot, bench, reactor and demo.

Bad input ends with one line on stderr (``regmpc: error: ...``) and exit status 2, not a traceback.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from typing import Any

import gymnasium as gym

from regmpc.app.commands import (
    BASELINES,
    command_bench,
    command_demo,
    command_evaluate,
    command_hub,
    command_plot,
    command_reactor,
    command_train,
    command_zoo,
)
from regmpc.common.mujoco_log import route_mujoco_warnings


def add_train(commands: Any) -> None:
    """``regmpc train``: rl_zoo3's train for regmpc's algorithms, with the shipped config and a table per episode."""
    from regmpc.planning import planner_names

    train = commands.add_parser(
        "train",
        help="train RegularizedMPC from a zoo config (regmpc zoo train with friendly defaults and a table per episode)",
        description="rl_zoo3's train for regmpc's algorithms: its flags (-conf, -n, -tb, -params, -f, --seed, ...) mean "
        "what they mean there; the algorithm follows --planner and the config defaults to the shipped one.",
    )
    train.add_argument("--env", required=True, help="environment id, e.g. Pendulum-v1 or regmpc/CartpoleSwingup-v0")
    train.add_argument("--planner", choices=planner_names(), help="plan with this planner (zoo algorithm regmpc_<planner>)")
    train.add_argument("--algo", help="the zoo algorithm (default: from --planner; regmpc, regmpc_adam, ..., pets)")
    train.add_argument(
        "-n", "--n-timesteps", "--timesteps", dest="n_timesteps", type=int, help="environment steps (default: the config's)"
    )
    train.add_argument("-conf", "--conf-file", "--conf", dest="conf", help="rl-zoo-style YAML (default: the shipped one)")
    train.add_argument("-tb", "--tensorboard-log", dest="tensorboard_log", help="TensorBoard log folder")
    train.add_argument("-f", "--log-folder", dest="log_folder", default="logs", help="where the zoo writes its runs")
    train.add_argument("--seed", type=int, default=0)
    train.add_argument("--save", help="also copy the trained agent here (.zip)")
    train.add_argument("--no-progress", action="store_true", help="no progress bar")
    train.set_defaults(run=command_train)


def add_evaluate(commands: Any) -> None:
    """``regmpc evaluate``: a saved policy's return, videos and JSON."""

    evaluate_parser = commands.add_parser("evaluate", help="evaluate a saved policy (RegularizedMPC or an SB3 model-free zip)")
    evaluate_parser.add_argument("path", help="saved agent (.zip)")
    evaluate_parser.add_argument("--env", required=True)
    evaluate_parser.add_argument("--episodes", type=int, default=5)
    evaluate_parser.add_argument(
        "--algo", choices=("regmpc", "pets", *BASELINES), help="check the file was saved by this algorithm"
    )
    evaluate_parser.add_argument("--video", help="folder for mp4 videos of the episodes (headless)")
    evaluate_parser.add_argument("--json", help="write mean, std and per-episode returns here")
    evaluate_parser.add_argument("--seed", type=int, default=0)
    evaluate_parser.add_argument(
        "--trusted",
        action="store_true",
        help="allow a file that holds pickled objects (runs their code: trusted sources only)",
    )
    evaluate_parser.add_argument("--no-progress", action="store_true")
    evaluate_parser.set_defaults(run=command_evaluate)


def add_zoo(commands: Any) -> None:
    """``regmpc zoo``: rl_zoo3's commands with regmpc's algorithms registered."""
    from regmpc.zoo import zoo_algorithms

    algorithms = ", ".join(zoo_algorithms())
    zoo = commands.add_parser(
        "zoo",
        help=f"rl_zoo3's train / enjoy / record-video / plots, with algorithms {algorithms} beside SB3's",
        description=f"rl_zoo3's commands with algorithms {algorithms} (and SB3's sac, td3, ppo, ...). "
        "`zoo train` reads the shipped config of its --algo unless -conf names one.",
    )
    zoo.add_argument("zoo_command", choices=("train", "enjoy", "record-video", "plots"))
    zoo.add_argument("zoo_arguments", nargs=argparse.REMAINDER, help="passed to rl_zoo3 unchanged")
    zoo.set_defaults(run=command_zoo)


def add_plot(commands: Any) -> None:
    """``regmpc plot``: learning curves, imagination vs reality, the optimisation figure, diagnostics."""

    plot = commands.add_parser(
        "plot",
        help="figures: curves (learning curves from zoo logs), imagination (imagined vs real rewards of a saved agent), "
        "optimisation (imagined vs real return while CEM and Adam optimise, Fig. 3), diagnostics (per-episode model, "
        "reward, penalty and planner measures)",
    )
    figures = plot.add_subparsers(dest="figure", required=True)
    curves = figures.add_parser("curves", help="mean and spread over seeds of several algorithms' returns")
    curves.add_argument("--log-folder", default="logs")
    curves.add_argument("--env", required=True)
    curves.add_argument("--algos", nargs="+", default=["regmpc"])
    curves.add_argument("-o", "--output", default="learning_curves.png")
    imagination = figures.add_parser("imagination", help="imagined vs real rewards of plans with and without the penalty")
    imagination.add_argument("path", help="saved RegularizedMPC (.zip)")
    imagination.add_argument("--env", required=True)
    imagination.add_argument("--step", type=int, default=20, help="time step of the episode to plan from")
    imagination.add_argument("--seed", type=int, default=0)
    imagination.add_argument("-o", "--output", default="imagination_vs_reality.png")
    imagination.add_argument("--trusted", action="store_true", help="allow a file that holds pickled objects")
    optimisation = figures.add_parser(
        "optimisation", help="imagined vs real return as CEM and Adam optimise one plan, with and without the DAE (Fig. 3)"
    )
    optimisation.add_argument("path", help="saved RegularizedMPC (.zip) with a regulariser")
    optimisation.add_argument("--env", required=True)
    optimisation.add_argument("--step", type=int, default=50, help="time step of the episode to plan from")
    optimisation.add_argument("--seed", type=int, default=0)
    optimisation.add_argument("--iterations", type=int, default=50, help="iterations of each optimiser")
    optimisation.add_argument("-o", "--output", default="optimisation.png")
    optimisation.add_argument("--json", help="also write the traces here")
    optimisation.add_argument("--trusted", action="store_true", help="allow a file that holds pickled objects")
    diagnostics = figures.add_parser("diagnostics", help="per-episode model errors, reward error, penalty and planner gain")
    diagnostics.add_argument("source", help="a saved RegularizedMPC (.zip) or a regmpc bench run folder")
    diagnostics.add_argument("-o", "--output", default="diagnostics.png")
    diagnostics.add_argument("--trusted", action="store_true", help="allow a file that holds pickled objects")
    plot.set_defaults(run=command_plot)


def add_reactor(commands: Any) -> None:
    """``regmpc reactor``: the paper's Figure 1 experiment."""
    from regmpc.experiments.reactor import OBJECTIVES, ReactorExperimentConfig

    paper = ReactorExperimentConfig()

    reactor = commands.add_parser(
        "reactor", help="the paper's reactor experiment (Figure 1): open-loop plans with and without the DAE"
    )
    reactor.add_argument(
        "--plants", type=int, default=paper.n_plants, help="PI data: plants x 300 steps (default: the paper's 0.5 M steps)"
    )
    reactor.add_argument("--iterations", type=int, default=paper.iterations, help="Adam iterations of the open-loop plans")
    reactor.add_argument("--reg-weight", type=float, default=paper.reg_weight, help="weight of the DAE penalty")
    reactor.add_argument(
        "--objective",
        choices=OBJECTIVES,
        default=paper.objective,
        help="distance to the targets: the paper's Euclidean distance in the model's scaled units, or the squared "
        "distance with the reward scales 30 kmol/h, 150 kPa, 16 mol %%",
    )
    reactor.add_argument("--lstm-epochs", type=int, default=paper.lstm_epochs)
    reactor.add_argument("--dae-epochs", type=int, default=paper.dae_epochs)
    reactor.add_argument("--seed", type=int, default=paper.seed)
    reactor.add_argument("--output", default="reactor_output")
    reactor.add_argument("--no-progress", action="store_true")
    reactor.set_defaults(run=command_reactor)


def add_bench(commands: Any) -> None:
    """``regmpc bench run`` / ``report``: benchmark campaigns."""

    bench = commands.add_parser(
        "bench", help="benchmark campaigns: a resumable grid of (task, agent, seed) runs, and its report"
    )
    stages = bench.add_subparsers(dest="stage", required=True)
    campaign = stages.add_parser("run", help="every run of GRID not yet complete in --out (a stopped campaign resumes)")
    campaign.add_argument("grid", help="grid YAML, e.g. benchmarks/grids/smoke.yml")
    campaign.add_argument(
        "--out", required=True, help="campaign folder: one folder per run (shared by all nodes on a cluster)"
    )
    campaign.add_argument("--workers", type=int, default=1, help="runs at once on a local Ray (1: in this process, no Ray)")
    campaign.add_argument("--address", help="join this Ray cluster (e.g. auto or ray://host:10001) instead")
    campaign.add_argument("--cpus-per-run", type=int, default=1, help="CPUs (torch threads) per run")
    campaign.add_argument("--agents", nargs="+", metavar="NAME", help="run only these of the grid's agents")
    campaign.add_argument("--seeds", nargs="+", type=int, metavar="SEED", help="run only these of the grid's seeds")
    campaign.add_argument("--tasks", nargs="+", metavar="ENV_ID", help="run only these of the grid's tasks")
    summary = stages.add_parser("report", help="learning curves (PNG) and a table with rliable intervals of a campaign")
    summary.add_argument("campaigns", nargs="+", help="campaign folders of `bench run` (several: their runs pooled)")
    summary.add_argument("-o", "--output", help="folder for report.md and curves.png (default: the first campaign's)")
    summary.add_argument("--curve-episodes", type=int, help="draw only the first episodes of each curve")
    summary.add_argument(
        "--curve-window",
        type=int,
        default=1,
        metavar="N",
        help="draw each episode's mean over the last N episodes (20: the paper's Fig. 6); default 1, each episode",
    )
    summary.add_argument("--agents", nargs="+", metavar="NAME", help="report only these agents (one claim's comparison)")
    summary.add_argument("--tasks", nargs="+", metavar="ENV_ID", help="report only these tasks")
    bench.set_defaults(run=command_bench)


def add_hub(commands: Any) -> None:
    """``regmpc hub push`` / ``load``: the Hugging Face Hub."""

    hub = commands.add_parser("hub", help="share a saved agent on the Hugging Face Hub, or fetch one (the Zoo's layout)")
    hub_commands = hub.add_subparsers(dest="hub_command", required=True)
    hub_push = hub_commands.add_parser("push", help="package a saved agent with its model card and upload it")
    hub_push.add_argument("path", help="saved RegularizedMPC or PETS agent (.zip)")
    hub_push.add_argument("--env", required=True, help="the environment id it was trained on")
    hub_push.add_argument("--repo-id", required=True, help="the Hub repository, e.g. you/regmpc_adam-HalfCheetah-v5")
    hub_push.add_argument("--folder", help="where to build the repository (default: hub/<repo name>)")
    hub_push.add_argument("--results", help="regmpc evaluate --json's file, for the model card")
    hub_push.add_argument("--local-only", action="store_true", help="build the folder, do not upload")
    hub_load = hub_commands.add_parser(
        "load", help="fetch an agent from the Hub (or a folder in its layout) and check it loads"
    )
    hub_load.add_argument("source", help="repository id (user/name) or local folder")
    hub_load.add_argument("-o", "--output", required=True, help="where to copy the agent (.zip)")
    hub.set_defaults(run=command_hub)


def add_demo(commands: Any) -> None:
    """``regmpc demo``: the main job on its embedded default."""
    from regmpc.app.demo import TIMESTEPS as DEMO_TIMESTEPS

    demo = commands.add_parser("demo", help="the main job on its embedded default (under 10 minutes on 2 cores)")
    demo.add_argument("--output", default="demo_output", help="folder for the agent, figures and summary")
    demo.add_argument("--no-progress", action="store_true")
    demo.add_argument("--timesteps", type=int, default=DEMO_TIMESTEPS, help="training steps (shorter only for a smoke test)")
    demo.set_defaults(run=command_demo)


def build_parser() -> argparse.ArgumentParser:
    """The ``regmpc`` parser: each subcommand's arguments come from its own ``add_<subcommand>``."""
    from regmpc.version import __version__

    parser = argparse.ArgumentParser(prog="regmpc", description="Model-based RL with DAE-regularised trajectory optimisation.")
    parser.add_argument("--version", action="version", version=f"regmpc {__version__}")
    commands = parser.add_subparsers(dest="command", required=True)
    for add_subcommand in (add_train, add_evaluate, add_zoo, add_plot, add_reactor, add_bench, add_hub, add_demo):
        add_subcommand(commands)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    if "DISPLAY" not in os.environ:
        os.environ.setdefault("MUJOCO_GL", "egl")  # headless MuJoCo rendering (videos) without a display
    route_mujoco_warnings()
    parser = build_parser()
    args, unknown = parser.parse_known_args(argv)
    if unknown and args.command != "train":
        parser.error(f"unrecognized arguments: {' '.join(unknown)}")
    args.zoo_arguments = unknown if args.command == "train" else getattr(args, "zoo_arguments", [])
    try:
        args.run(args)
    except (ValueError, FileNotFoundError, gym.error.Error) as error:
        print(f"regmpc: error: {' '.join(str(error).split())}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())

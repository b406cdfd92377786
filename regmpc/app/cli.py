"""The ``regmpc`` command: train, evaluate, zoo, plot and demo.

Bad input ends with one line on stderr (``regmpc: error: ...``) and exit status 2, not a traceback.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import pathlib
import sys
import tempfile
import zipfile
from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np

BASELINES = ("sac", "td3", "ppo")


def make_env(env_id: str, **kwargs: Any) -> gym.Env:
    import regmpc_envs

    regmpc_envs.register_envs()

    if env_id not in gym.registry:
        raise ValueError(f"Unknown environment id {env_id!r}; the project's own are: {', '.join(_project_ids())}.")
    return gym.make(env_id, **kwargs)


def _project_ids() -> list[str]:
    from regmpc_envs import ENVIRONMENTS

    return sorted(ENVIRONMENTS)


# ----------------------------------------------------------------------------- saved agents
def saved_algorithm(path: str | pathlib.Path) -> str:
    """Which algorithm saved the archive: "regmpc", "pets", "sac", "td3" or "ppo" (PPO and A2C share SB3's
    on-policy policies and read as "ppo").

    :raises FileNotFoundError, ValueError: not a file, or not a Stable-Baselines3 archive.
    """
    path = pathlib.Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"No saved agent at {path}.")
    try:
        with zipfile.ZipFile(path) as archive:
            data = json.loads(archive.read("data"))
    except (zipfile.BadZipFile, KeyError, json.JSONDecodeError, UnicodeDecodeError) as error:
        raise ValueError(f"{path} is not a saved agent (not a Stable-Baselines3 zip archive).") from error
    if not isinstance(data, dict):
        raise ValueError(f"{path} is not a saved agent: its 'data' entry is a JSON {type(data).__name__}, not an object.")
    if data.get("algorithm") in ("RegularizedMPC", "PETS"):
        return {"RegularizedMPC": "regmpc", "PETS": "pets"}[data["algorithm"]]
    policy_class = data.get("policy_class")
    module = str(policy_class.get("__module__", "")) if isinstance(policy_class, dict) else ""
    for name in ("sac", "td3"):
        if f".{name}." in module:
            return name
    if module.endswith("common.policies"):
        return "ppo"
    raise ValueError(f"{path} was saved by an algorithm regmpc does not evaluate ({module or 'unknown'}).")


def load_agent(path: str | pathlib.Path, algo: str | None, env: gym.Env | None = None, trusted: bool = False):
    """Load a saved agent, checking that ``algo`` (when given) matches the file. Nothing in the file
    runs unless ``trusted``: RegularizedMPC archives need no trust unless they hold pickled objects;
    Stable-Baselines3's own (SAC, TD3, PPO) always pickle their settings."""
    found = saved_algorithm(path)
    if algo is not None and algo != found:
        raise ValueError(f"{path} was saved by {found}, not {algo}: pass --algo {found}.")
    if found in ("regmpc", "pets"):
        from regmpc.pets import PETS
        from regmpc.regmpc import RegularizedMPC

        return (RegularizedMPC if found == "regmpc" else PETS).load(path, env=env, trusted=trusted)
    if not trusted:
        raise ValueError(
            f"{path} is a Stable-Baselines3 {found.upper()} archive: its settings are pickled, and unpickling runs whatever "
            "code they contain. Pass --trusted if you trust its source."
        )
    import stable_baselines3

    return getattr(stable_baselines3, found.upper()).load(path, env=env)


# ----------------------------------------------------------------------------- commands
def check_writable(path: pathlib.Path) -> None:
    """:raises ValueError: ``path`` cannot be written (checked before a long run, not after it).
    Folders made for the check are removed again; the run makes them when it writes."""
    missing = [folder for folder in [path.parent, *path.parent.parents] if not folder.exists()]
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path.parent, prefix=f".{path.name}.", suffix=".check"):
            pass
    except OSError as error:
        raise ValueError(f"cannot write {path}: {error.strerror or error}; choose another path.") from error
    finally:
        for folder in missing:  # deepest first
            with contextlib.suppress(OSError):
                folder.rmdir()
    if path.is_dir():
        raise ValueError(f"{path} is a folder; give a file path.")


def command_train(args: argparse.Namespace) -> None:
    """``regmpc zoo train`` with friendly defaults: the algorithm from ``--planner``, the shipped
    config, a table row per episode, checks before the first step, and a copy of the result at
    ``--save``. Every other zoo flag (``-params``, ``--eval-freq``, ...) passes through."""
    from regmpc.app.zoo import load_config, require_extra, run_zoo, shipped_config, zoo_algorithms

    algo = args.algo or ("regmpc" if args.planner in (None, "cem") else f"regmpc_{args.planner}")
    if algo not in zoo_algorithms():
        raise ValueError(
            f"regmpc train trains regmpc's algorithms ({', '.join(zoo_algorithms())}); use regmpc zoo train for {algo}."
        )
    if args.tensorboard_log:
        require_extra("tensorboard", "tensorboard", "-tb/--tensorboard-log")
    if args.n_timesteps is not None and args.n_timesteps < 1:
        raise ValueError(f"-n/--timesteps must be at least 1, got {args.n_timesteps}.")
    conf = pathlib.Path(args.conf) if args.conf else shipped_config(algo)
    if conf is not None:
        load_config(conf, args.env)  # a bad file fails here in one line, not inside rl_zoo3
    check_writable(pathlib.Path(args.log_folder) / ".regmpc_check")
    save = None
    if args.save:
        save = pathlib.Path(args.save).with_suffix(".zip") if pathlib.Path(args.save).suffix == "" else pathlib.Path(args.save)
        check_writable(save)
    zoo = ["--algo", algo, "--env", args.env, "-f", args.log_folder, "--seed", str(args.seed)]
    zoo += ["-conf", str(conf)] if conf is not None else []
    zoo += ["-n", str(args.n_timesteps)] if args.n_timesteps is not None else []
    zoo += ["-tb", args.tensorboard_log] if args.tensorboard_log else []
    zoo += [] if args.no_progress else ["--progress"]
    extra = list(args.zoo_arguments)
    ours = ["callback:'regmpc.common.reporting.EpisodeTable'"]  # a row per episode (the config's callback is replaced)
    if args.planner:  # the zoo algorithm names the class; the planner is a setting, whatever the config says
        ours.append(f"planner:'{args.planner}'")
    if "-params" in extra or "--hyperparams" in extra:
        at = extra.index("-params") if "-params" in extra else extra.index("--hyperparams")
        extra[at + 1 : at + 1] = ours
    else:
        extra += ["-params", *ours]
    print(f"Training {algo} on {args.env} with {conf or 'rl_zoo3 defaults'}; runs in {args.log_folder}/{algo}/")
    run_zoo("train", [*zoo, *extra])
    runs = sorted(
        (pathlib.Path(args.log_folder) / algo).glob(f"{args.env.replace('/', '-')}_*"), key=lambda run: run.stat().st_mtime
    )
    saved = runs[-1] / f"{args.env.replace('/', '-')}.zip" if runs else None
    if saved is None or not saved.exists():
        raise ValueError(f"rl_zoo3 finished without a saved agent under {args.log_folder}/{algo}/.")
    if save is not None:
        from regmpc.common.archive import atomic_destination

        with atomic_destination(save) as temporary:
            temporary.write_bytes(saved.read_bytes())
        print(f"saved {save} (a copy of {saved})")
    else:
        print(f"saved {saved}")


def command_bench(args: argparse.Namespace) -> None:
    if args.stage == "report":
        from regmpc.app.bench_report import report

        report(args.campaigns, args.output, args.curve_episodes)
        return
    from regmpc.app.bench_run import run_campaign

    statuses = run_campaign(args.grid, args.out, args.workers, args.address, args.cpus_per_run)
    failed = [status["run_id"] for status in statuses if status["status"] != "done"]
    if failed:
        raise ValueError(f"{len(failed)} run(s) failed twice: {', '.join(failed)}; the errors are in {args.out}/failures/.")


def command_evaluate(args: argparse.Namespace) -> None:
    from regmpc.app.zoo import require_extra
    from regmpc.common.archive import atomic_destination
    from regmpc.common.evaluation import evaluate

    if args.episodes < 1:
        raise ValueError(f"--episodes must be at least 1, got {args.episodes}.")
    if args.json:
        check_writable(pathlib.Path(args.json))
    agent = load_agent(args.path, args.algo, trusted=args.trusted)
    if args.video:
        require_extra("moviepy", "zoo", "--video")
    env = make_env(args.env, render_mode="rgb_array" if args.video else None)
    if args.video:
        # evaluate_policy resets once more after the last episode: record only the evaluated ones
        episodes = args.episodes
        env = gym.wrappers.RecordVideo(
            env, args.video, episode_trigger=lambda episode: episode < episodes, disable_logger=True
        )
    returns = evaluate(agent, env, args.episodes, args.seed, progress=not args.no_progress)
    env.close()
    summary = {
        "env": args.env,
        "path": str(args.path),
        "mean": float(np.mean(returns)),
        "std": float(np.std(returns)),
        "returns": returns,
    }
    print(f"{args.env}: mean return {summary['mean']:.2f} +- {summary['std']:.2f} over {len(returns)} episodes")
    print("per episode: " + ", ".join(f"{value:.2f}" for value in returns))
    if args.video:
        print(f"videos in {args.video}")
    if args.json:
        with atomic_destination(pathlib.Path(args.json)) as temporary:
            temporary.write_text(json.dumps(summary, indent=2))
        print(f"wrote {args.json}")


def command_zoo(args: argparse.Namespace) -> None:
    from regmpc.app.zoo import run_zoo

    run_zoo(args.zoo_command, args.zoo_arguments)


def command_plot(args: argparse.Namespace) -> None:
    from regmpc.app import plots

    if args.figure == "curves":
        written = plots.zoo_learning_curves(args.log_folder, args.env, args.algos, args.output)
    elif args.figure == "diagnostics":
        from regmpc.app.diagnostics_plot import episode_history, plot_diagnostics

        history = episode_history(args.source, trusted=args.trusted)
        written = plot_diagnostics(history, args.output, f"diagnostics of {args.source}")
    else:
        agent = load_agent(args.path, "regmpc", trusted=args.trusted)
        results = plots.imagination_vs_reality(agent, make_env(args.env), args.step, args.seed)
        written = plots.plot_imagination(results, args.output, args.env)
    print(f"wrote {written}")


def command_reactor(args: argparse.Namespace) -> None:
    from regmpc.experiments.reactor import ReactorExperimentConfig, run_reactor_experiment

    config = ReactorExperimentConfig(
        n_plants=args.plants,
        seed=args.seed,
        lstm_epochs=args.lstm_epochs,
        dae_epochs=args.dae_epochs,
        iterations=args.iterations,
        reg_weight=args.reg_weight,
        objective=args.objective,
    )
    run_reactor_experiment(config, pathlib.Path(args.output), progress=not args.no_progress)


def command_demo(args: argparse.Namespace) -> None:
    from regmpc.app.demo import run_demo

    run_demo(pathlib.Path(args.output), progress=not args.no_progress, timesteps=args.timesteps)


# ----------------------------------------------------------------------------- parser
def build_parser() -> argparse.ArgumentParser:
    from regmpc.app.demo import TIMESTEPS as DEMO_TIMESTEPS
    from regmpc.experiments.reactor import OBJECTIVES, ReactorExperimentConfig
    from regmpc.planning import planner_names

    paper = ReactorExperimentConfig()

    from regmpc.app.zoo import zoo_algorithms
    from regmpc.version import __version__

    parser = argparse.ArgumentParser(prog="regmpc", description="Model-based RL with DAE-regularised trajectory optimisation.")
    parser.add_argument("--version", action="version", version=f"regmpc {__version__}")
    commands = parser.add_subparsers(dest="command", required=True)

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

    plot = commands.add_parser("plot", help="learning curves from zoo logs, or imagination vs reality of a saved agent")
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
    diagnostics = figures.add_parser("diagnostics", help="per-episode model errors, reward error, penalty and planner gain")
    diagnostics.add_argument("source", help="a saved RegularizedMPC (.zip) or a regmpc bench run folder")
    diagnostics.add_argument("-o", "--output", default="diagnostics.png")
    diagnostics.add_argument("--trusted", action="store_true", help="allow a file that holds pickled objects")
    plot.set_defaults(run=command_plot)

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
    summary = stages.add_parser("report", help="learning curves (PNG) and a table with rliable intervals of a campaign")
    summary.add_argument("campaigns", nargs="+", help="campaign folders of `bench run` (several: their runs pooled)")
    summary.add_argument("-o", "--output", help="folder for report.md and curves.png (default: the first campaign's)")
    summary.add_argument("--curve-episodes", type=int, help="draw only the first episodes of each curve")
    bench.set_defaults(run=command_bench)

    demo = commands.add_parser("demo", help="the main job on its embedded default (under 10 minutes on 2 cores)")
    demo.add_argument("--output", default="demo_output", help="folder for the agent, figures and summary")
    demo.add_argument("--no-progress", action="store_true")
    demo.add_argument("--timesteps", type=int, default=DEMO_TIMESTEPS, help="training steps (shorter only for a smoke test)")
    demo.set_defaults(run=command_demo)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    if "DISPLAY" not in os.environ:
        os.environ.setdefault("MUJOCO_GL", "egl")  # headless MuJoCo rendering (videos) without a display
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

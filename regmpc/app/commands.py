"""What each ``regmpc`` subcommand does (the parser is in :mod:`regmpc.app.cli`), and the checks
they share: loading a saved agent of any kind, output paths that can be written."""

from __future__ import annotations

import argparse
import contextlib
import json
import pathlib
import tempfile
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
    from regmpc.common.archive import SavedFileError, open_zip, read_json_entry

    path = pathlib.Path(path)
    with open_zip(path, "saved agent") as archive:
        data = read_json_entry(archive, "data", path)
    if not isinstance(data, dict):
        raise SavedFileError(path, f"not a saved agent: its 'data' entry is a JSON {type(data).__name__}, not an object.")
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
    from regmpc.common.configs import load_config, shipped_config
    from regmpc.common.extras import require_extra
    from regmpc.zoo import run_zoo, zoo_algorithms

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
        from regmpc.bench.report import report

        report(args.campaigns, args.output, args.curve_episodes, args.agents, args.tasks, args.curve_window)
        return
    from regmpc.bench.run import run_campaign

    statuses = run_campaign(
        args.grid, args.out, args.workers, args.address, args.cpus_per_run, args.agents, args.seeds, args.tasks
    )
    failed = [status["run_id"] for status in statuses if status["status"] == "failed"]
    if failed:
        raise ValueError(f"{len(failed)} run(s) failed twice: {', '.join(failed)}; the errors are in {args.out}/failures/.")


def command_evaluate(args: argparse.Namespace) -> None:
    from regmpc.common.archive import atomic_destination
    from regmpc.common.evaluation import evaluate
    from regmpc.common.extras import require_extra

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


def command_hub(args: argparse.Namespace) -> None:
    from regmpc.app import hub
    from regmpc.common.archive import atomic_destination

    if args.hub_command == "push":
        folder = pathlib.Path(args.folder or pathlib.Path("hub") / args.repo_id.split("/")[-1])
        results = json.loads(pathlib.Path(args.results).read_text()) if args.results else None
        hub.package(args.path, args.env, args.repo_id, folder, results)
        print(f"packaged {args.path} for {args.repo_id} in {folder}")
        if not args.local_only:
            print(f"uploaded to {hub.push(folder, args.repo_id)}")
        return
    output = pathlib.Path(args.output)
    check_writable(output)
    source = hub.agent_file(args.source)
    hub.load_from_hub(source.parent)  # it loads as data, or the error says why
    with atomic_destination(output) as temporary:
        temporary.write_bytes(source.read_bytes())
    print(f"saved {output} (from {args.source}); it loads without trust: regmpc evaluate {output} --env ...")


def command_zoo(args: argparse.Namespace) -> None:
    from regmpc.zoo import run_zoo

    run_zoo(args.zoo_command, args.zoo_arguments)


def command_plot(args: argparse.Namespace) -> None:
    from regmpc.app import plots

    if args.figure == "curves":
        written = plots.zoo_learning_curves(args.log_folder, args.env, args.algos, args.output)
    elif args.figure == "diagnostics":
        from regmpc.app.diagnostics_plot import episode_history, plot_diagnostics

        history = episode_history(args.source, trusted=args.trusted)
        written = plot_diagnostics(history, args.output, f"diagnostics of {args.source}")
    elif args.figure == "optimisation":
        from regmpc.app.optimisation_plot import plot_optimisation, shipped_planners, trace_optimisation
        from regmpc.common.archive import atomic_destination

        agent = load_agent(args.path, "regmpc", trusted=args.trusted)
        planners = shipped_planners(args.env, args.iterations)
        traces = trace_optimisation(agent, make_env(args.env), planners, args.step, args.seed)
        written = plot_optimisation(traces, args.output, f"{args.env}, {args.path}, step {args.step}")
        if args.json:
            with atomic_destination(pathlib.Path(args.json)) as temporary:
                temporary.write_text(json.dumps([trace.as_dict() for trace in traces], indent=1))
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

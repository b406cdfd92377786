"""Running a benchmark grid: one result folder per run; a complete run is skipped, so a stopped
campaign resumes where it stopped; a failed run is retried once, then reported.

A run's folder holds ``settings.json`` (the run, its settings, versions and machine), SB3's
``monitor.csv`` of the training episodes, ``episodes.csv`` (per training episode: return, length and
what :mod:`regmpc.bench.episode_env` records beside them),
``evaluation.json`` (deterministic episodes of the final agent), ``timing.json`` (seconds of the
whole run split into planning, model fitting, regulariser fitting, environment steps and the
rest) and, written last, ``result.json``: a folder with it is complete. A RegularizedMPC-family
run also keeps its final agent, ``agent.zip`` (plain data; gitignored, as every zip), for
``regmpc evaluate`` to evaluate again, and its final replay buffer, ``replay_buffer.npz`` (every
transition it trained on, no pickle; gitignored), for questions the returns do not answer, such as
whether a Pusher arm pushed the object (benchmarks/pusher_object_motion.py).
"""

from __future__ import annotations

import copy
import datetime
import json
import os
import pathlib
import platform
import shutil
import time
import traceback
from collections.abc import Callable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3.common.callbacks import BaseCallback

from regmpc.bench.checkpoint import (
    EVERY_S,
    RunCheckpoint,
    is_resumable,
    remove_checkpoints,
    resume,
    resume_seed,
)
from regmpc.bench.episode_env import EpisodeStats, TimedEnv, episode_seconds, write_episodes_csv
from regmpc.bench.files import move_aside, read_result, run_lock
from regmpc.bench.grid import RunSpec, changed_fields, load_grid, run_record
from regmpc.common.archive import SavedFileError, atomic_destination
from regmpc.common.configs import with_action_noise
from regmpc.common.cpu import cpuinfo_field
from regmpc.common.mujoco_log import route_mujoco_warnings
from regmpc.models.frozen import resolve_planning_dtype
from regmpc.models.training import resolve_fit_dtype

RESULT = "result.json"
AGENT = "agent.zip"  # the final agent of a RegularizedMPC-family run
REPLAY_BUFFER = "replay_buffer.npz"  # and the transitions it trained on


class EpisodePrinter(BaseCallback):
    """A line per finished training episode: the run, the episode, its return and the time so far."""

    def __init__(self, run_id: str, episodes_before: int = 0) -> None:
        super().__init__()
        self.run_id, self.started, self.episodes = run_id, time.perf_counter(), episodes_before

    def _on_step(self) -> bool:
        for info in self.locals.get("infos", []):
            if "episode" in info:
                self.episodes += 1
                elapsed = time.perf_counter() - self.started
                print(
                    f"  {self.run_id} episode {self.episodes}: return {info['episode']['r']:.1f} ({elapsed:.0f} s)", flush=True
                )
        return True


def write_json(path: pathlib.Path, value: Any) -> None:
    with atomic_destination(path) as temporary:
        temporary.write_text(json.dumps(value, indent=1, default=float))


def is_complete(out: pathlib.Path, spec: RunSpec) -> bool:
    """Whether the run's folder holds its result; one that does not validate is moved aside (and the run redone)."""
    path = out / spec.run_id / RESULT
    if not path.is_file():
        return False
    try:
        read_result(path, spec.run_id)
    except SavedFileError as error:
        move_aside(out, path, error.problem)
        return False
    return True


def run_folder(out: pathlib.Path, spec: RunSpec) -> pathlib.Path:
    """``out / spec.run_id``, refused if it would lie outside ``out`` (a symbolic link inside it)."""
    folder = out / spec.run_id
    if not folder.resolve().is_relative_to(out.resolve()):
        raise ValueError(
            f"{folder} leads outside the campaign folder {out} (to {folder.resolve()}); nothing is written there."
        )
    return folder


def changed_since_run(out: pathlib.Path, spec: RunSpec) -> list[str]:
    """The fields of ``run_record`` in which the grid's run now differs from what its run folder
    recorded (a shipped zoo config or the grid edited since), none for an unreadable record."""
    try:
        recorded = json.loads((out / spec.run_id / "settings.json").read_text())
    except (OSError, ValueError):
        return []
    return changed_fields(recorded, spec)


def make_agent(spec: RunSpec, env: gym.Env) -> Any:
    """The run's agent: a regmpc algorithm of the zoo bridge, or SB3's SAC, TD3 or DDPG."""
    import stable_baselines3

    from regmpc.zoo import zoo_algorithms

    # SB3 writes into policy_kwargs; YAML anchors share dicts between agents
    settings = with_action_noise(copy.deepcopy(spec.settings), int(np.prod(env.action_space.shape)))  # type: ignore[arg-type]
    algorithms = zoo_algorithms()
    if spec.algo in algorithms:
        cls, planner = algorithms[spec.algo]
        settings.setdefault("planner", planner)
    else:
        cls = getattr(stable_baselines3, spec.algo.upper())
    return cls("MlpPolicy", env, seed=spec.seed, verbose=0, **settings)


def versions() -> dict[str, str]:
    from importlib import metadata

    from regmpc.version import __version__

    # regmpc's own version from this source: an editable install's metadata keeps the version it was installed at.
    names = ("torch", "stable-baselines3", "gymnasium", "mujoco", "numpy")
    return {"python": platform.python_version(), "regmpc": __version__, **{name: metadata.version(name) for name in names}}


def execute(spec: RunSpec, out: pathlib.Path, threads: int, checkpoint_every_s: float = EVERY_S) -> dict[str, Any]:
    """Train, evaluate and record one run into ``out / spec.run_id``; return its result. A run
    folder left with a checkpoint of this run (see :mod:`regmpc.bench.checkpoint`) is resumed."""
    import torch

    from regmpc.common.evaluation import evaluate
    from regmpc.version import __version__

    torch.set_num_threads(threads)
    route_mujoco_warnings()
    folder = run_folder(out, spec)
    resumed = resume(out, spec)
    if resumed is None:
        if folder.exists():
            shutil.rmtree(folder)  # what an interrupted attempt left
        folder.mkdir(parents=True)
        write_json(folder / "settings.json", {**run_record(spec), "versions": versions(), "machine": machine(threads)})
        progress: dict[str, Any] = {"run": run_record(spec), "returns": [], "lengths": [], "timing": {}, "resumed": []}
    else:
        agent, progress = resumed
        episodes_done = len(progress["returns"])
        resumed_at = {"episodes": episodes_done, "versions": versions(), "machine": machine(threads), "at": now()}
        progress["resumed"].append(resumed_at)
        print(f"  {spec.run_id} resumes after episode {episodes_done} (its checkpoint)", flush=True)
    from stable_baselines3.common.monitor import Monitor

    timed = TimedEnv(gym.make(spec.task, **spec.env_kwargs))
    stats = EpisodeStats(timed)
    env = Monitor(stats, str(folder / "monitor.csv"), override_existing=resumed is None)
    if resumed is None:
        agent = make_agent(spec, env)
    else:
        agent.set_env(env)
        agent.set_random_seed(resume_seed(spec.seed, episodes_done))
    earlier = dict(progress["timing"])
    started = time.perf_counter()

    def timing_so_far() -> dict[str, float]:
        spent = {f"{key}_s": value for key, value in getattr(agent, "seconds_spent", {}).items()}
        timing = {"total_s": earlier.get("total_s", 0.0) + time.perf_counter() - started}
        timing["env_s"] = earlier.get("env_s", 0.0) + timed.seconds
        return {**timing, **spent}

    def bookkeeping() -> dict[str, Any]:
        returns, lengths = env.get_episode_rewards(), env.get_episode_lengths()
        episodes = {"returns": progress["returns"] + returns, "lengths": progress["lengths"] + lengths}
        complete = stats.columns(progress.get("stats", {}), len(episodes["returns"]))
        return {**progress, **episodes, "stats": complete, "timing": timing_so_far()}

    callbacks: list[BaseCallback] = [EpisodePrinter(spec.run_id, len(progress["returns"]))]
    if is_resumable(agent):
        callbacks.append(RunCheckpoint(folder, bookkeeping, checkpoint_every_s))
    agent.learn(spec.timesteps - agent.num_timesteps, callback=callbacks, reset_num_timesteps=not progress["resumed"])
    final = bookkeeping()
    returns, lengths, timing = final["returns"], final["lengths"], final["timing"]
    seconds = episode_seconds(getattr(agent, "episode_history", []), len(returns))
    write_episodes_csv(folder / "episodes.csv", returns, lengths, {**final["stats"], **seconds})
    timing["other_s"] = timing["total_s"] - sum(value for key, value in timing.items() if key != "total_s")
    write_json(folder / "timing.json", timing)
    if hasattr(agent, "episode_history"):
        write_json(folder / "episode_history.json", agent.episode_history)
    env.close()
    if is_resumable(agent):
        agent.save(folder / AGENT)
        agent.save_replay_buffer(folder / REPLAY_BUFFER)
    started = time.perf_counter()
    evaluation = evaluate(
        agent, gym.make(spec.task, **spec.env_kwargs), spec.eval_episodes, seed=10_000 + spec.seed, progress=False
    )
    write_json(
        folder / "evaluation.json",
        {"returns": evaluation, "seed": 10_000 + spec.seed, "seconds": time.perf_counter() - started, "regmpc": __version__},
    )
    result = {
        "run_id": spec.run_id,
        "episodes": len(returns),
        "train_returns": returns,
        "eval_mean": float(np.mean(evaluation)),
        "timing": timing,
        "finished": now(),
    }
    if progress["resumed"]:
        result["resumed"] = progress["resumed"]
    write_json(folder / RESULT, result)
    remove_checkpoints(folder)
    return result


def now() -> str:
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")


def cpu_model() -> str:
    """The CPU's model name from Linux's /proc/cpuinfo, else what ``platform`` reports."""
    return cpuinfo_field("model name") or platform.processor() or platform.machine()


def machine(threads: int) -> dict[str, Any]:
    """What a run's minutes depend on besides its settings: the CPU (its model, the vector
    instructions torch uses on it) and the precisions ``planning_dtype="auto"`` and ``fit_dtype="auto"``
    resolve to there (bfloat16 only with AMX or an AMD CPU's AVX512-BF16), so timings from two machines are told apart."""
    return {
        "processor": platform.processor() or platform.machine(),
        "cpu_model": cpu_model(),
        "cpu_capability": torch.backends.cpu.get_cpu_capability(),
        "auto_planning_dtype": str(resolve_planning_dtype("auto", "cpu").dtype).removeprefix("torch."),
        "auto_fit_dtype": str(resolve_fit_dtype("auto", "cpu")).removeprefix("torch."),
        "cpus": os.cpu_count(),
        "threads": threads,
    }


def execute_with_retry(spec: RunSpec, out: pathlib.Path, threads: int) -> dict[str, Any]:
    """:func:`execute`, once more if it raises; a second failure is returned (and kept in
    ``<out>/failures/``), not raised, so one broken run never stops a campaign. The run's lock is
    held throughout: a run another process holds is left to it (status "busy"), and one it
    completed meanwhile is not run again."""
    with run_lock(out, spec.run_id) as holder:
        if holder is not None:
            print(f"  {spec.run_id} is being run by {holder} on the same folder; left to it", flush=True)
            return {"run_id": spec.run_id, "status": "busy", "holder": holder}
        failure_file = out / "failures" / f"{spec.run_id.replace('/', '__')}.json"
        failure_file.unlink(missing_ok=True)  # this call retries it
        if is_complete(out, spec):
            return {"status": "done", **read_result(out / spec.run_id / RESULT, spec.run_id)}
        errors = []
        for attempt in (1, 2):
            try:
                return {"status": "done", **execute(spec, out, threads)}
            except Exception:
                errors.append(traceback.format_exc())
                print(f"  {spec.run_id} failed (attempt {attempt} of 2): {errors[-1].strip().splitlines()[-1]}", flush=True)
        failure = {"run_id": spec.run_id, "status": "failed", "errors": errors}
        write_json(failure_file, failure)
        return failure


def run_campaign(
    grid: str | pathlib.Path,
    out: str | pathlib.Path,
    workers: int = 1,
    address: str | None = None,
    cpus_per_run: int = 1,
    agents: Sequence[str] | None = None,
    seeds: Sequence[int] | None = None,
    tasks: Sequence[str] | None = None,
) -> list[dict[str, Any]]:
    """Every run of ``grid`` not yet complete in ``out``: in this process one after another
    (``workers=1``, no ``address``), else as Ray tasks of ``cpus_per_run`` CPUs each on a local Ray
    of ``workers * cpus_per_run`` CPUs or on the cluster at ``address``.

    :param agents: run only these of the grid's agents (None: all).
    :param seeds: run only these seeds (None: all the grid names).
    :param tasks: run only these tasks (None: all).
    :return: the status of every run this call attempted.
    """
    if workers < 1 or cpus_per_run < 1:
        raise ValueError(f"--workers and --cpus-per-run must be at least 1, got {workers} and {cpus_per_run}.")
    runs, out = select_runs(load_grid(grid), agents, seeds, tasks), pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with atomic_destination(out / "grid.yml") as temporary:  # the report lists what the grid asked for
        temporary.write_text(pathlib.Path(grid).read_text())
    complete = {spec.run_id for spec in runs if is_complete(out, spec)}
    pending = [spec for spec in runs if spec.run_id not in complete]
    print(f"{grid}: {len(runs)} runs, {len(complete)} complete in {out}, {len(pending)} to run", flush=True)
    for spec in runs:
        changed = changed_since_run(out, spec) if spec.run_id in complete else []
        if changed:
            print(
                f"  {spec.run_id} is complete but ran with other {', '.join(changed)} than the grid now gives "
                "(see its settings.json): kept and not rerun; delete its folder to rerun it.",
                flush=True,
            )
    if workers == 1 and address is None:
        return [
            _announce(index, len(pending), execute_with_retry(spec, out, cpus_per_run)) for index, spec in enumerate(pending)
        ]
    return _run_on_ray(pending, out, workers, address, cpus_per_run, _announce)


def select_runs(
    runs: list[RunSpec],
    agents: Sequence[str] | None = None,
    seeds: Sequence[int] | None = None,
    tasks: Sequence[str] | None = None,
) -> list[RunSpec]:
    """The runs of ``agents``, ``seeds`` and ``tasks`` (None: every one); one the grid lacks is an error."""
    checks: list[tuple[Sequence[Any] | None, str, set[Any]]] = [
        (agents, "agent", {run.agent for run in runs}),
        (seeds, "seed", {run.seed for run in runs}),
        (tasks, "task", {run.task for run in runs}),
    ]
    for wanted, kind, present in checks:
        missing = sorted(set(wanted or ()) - present)
        if missing:
            listed = ", ".join(map(str, sorted(present)))
            raise ValueError(f"The grid has no {kind} {', '.join(map(str, missing))}; its {kind}s are {listed}.")
    return [
        run
        for run in runs
        if (agents is None or run.agent in agents)
        and (seeds is None or run.seed in seeds)
        and (tasks is None or run.task in tasks)
    ]


def _announce(index: int, total: int, status: dict[str, Any]) -> dict[str, Any]:
    said = {
        "done": lambda: f"final evaluation {status['eval_mean']:.1f}",
        "busy": lambda: f"left to {status['holder']}",
        "failed": lambda: "FAILED twice (see failures/)",
    }[status["status"]]()
    print(f"[{index + 1}/{total}] {status['run_id']}: {said}", flush=True)
    return status


def _run_on_ray(
    pending: list[RunSpec],
    out: pathlib.Path,
    workers: int,
    address: str | None,
    cpus_per_run: int,
    announce: Callable[[int, int, dict[str, Any]], dict[str, Any]],
) -> list[dict[str, Any]]:
    from regmpc.common.extras import require_extra

    require_extra("ray", "bench", "regmpc bench run --workers/--address")
    import ray

    if address is not None:
        ray.init(address=address)
    else:
        ray.init(num_cpus=workers * cpus_per_run, include_dashboard=False, log_to_driver=True)
    try:
        task = ray.remote(num_cpus=cpus_per_run, max_retries=0)(execute_with_retry)
        waiting = [task.remote(spec, out.resolve(), cpus_per_run) for spec in pending]
        statuses: list[dict[str, Any]] = []
        while waiting:
            finished, waiting = ray.wait(waiting, num_returns=1)
            statuses.append(announce(len(statuses), len(pending), ray.get(finished[0])))
        return statuses
    finally:
        ray.shutdown()

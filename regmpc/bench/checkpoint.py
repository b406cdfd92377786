"""A long run's progress, kept between episodes so that a stopped campaign resumes inside a run.

An Ant or PETS run of the paper's grids takes one to several hours here, longer than a session on
a shared machine may last. While a RegularizedMPC-family run (regmpc, regmpc_adam, ..., pets) learns,
``RunCheckpoint`` saves, at the first episode boundary after every ``every_s`` seconds (after the
model was fitted on the episode just played; with a fit every n steps, at the first fit that falls on an
episode boundary), the agent (``agent.zip``, weights and settings as
data), its replay buffer (``replay_buffer.npz``) and the run's bookkeeping (``progress.json``: the
episodes so far, the seconds spent, the run it belongs to) into ``<run folder>/checkpoint/``.
The folder is replaced whole (written beside it, then moved), so a save that stops half-way leaves
the previous checkpoint. A run that starts again with a checkpoint of its own configuration goes on
from there; the run folder's ``result.json`` then lists where it resumed. The checkpoint is
removed when the run completes.

A resumed run goes on from the checkpoint's models and data, but it is not the run an
uninterrupted process would have made: the random streams are seeded anew at each resume (from
the run's seed and the episodes done, so a resume replays itself), and the model optimisers' state
is not kept. SB3's agents (SAC, TD3, DDPG; their runs take minutes here) are not checkpointed:
their archives hold pickled objects, and loading one runs code from the file, which a campaign
folder from elsewhere must not be able to do.
"""

from __future__ import annotations

import json
import pathlib
import shutil
import time
from typing import Any

from stable_baselines3.common.callbacks import BaseCallback

from regmpc.bench.files import move_aside, read_progress
from regmpc.bench.grid import RunSpec, changed_fields
from regmpc.common.archive import atomic_destination

CHECKPOINT = "checkpoint"
EVERY_S = 600.0  # seconds between checkpoints: a stopped run loses at most this, plus an episode
RESUME_SEED_STRIDE = 100_000  # seed of a resume: run seed + stride * episodes done (evaluation uses 10 000 + seed)


def is_resumable(agent: Any) -> bool:
    """Whether ``agent`` saves and loads without pickles (the RegularizedMPC family)."""
    from regmpc.regmpc.regmpc import RegularizedMPC

    return isinstance(agent, RegularizedMPC)


def resume_seed(run_seed: int, episodes_done: int) -> int:
    return run_seed + RESUME_SEED_STRIDE * episodes_done


class RunCheckpoint(BaseCallback):
    """Saves the run into ``folder / CHECKPOINT`` at rollout starts (RegularizedMPC fits its model
    between an episode's end and the next rollout) once ``every_s`` seconds have passed since the
    last save.

    :param bookkeeping: called at each save for the run's own records (episodes, seconds, the run);
        stored as ``progress.json``.
    """

    def __init__(self, folder: pathlib.Path, bookkeeping: Any, every_s: float = EVERY_S) -> None:
        super().__init__()
        self.folder, self.bookkeeping, self.every_s = folder, bookkeeping, every_s
        self.last_save = time.perf_counter()
        self.at_episode_start = True

    def _on_rollout_start(self) -> None:
        # A fit every n steps (train_freq) starts rollouts inside episodes too; a resume restarts the environment, so
        # only a rollout that starts a new episode in every environment is a place to save.
        if self.num_timesteps > 0 and self.at_episode_start and time.perf_counter() - self.last_save >= self.every_s:
            self.save()

    def _on_step(self) -> bool:
        self.at_episode_start = bool(self.locals["dones"].all())
        return True

    def save(self) -> None:
        partial, current, previous = (self.folder / f"{CHECKPOINT}{suffix}" for suffix in (".partial", "", ".previous"))
        shutil.rmtree(partial, ignore_errors=True)
        partial.mkdir()
        agent: Any = self.model
        agent.save(partial / "agent.zip")
        agent.save_replay_buffer(partial / "replay_buffer.npz")
        (partial / "progress.json").write_text(json.dumps(self.bookkeeping(), indent=1))
        shutil.rmtree(previous, ignore_errors=True)
        if current.exists():
            current.rename(previous)
        partial.rename(current)
        shutil.rmtree(previous, ignore_errors=True)
        self.last_save = time.perf_counter()


def checkpoint_folder(run_folder: pathlib.Path) -> pathlib.Path | None:
    """The run's last complete checkpoint (the previous one if a save stopped between its two moves)."""
    for name in (CHECKPOINT, f"{CHECKPOINT}.previous"):
        candidate = run_folder / name
        if (candidate / "progress.json").exists():
            return candidate
    return None


def load_checkpointed_agent(cls: Any, checkpoint: pathlib.Path) -> Any:
    """The checkpoint's agent with its replay buffer, without an environment (no pickle is read)."""
    agent = cls.load(checkpoint / "agent.zip")
    agent.load_replay_buffer(checkpoint / "replay_buffer.npz")
    return agent


def keep_monitor_rows(monitor_csv: pathlib.Path, episodes: int) -> None:
    """Cut SB3's ``monitor.csv`` back to its two header lines and the first ``episodes`` rows (the
    episodes the checkpoint knows), so the resumed run appends after them."""
    lines = monitor_csv.read_text().splitlines(keepends=True) if monitor_csv.exists() else []
    if len(lines) < 2:
        raise ValueError(f"{monitor_csv} has no SB3 monitor header; the checkpoint beside it cannot be resumed")
    with atomic_destination(monitor_csv) as temporary:
        temporary.write_text("".join(lines[: 2 + episodes]))


def remove_checkpoints(run_folder: pathlib.Path) -> None:
    for suffix in ("", ".previous", ".partial"):
        shutil.rmtree(run_folder / f"{CHECKPOINT}{suffix}", ignore_errors=True)


def resume(out: pathlib.Path, spec: RunSpec) -> tuple[Any, dict[str, Any]] | None:
    """The agent (without an environment) and bookkeeping of the run folder's checkpoint, if it has
    one of this run's configuration that loads (its monitor.csv then cut back to the checkpoint's
    episodes); else None, and the run starts again. A checkpoint that does not load is moved aside
    (see :func:`regmpc.bench.files.move_aside`), not deleted and not retried."""
    from regmpc.zoo import zoo_algorithms

    folder = out / spec.run_id
    checkpoint = checkpoint_folder(folder)
    if checkpoint is None:
        return None
    try:
        progress = read_progress(checkpoint / "progress.json")
        if changed_fields(progress["run"], spec):
            print(f"  {spec.run_id}: its checkpoint has other settings than the grid gives; the run starts again", flush=True)
            return None
        agent = load_checkpointed_agent(zoo_algorithms()[spec.algo][0], checkpoint)
        keep_monitor_rows(folder / "monitor.csv", len(progress["returns"]))
    except (OSError, ValueError) as error:  # SavedFileError among them
        move_aside(out, checkpoint, " ".join(str(error).split()))
        return None
    for part in agent.seconds_spent:
        agent.seconds_spent[part] = progress["timing"].get(f"{part}_s", 0.0)
    return agent, progress

"""A stopped run resumes from its checkpoint: the episodes before it are kept, the run completes,
and the checkpoint goes; a checkpoint of other settings, or an SB3 agent, starts from scratch."""

import dataclasses
import json
import pathlib

import pytest

from regmpc.bench.checkpoint import RunCheckpoint
from regmpc.bench.grid import load_grid
from regmpc.bench.run import execute
from regmpc.regmpc.regmpc import RegularizedMPC

SMOKE = pathlib.Path(__file__).parent.parent / "benchmarks" / "grids" / "smoke.yml"


class Stopped(Exception):
    pass


def smoke_run(agent: str):
    return next(spec for spec in load_grid(SMOKE) if spec.agent == agent)  # Pendulum-v1: 3 episodes of 50 steps


@pytest.fixture
def stop_after_first_checkpoint(monkeypatch):
    save = RunCheckpoint.save

    def save_then_stop(self):
        save(self)
        raise Stopped

    monkeypatch.setattr(RunCheckpoint, "save", save_then_stop)
    return monkeypatch


@pytest.mark.parametrize("agent", ["cem_dae", "pets"])
def test_a_stopped_run_resumes_after_its_last_checkpoint(agent, tmp_path, stop_after_first_checkpoint, capsys):
    spec = smoke_run(agent)
    with pytest.raises(Stopped):
        execute(spec, tmp_path, threads=1, checkpoint_every_s=0.0)
    folder = tmp_path / spec.run_id
    progress = json.loads((folder / "checkpoint" / "progress.json").read_text())
    assert len(progress["returns"]) == 1 and not (folder / "result.json").exists()  # saved once the model had fitted episode 1
    stop_after_first_checkpoint.undo()

    result = execute(spec, tmp_path, threads=1, checkpoint_every_s=0.0)
    assert "resumes after episode 1" in capsys.readouterr().out
    assert result["episodes"] == 3 and result["train_returns"][0] == progress["returns"][0]
    assert [entry["episodes"] for entry in result["resumed"]] == [1]
    monitor_rows = (folder / "monitor.csv").read_text().splitlines()[2:]
    assert [float(row.split(",")[0]) for row in monitor_rows] == pytest.approx(result["train_returns"], abs=1e-5)
    assert len(json.loads((folder / "episode_history.json").read_text())) == 3
    assert result["timing"]["total_s"] > progress["timing"]["total_s"]
    assert result["timing"]["model_fit_s"] > progress["timing"]["model_fit_s"] > 0
    assert not any(folder.glob("checkpoint*")) and (folder / "result.json").exists()


def test_a_checkpoint_of_other_settings_is_not_resumed(tmp_path, stop_after_first_checkpoint, capsys):
    spec = smoke_run("adam")
    with pytest.raises(Stopped):
        execute(spec, tmp_path, threads=1, checkpoint_every_s=0.0)
    stop_after_first_checkpoint.undo()
    edited = json.loads(json.dumps(spec.settings))
    edited["horizon"] = 4
    result = execute(type(spec)(**{**spec.__dict__, "settings": edited}), tmp_path, threads=1, checkpoint_every_s=0.0)
    assert "checkpoint has other settings than the grid gives" in capsys.readouterr().out
    assert "resumed" not in result and result["episodes"] == 3


def test_sb3_agents_are_not_checkpointed(tmp_path, stop_after_first_checkpoint):
    result = execute(smoke_run("sac"), tmp_path, threads=1, checkpoint_every_s=0.0)  # would raise Stopped at a save
    assert result["episodes"] == 3


def test_a_checkpoint_that_does_not_load_is_not_resumed(tmp_path, stop_after_first_checkpoint, capsys):
    spec = smoke_run("adam")
    with pytest.raises(Stopped):
        execute(spec, tmp_path, threads=1, checkpoint_every_s=0.0)
    stop_after_first_checkpoint.undo()
    (tmp_path / spec.run_id / "checkpoint" / "agent.zip").write_bytes(b"not a zip")
    result = execute(spec, tmp_path, threads=1, checkpoint_every_s=0.0)
    assert "does not validate" in capsys.readouterr().out
    assert "resumed" not in result and result["episodes"] == 3
    (kept,) = (tmp_path / "damaged").iterdir()  # moved aside, not deleted
    assert (kept / "agent.zip").read_bytes() == b"not a zip"


def test_a_save_stopped_between_its_two_moves_resumes_from_the_previous_checkpoint(tmp_path, stop_after_first_checkpoint):
    spec = smoke_run("adam")
    with pytest.raises(Stopped):
        execute(spec, tmp_path, threads=1, checkpoint_every_s=0.0)
    stop_after_first_checkpoint.undo()
    folder = tmp_path / spec.run_id
    (folder / "checkpoint").rename(folder / "checkpoint.previous")  # the old one moved aside, the new one not yet in place
    result = execute(spec, tmp_path, threads=1, checkpoint_every_s=0.0)
    assert [entry["episodes"] for entry in result["resumed"]] == [1] and result["episodes"] == 3
    assert not any(folder.glob("checkpoint*"))


def progress_without(key):
    def damage(checkpoint):
        progress = json.loads((checkpoint / "progress.json").read_text())
        del progress[key]
        (checkpoint / "progress.json").write_text(json.dumps(progress))

    return damage


def module_in_settings(checkpoint):
    import zipfile

    with zipfile.ZipFile(checkpoint / "agent.zip") as archive:
        contents = {name: archive.read(name) for name in archive.namelist()}
    data = json.loads(contents["data"])
    data["settings"]["policy"] = "this:Zen-v0"  # Gymnasium would import the module `this`
    contents["data"] = json.dumps(data).encode()
    with zipfile.ZipFile(checkpoint / "agent.zip", "w") as archive:
        for name, content in contents.items():
            archive.writestr(name, content)


@pytest.mark.parametrize(
    "damage",
    [
        lambda checkpoint: (checkpoint / "progress.json").write_text("[1, 2]"),
        progress_without("timing"),
        lambda checkpoint: (checkpoint / "replay_buffer.npz").write_bytes(b""),
        module_in_settings,
    ],
    ids=["progress-a-list", "progress-without-timing", "empty-buffer", "module-in-settings"],
)
def test_a_damaged_checkpoint_is_moved_aside_once_and_the_run_redone(tmp_path, stop_after_first_checkpoint, capsys, damage):
    import sys

    spec = smoke_run("adam")
    with pytest.raises(Stopped):
        execute(spec, tmp_path, threads=1, checkpoint_every_s=0.0)
    stop_after_first_checkpoint.undo()
    damage(tmp_path / spec.run_id / "checkpoint")
    imported_before = "this" in sys.modules
    result = execute(spec, tmp_path, threads=1, checkpoint_every_s=0.0)
    assert "does not validate" in capsys.readouterr().out
    (kept,) = (tmp_path / "damaged").iterdir()  # the damaged checkpoint, whole
    assert sorted(path.name for path in kept.iterdir()) == ["agent.zip", "progress.json", "replay_buffer.npz"]
    assert "resumed" not in result and result["episodes"] == 3
    assert ("this" in sys.modules) == imported_before  # nothing named in the file was imported


def test_with_a_fit_every_n_steps_a_checkpoint_falls_on_an_episode_boundary(tmp_path, stop_after_first_checkpoint):
    spec = smoke_run("cem_dae")
    spec = dataclasses.replace(spec, settings={**spec.settings, "train_freq": 20})  # fits at 60 and 80 fall inside episodes
    with pytest.raises(Stopped):
        execute(spec, tmp_path, threads=1, checkpoint_every_s=0.0)
    checkpoint = tmp_path / spec.run_id / "checkpoint"
    assert len(json.loads((checkpoint / "progress.json").read_text())["returns"]) == 2
    assert RegularizedMPC.load(checkpoint / "agent.zip").num_timesteps == 100  # the first fit at an episode's end
    stop_after_first_checkpoint.undo()
    assert execute(spec, tmp_path, threads=1, checkpoint_every_s=0.0)["episodes"] == 3

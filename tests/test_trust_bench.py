"""A benchmark campaign against careless and hostile input, second round (issue 45): grid names that
escape --out, grids that repeat themselves, two runners on one folder, and damaged files left in
it; each case once failed on 0.5.4."""

import json
import pathlib

import pytest

from regmpc.app.cli import main
from regmpc.bench.files import run_lock
from regmpc.bench.grid import load_grid
from regmpc.bench.run import execute, execute_with_retry, run_campaign
from regmpc.common.archive import SavedFileError

SMOKE = pathlib.Path(__file__).parent.parent / "benchmarks" / "grids" / "smoke.yml"
TINY = (
    "    settings: {horizon: 5, model_epochs: 1, batch_size: 32, learning_starts: 50,\n"
    "               planner_kwargs: {iterations: 1, n_restarts: 2}, regularizer: none,\n"
    "               dynamics_kwargs: {hidden_sizes: [16]}}\n"
)


def grid_file(tmp_path, agent="adam", task="Pendulum-v1", seeds="[0]", agents_extra=""):
    path = tmp_path / "grid.yml"
    path.write_text(
        f"seeds: {seeds}\neval_episodes: 1\ntasks:\n  {task}: {{timesteps: 100, env_kwargs: {{max_episode_steps: 50}}}}\n"
        f"agents:\n  {agent}:\n    algo: regmpc_adam\n{TINY}{agents_extra}"
    )
    return path


# ----------------------------------------------------------------------------- 2 and 7: names and seeds
@pytest.mark.parametrize(
    "change, message",
    [
        (dict(agent='"../../victim"'), r"agent '../../victim' is not a name the grid takes"),
        (dict(agent='"a/b"'), r"agent 'a/b' is not a name"),
        (dict(agent="7"), r"agent 7 is not a name"),
        (dict(task='".."'), r"task '..' is not a name the grid takes: a registered environment id"),
        (dict(task='"this:Zen-v0"'), r"task 'this:Zen-v0' is not a name"),
        (dict(seeds="[0, 0]"), r"seeds name a seed twice \(\[0, 0\]\)"),
        (dict(seeds="[-1]"), r"seeds must be a non-empty list of integers in \[0, 2\*\*32\), got \[-1\]"),
        (dict(seeds="[true]"), r"got \[True\]"),
        (dict(seeds="[1.5]"), r"got \[1.5\]"),
        (dict(agents_extra="  adam:\n    algo: regmpc\n"), r"'adam' given twice in one mapping"),
    ],
)
def test_a_grid_is_checked_when_it_is_read(tmp_path, change, message):
    grid = grid_file(tmp_path, **change)
    with pytest.raises(SavedFileError, match=message) as raised:
        load_grid(grid)
    assert str(raised.value).startswith(f"{grid}: ")


def test_a_grid_whose_names_escape_the_output_folder_touches_nothing_outside_it(tmp_path, capsys):
    victim = tmp_path / "victim" / "seed0"
    victim.mkdir(parents=True)
    (victim / "thesis.tex").write_text("years of work")
    out = tmp_path / "campaigns" / "one"
    grid = grid_file(tmp_path, agent='"../../victim"')
    assert main(["bench", "run", str(grid), "--out", str(out)]) == 2
    assert "is not a name the grid takes" in capsys.readouterr().err
    assert (victim / "thesis.tex").read_text() == "years of work"


def test_a_run_folder_that_a_link_leads_outside_is_refused(tmp_path):
    outside = tmp_path / "outside"
    (outside / "adam" / "seed0").mkdir(parents=True)
    (outside / "adam" / "seed0" / "keep.txt").write_text("mine")
    out = tmp_path / "out"
    out.mkdir()
    (out / "Pendulum-v1").symlink_to(outside, target_is_directory=True)
    (spec,) = load_grid(grid_file(tmp_path))
    with pytest.raises(ValueError, match="leads outside the campaign folder"):
        execute(spec, out, threads=1)
    assert (outside / "adam" / "seed0" / "keep.txt").read_text() == "mine"


# ----------------------------------------------------------------------------- 4: two runners, one folder
def test_a_run_another_runner_holds_is_left_to_it(tmp_path, capsys):
    (spec,) = load_grid(grid_file(tmp_path))
    out = tmp_path / "out"
    with run_lock(out, spec.run_id) as holder:
        assert holder is None  # this "runner" holds it
        status = execute_with_retry(spec, out, threads=1)
        statuses = run_campaign(tmp_path / "grid.yml", out)
    assert status["status"] == "busy" and "process" in status["holder"]
    assert [s["status"] for s in statuses] == ["busy"] and not (out / spec.run_id).exists()
    assert "is being run by process" in capsys.readouterr().out
    assert main(["bench", "run", str(tmp_path / "grid.yml"), "--out", str(out)]) == 0  # released: it runs now
    assert (out / spec.run_id / "result.json").is_file()


# ----------------------------------------------------------------------------- 5: damaged results
@pytest.fixture(scope="module")
def complete(tmp_path_factory):
    folder = tmp_path_factory.mktemp("complete")
    grid = grid_file(folder)
    assert main(["bench", "run", str(grid), "--out", str(folder / "out")]) == 0
    return grid, folder / "out"


@pytest.mark.parametrize("damage", ["{", "[1, 2]", '{"run_id": "Pendulum-v1/adam/seed0"}'])
def test_a_result_that_does_not_validate_is_moved_aside_and_the_run_redone(complete, tmp_path, damage, capsys):
    import shutil

    grid, original = complete
    out = tmp_path / "out"
    shutil.copytree(original, out)
    result = out / "Pendulum-v1" / "adam" / "seed0" / "result.json"
    result.write_text(damage)
    capsys.readouterr()
    assert main(["bench", "report", str(out)]) == 0
    said = capsys.readouterr().out
    assert f"skipped a damaged run: {result}: " in said
    assert main(["bench", "run", str(grid), "--out", str(out)]) == 0
    said = capsys.readouterr().out
    assert "0 complete" in said and "does not validate" in said and str(out / "damaged") in said
    (kept,) = (out / "damaged").iterdir()
    assert kept.read_text() == damage and json.loads(result.read_text())["episodes"] == 2

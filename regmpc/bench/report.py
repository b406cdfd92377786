"""The report of a benchmark campaign: learning curves (PNG, one panel per task) and a markdown table
with interquartile means and stratified-bootstrap confidence intervals over seeds, from rliable.

Returns are compared per task (no normalisation across tasks), so each table row is one agent on
one task, its seeds the runs. Runs the grid asked for but the folder lacks are listed as missing,
unless a folder of the same report holds a run of the same task, seed and settings under another
agent's name (an ablation's row that a shipped config later adopted): that run is counted for both
names, and the report says so. Finals that regmpc 0.5.0 or earlier evaluated (replaying one set of
planning draws at every step) are marked in their row.
"""

from __future__ import annotations

import pathlib
import re
from collections.abc import Sequence
from typing import Any

import numpy as np

from regmpc.bench.files import read_json_file, read_result
from regmpc.bench.grid import RunSpec, changed_fields, configuration, load_grid
from regmpc.bench.intervals import cell, curve_band, interval, trailing_mean
from regmpc.bench.run import RESULT
from regmpc.common.archive import SavedFileError, atomic_destination

EARLIER = " (earlier settings)"
REPLAYED_UP_TO = (0, 5, 0)  # the last regmpc whose deterministic predict replayed the seed's draws at every step


def release(version: str) -> tuple[int, int, int]:
    """``"0.5.1"`` (or ``"0.5.1.dev0"``) -> ``(0, 5, 1)``."""
    found = re.match(r"(\d+)\.(\d+)\.(\d+)", version)
    if found is None:
        raise ValueError(f"Not a version of the form MAJOR.MINOR.PATCH: {version!r}.")
    major, minor, patch = found.groups()
    return int(major), int(minor), int(patch)


def evaluated_with_replayed_draws(settings: dict[str, Any], outcome: dict[str, Any], evaluation: dict[str, Any]) -> bool:
    """Whether a run's final evaluation (its ``evaluation.json``) came from a RegularizedMPC-family
    agent of regmpc 0.5.0 or earlier, whose ``deterministic=True`` reseeded the planner with the
    agent's seed alone at every step, so every step planned from the same draws. Files written
    before evaluation.json named its version: the version that last resumed the run, else started it."""
    from regmpc.zoo import zoo_algorithms

    if settings["algo"] not in zoo_algorithms():
        return False
    started_or_resumed = [settings["versions"], *(resumed["versions"] for resumed in outcome.get("resumed", []))]
    version = evaluation.get("regmpc") or started_or_resumed[-1]["regmpc"]
    return release(version) <= REPLAYED_UP_TO


def _read_run(out: pathlib.Path, folder: pathlib.Path) -> tuple[dict[str, Any], dict[str, Any]]:
    """One complete run's entry of :func:`read_runs`, and its settings.json.

    :raises SavedFileError: one of its files is damaged (naming it)."""
    settings, evaluation = (read_json_file(folder / name) for name in ("settings.json", "evaluation.json"))
    outcome, timing = read_result(folder / RESULT), read_json_file(folder / "timing.json")
    for name, value, keys in (
        ("settings.json", settings, ("task", "agent", "algo", "seed", "timesteps", "versions")),
        ("evaluation.json", evaluation, ("returns",)),
    ):
        if not isinstance(value, dict) or any(key not in value for key in keys):
            raise SavedFileError(folder / name, f"it lacks one of {', '.join(keys)}.")
    run = {
        "seed": settings["seed"],
        "train": outcome["train_returns"],
        "finished": outcome.get("finished", ""),
        "eval": evaluation["returns"],
        "replayed_draws": evaluated_with_replayed_draws(settings, outcome, evaluation),
        "timing": timing,
        "timesteps": settings["timesteps"],
        "record": settings,
        "path": f"{out}/{folder.relative_to(out)}",
        "forward_velocity": episode_column(folder / "episodes.csv", "forward_velocity"),
    }
    return run, settings


def episode_column(path: pathlib.Path, column: str) -> list[float] | None:
    """One column of a run's ``episodes.csv`` (a number per episode), or None where the run did not record it."""
    try:
        header, *rows = path.read_text().split()
    except OSError:
        return None
    names = header.split(",")
    if column not in names:
        return None
    index = names.index(column)
    try:
        return [float(row.split(",")[index]) for row in rows]
    except (IndexError, ValueError):
        raise SavedFileError(path, f"its {column} column is not a number per episode.") from None


def read_runs(out: pathlib.Path, grid: Sequence[RunSpec] = ()) -> dict[tuple[str, str], list[dict[str, Any]]]:
    """Complete runs in ``out`` grouped by (task, agent): each its settings, training returns,
    evaluation returns and timing. A run whose recorded settings differ from what ``grid`` gives
    now (a shipped config changed since it ran) is grouped apart, as ``<agent> (earlier settings)``,
    so seeds of two configurations are never pooled."""
    specs = {(spec.task, spec.agent, spec.seed): spec for spec in grid}
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for result in sorted(out.glob(f"*/*/seed*/{RESULT}")):
        folder = result.parent
        try:
            run, settings = _read_run(out, folder)
        except SavedFileError as error:
            print(f"skipped a damaged run: {' '.join(str(error).split())} (`regmpc bench run` redoes it)", flush=True)
            continue
        spec = specs.get((settings["task"], settings["agent"], settings["seed"]))
        agent = settings["agent"] + (EARLIER if spec is not None and changed_fields(settings, spec) else "")
        groups.setdefault((settings["task"], agent), []).append(run)
    return groups


LONG_RUN_EPISODES = 20  # from this many training episodes a run's later windows are tabulated
LATER_WINDOWS = ((21, 25), (46, 50))  # first and last episodes, counted from 1: BRO's and DroQ's step budgets


def window_cell(series: Sequence[Sequence[float]], first: int, last: int, decimals: int = 0) -> str:
    """The interval cell of each run's mean of episodes ``first`` to ``last`` (counted from 1), or "-" where a run
    did not reach ``last``. :param series: one per-episode sequence per seed."""
    if min(len(values) for values in series) < last:
        return "-"
    return cell(interval(np.array([np.mean(values[first - 1 : last]) for values in series])), decimals)


def velocity_table(groups: dict[tuple[str, str], list[dict[str, Any]]]) -> list[str]:
    """Lines of a table of the torso's mean forward velocity over episodes 8-10 for the groups whose runs
    all recorded it (MuJoCo locomotion: it shows walking whatever reward was paid), and over each window in
    ``LATER_WINDOWS`` where such a group's runs are long and all reached it; none without such groups."""
    recorded: dict[tuple[str, str], list[list[float]]] = {}
    for key, runs in sorted(groups.items()):
        velocities = [run.get("forward_velocity") or [] for run in runs]
        if all(len(velocity) >= 10 for velocity in velocities):
            recorded[key] = velocities
    if not recorded:
        return []
    long_runs = any(min(len(velocity) for velocity in velocities) >= LONG_RUN_EPISODES for velocities in recorded.values())
    windows = ((8, 10), *(LATER_WINDOWS if long_runs else ()))
    rows = [
        f"| {task} | {agent} | {len(velocities)} | " + " | ".join(window_cell(velocities, a, b, 2) for a, b in windows) + " |"
        for (task, agent), velocities in recorded.items()
    ]
    return [
        "",
        "Mean forward velocity of the torso (m/s), " + ", ".join(f"episodes {a}-{b}" for a, b in windows) + ":",
        "",
        "| task | agent | seeds | " + " | ".join(f"eps {a}-{b}" for a, b in windows) + " |",
        "|---|---|---|" + "---|" * len(windows),
        *rows,
    ]


def later_table(groups: dict[tuple[str, str], list[dict[str, Any]]]) -> list[str]:
    """Lines of a table of the later training episodes of the groups whose runs are long (at least
    ``LONG_RUN_EPISODES`` each): the mean return of the last 20 episodes (the paper's Fig. 6 metric) and
    of each window in ``LATER_WINDOWS`` the runs reached; none without such groups."""
    rows = []
    for (task, agent), runs in sorted(groups.items()):
        train = [run["train"] for run in runs]
        episodes = min(len(values) for values in train)
        if episodes >= LONG_RUN_EPISODES:
            cells = [window_cell(train, episodes - 19, episodes)]
            cells += [window_cell(train, first, last) for first, last in LATER_WINDOWS]
            rows.append(f"| {task} | {agent} | {len(runs)} | {episodes} | " + " | ".join(cells) + " |")
    if not rows:
        return []
    return [
        "",
        f"Later training episodes (runs of {LONG_RUN_EPISODES} or more): the mean return of the last 20 episodes all "
        "seeds reached (the paper's Fig. 6), and of later windows where reached:",
        "",
        "| task | agent | seeds | episodes | last 20 | " + " | ".join(f"eps {a}-{b}" for a, b in LATER_WINDOWS) + " |",
        "|---|---|---|---|---|" + "---|" * len(LATER_WINDOWS),
        *rows,
    ]


def is_earlier(agent: str) -> bool:
    return EARLIER[:-1] in agent


def split_earlier(groups: dict[tuple[str, str], list[dict[str, Any]]]) -> dict[tuple[str, str], list[dict[str, Any]]]:
    """``groups`` with each earlier-settings group split by configuration, so runs of two configs that
    have both been replaced since (from two folders, or one folder whose config changed twice) are not
    pooled: the oldest config keeps ``<agent> (earlier settings)``, the next ``(earlier settings 2)``..."""
    split: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for (task, agent), runs in groups.items():
        if not agent.endswith(EARLIER):
            split[(task, agent)] = runs
            continue
        configs: list[tuple[dict[str, Any], list[dict[str, Any]]]] = []
        for run in sorted(runs, key=lambda run: run["finished"]):
            config = configuration(run["record"])
            same = next((members for seen, members in configs if seen == config), None)
            if same is None:
                configs.append((config, [run]))
            else:
                same.append(run)
        for index, (_, members) in enumerate(configs):
            label = agent if index == 0 else f"{agent[:-1]} {index + 1})"
            split[(task, label)] = members
    return split


def same_runs_elsewhere(
    missing: Sequence[RunSpec], groups: dict[tuple[str, str], list[dict[str, Any]]]
) -> list[tuple[RunSpec, dict[str, Any]]]:
    """For each missing run, the first complete run (of any folder read) whose record differs from
    it in the agent's name alone, if there is one."""
    found = []
    for spec in missing:
        for (_, agent), runs in sorted(groups.items()):
            if is_earlier(agent):
                continue
            match = next((run for run in runs if changed_fields(run["record"], spec) == ["agent"]), None)
            if match is not None:
                found.append((spec, match))
                break
    return found


def report(
    campaigns: Sequence[str | pathlib.Path],
    destination: str | pathlib.Path | None = None,
    curves_episodes: int | None = None,
    agents: Sequence[str] | None = None,
    tasks: Sequence[str] | None = None,
    curve_window: int = 1,
) -> pathlib.Path:
    """Write ``report.md`` and ``curves.png`` of the runs of one or more campaign folders (agents of
    the same name on the same task pooled; runs of an earlier config apart, see :func:`read_runs`)
    into ``destination`` (default: the first folder); return the markdown's path.

    :param agents: report only these agents (a claim's comparison: a figure a reader can tell apart).
    :param tasks: report only these tasks.
    :param curve_window: draw each episode's mean over it and the episodes before it, this many in all
        (20: the paper's Fig. 6, "the average return over the last 20 episodes"); 1 draws each episode.

    :raises ValueError: rliable (the zoo extra) is not installed, a folder is not there, or ``curve_window`` is below 1."""
    from regmpc.common.extras import require_extra
    from regmpc.common.figures import new_figure, save_figure

    require_extra("rliable", "zoo", "regmpc bench report")
    if curve_window < 1:
        raise ValueError(f"--curve-window is a number of episodes, at least 1; got {curve_window}.")

    folders = [pathlib.Path(folder) for folder in campaigns]
    for folder in folders:
        if not folder.is_dir():
            raise ValueError(f"No campaign folder {folder}.")
    out = pathlib.Path(destination) if destination is not None else folders[0]
    out.mkdir(parents=True, exist_ok=True)
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    expected: list[RunSpec] = []
    for folder in folders:
        grid = load_grid(folder / "grid.yml") if (folder / "grid.yml").is_file() else []
        for key, runs in read_runs(folder, grid).items():
            groups.setdefault(key, []).extend(runs)
        expected += grid
    groups = split_earlier(groups)
    done = {(task, agent, run["seed"]) for (task, agent), runs in groups.items() for run in runs if not is_earlier(agent)}
    earlier = sorted(
        f"{task}/{agent.split(EARLIER[:-1])[0]}/seed{run['seed']}"
        for (task, agent), runs in groups.items()
        if is_earlier(agent)
        for run in runs
    )
    expected = list({spec.run_id: spec for spec in expected}.values())  # folders of one grid name a run once
    missing = [spec for spec in expected if (spec.task, spec.agent, spec.seed) not in done]
    stand_ins = same_runs_elsewhere(missing, groups)
    for spec, run in stand_ins:
        groups.setdefault((spec.task, spec.agent), []).append(run)
        done.add((spec.task, spec.agent, spec.seed))
    missing = [spec for spec in missing if (spec.task, spec.agent, spec.seed) not in done]
    for wanted, field in ((agents, 1), (tasks, 0)):
        if wanted is None:
            continue
        # A name the grids ask for but no run has yet is listed as missing; a name neither has is refused.
        unknown = sorted(set(wanted) - {key[field] for key in groups} - {(spec.task, spec.agent)[field] for spec in expected})
        if unknown:
            present = ", ".join(sorted({key[field] for key in groups}))
            raise ValueError(f"No runs of {', '.join(unknown)} in {', '.join(map(str, folders))}; there are {present}.")
        named = {*wanted, *(name.split(EARLIER[:-1])[0] for name in wanted)}  # an earlier-settings row names its runs' agent
        groups = {key: runs for key, runs in groups.items() if key[field] in wanted}
        expected, missing = (
            [spec for spec in specs if (spec.task, spec.agent)[field] in wanted] for specs in (expected, missing)
        )
        stand_ins = [(spec, run) for spec, run in stand_ins if (spec.task, spec.agent)[field] in wanted]
        earlier = [run_id for run_id in earlier if (run_id.rsplit("/", 2)[0], run_id.rsplit("/", 2)[1])[field] in named]
        done = {key for key in done if key[field] in wanted}
    failed = sorted(path.stem.replace("__", "/") for folder in folders for path in (folder / "failures").glob("*.json"))
    lines = [
        f"Campaign {', '.join(map(str, folders))}: {len(done)} complete runs"
        + (f" ({len(expected) - len(missing)} of the {len(expected)} its grids name)" if expected else "")
        + ".",
        "",
        "IQM over seeds with 95% stratified-bootstrap intervals (rliable); one seed: its value alone.",
        "'eps 1-10' is the mean training return of the first 10 episodes, 'eps 8-10' of episodes 8 to 10,",
        "'final' the mean return of the final agent's deterministic evaluation episodes.",
        "",
        "| task | agent | seeds | episodes | eps 1-10 | eps 8-10 | final | minutes per run |",
        "|---|---|---|---|---|---|---|---|",
    ]
    tasks = sorted({task for task, _ in groups})
    figure, axes = new_figure(1, max(len(tasks), 1), size=(6.0 * max(len(tasks), 1), 4.4))
    axes = np.atleast_1d(axes).ravel()
    any_replayed = False
    for column, task in enumerate(tasks):
        axis = axes[column]
        for (group_task, agent), runs in sorted(groups.items()):
            if group_task != task:
                continue
            episodes = min(len(run["train"]) for run in runs)
            train = np.array([run["train"][:episodes] for run in runs])
            first = np.array([np.mean(run["train"][:10]) for run in runs])
            late = np.array([np.mean(run["train"][7:10]) if len(run["train"]) >= 10 else np.nan for run in runs])
            final = np.array([np.mean(run["eval"]) for run in runs])
            minutes = np.mean([run["timing"]["total_s"] for run in runs]) / 60
            late_cell = cell(interval(late)) if np.isfinite(late).all() else "-"
            replayed = sum(run["replayed_draws"] for run in runs)
            replayed_note = f" (replayed draws: {replayed} of {len(runs)})" if replayed else ""
            lines.append(
                f"| {task} | {agent} | {len(runs)} | {episodes} | {cell(interval(first))} | {late_cell} | "
                f"{cell(interval(final))}{replayed_note} | {minutes:.1f} |"
            )
            any_replayed = any_replayed or bool(replayed)
            shown = trailing_mean(train, curve_window)
            shown = shown[:, :curves_episodes] if curves_episodes else shown
            mean, low, high = curve_band(shown)
            x = np.arange(1, shown.shape[1] + 1)
            (line,) = axis.plot(x, mean, label=f"{agent} (n={len(runs)})")
            axis.fill_between(x, low, high, color=line.get_color(), alpha=0.2)
        drawn = "training return" if curve_window == 1 else f"mean training return of the last {curve_window} episodes"
        axis.set_title(f"{task}\n{drawn}\nmean over seeds, 95% bootstrap band", fontsize=9)  # one line is cut off
        axis.set_xlabel("training episode")
        axis.set_ylabel("return")
        axis.legend(fontsize=7)
    lines += later_table(groups)
    lines += velocity_table(groups)
    if any_replayed:
        lines += [
            "",
            "'replayed draws': finals evaluated by regmpc 0.5.0 or earlier, whose deterministic predict planned every",
            "step from the same random draws; they can be far from a fresh-draw evaluation (training columns unaffected).",
        ]
    if missing or failed:
        lines += ["", f"Missing ({len(missing)}): " + (", ".join(spec.run_id for spec in missing) or "none") + "."]
        lines += [f"Failed twice in the last run of the campaign: {', '.join(failed)}."] if failed else []
    if stand_ins:
        lines += [
            "",
            f"Counted from a run of the same task, seed and settings under another agent's name ({len(stand_ins)}): "
            + ", ".join(f"{spec.run_id} = {run['path']}" for spec, run in stand_ins)
            + ".",
        ]
    if earlier:
        lines += [
            f"Run under settings the grid no longer gives ({len(earlier)}; rows marked 'earlier settings', "
            f"delete their folders to rerun): {', '.join(earlier)}."
        ]
    save_figure(figure, out / "curves.png")
    markdown = out / "report.md"
    with atomic_destination(markdown) as temporary:
        temporary.write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    print(f"\nwrote {markdown} and {out / 'curves.png'}")
    return markdown

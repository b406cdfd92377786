"""The front page's and the results page's numbers are what `regmpc bench report` makes of the
committed run folders today (each claim's report regenerated here from benchmarks/results/)."""

import pathlib
import re

import pytest

from regmpc.bench.report import report

ROOT = pathlib.Path(__file__).parent.parent
RESULTS = ROOT / "benchmarks" / "results"
HALFCHEETAH = [
    RESULTS / name for name in ("halfcheetah", "halfcheetah_paper_adam", "halfcheetah_reward", "halfcheetah_ablation")
]
CLAIMS = {
    "halfcheetah_dae": (
        [*HALFCHEETAH, RESULTS / "halfcheetah_cem_ablation"],
        ["adam_dae", "adam", "cem_dae", "cem", "cem_dae (earlier settings)", "cem (earlier settings)", "cem_dae_adam_model"],
        ["HalfCheetah-v5"],
    ),
    "halfcheetah_model_free": (
        [*HALFCHEETAH, RESULTS / "halfcheetah_cem_ablation"],
        ["adam_dae", "sac", "td3", "ddpg"],
        ["HalfCheetah-v5"],
    ),
    "antgear30": ([RESULTS / "antgear30"], ["cem_dae", "cem", "adam_dae", "sac", "td3", "ddpg"], ["regmpc/AntGear30-v5"]),
    "cartpole_gp": (
        [RESULTS / "pets_tasks", RESULTS / "cartpole_adam", RESULTS / "cartpole_gp"],
        ["cem_dae", "adam_dae_lr0.1", "gp_e"],
        ["regmpc/CartpoleSwingup-v0"],
    ),
    "pets_tasks": (
        [RESULTS / "pets_tasks", RESULTS / "cartpole_adam"],
        [
            *("cem_dae", "cem", "adam_dae", "adam", "adam_dae_lr0.1"),
            *("adam_dae (earlier settings)", "adam (earlier settings)", "sac", "td3", "ddpg"),
        ],
        ["regmpc/CartpoleSwingup-v0", "regmpc/Reacher7DoF-v0", "regmpc/Pusher7DoF-v1"],
    ),
}
CELL = r"-?\d+ \[-?\d+, -?\d+\]"


def table_rows(markdown: str, columns: int) -> list[list[str]]:
    """The cells of a report's table rows with ``columns`` cells whose third (the seeds) is a number."""
    rows = ([part.strip() for part in row.split("|")[1:-1]] for row in markdown.splitlines())
    return [parts for parts in rows if len(parts) == columns and parts[2].isdigit()]


@pytest.fixture(scope="module")
def regenerated(tmp_path_factory):
    """(task, agent) -> (eps 1-10, eps 8-10, final) cells of every claim's report, made anew."""
    cells = {}
    for name, (folders, agents, tasks) in CLAIMS.items():
        markdown = report(folders, tmp_path_factory.mktemp(name), agents=agents, tasks=tasks).read_text()
        for parts in table_rows(markdown, 8):
            cells[(parts[0], parts[1])] = tuple(re.sub(r" \(replayed draws.*\)", "", part) for part in parts[4:7])
    return cells


def test_every_table_row_of_the_results_page_is_a_regenerated_report_row(regenerated):
    page = (ROOT / "BENCHMARKS.md").read_text()
    for (task, agent), (first, late, final) in regenerated.items():
        assert f"| {first} | {late} | {final} |" in page, (task, agent)


@pytest.mark.parametrize(
    "task, rows",
    [
        ("HalfCheetah-v5", {"Adam + DAE": "adam_dae", "SAC": "sac", "TD3": "td3", "DDPG": "ddpg"}),
        ("regmpc/AntGear30-v5", {"CEM + DAE": "cem_dae", "SAC": "sac", "TD3": "td3", "DDPG": "ddpg"}),
        ("regmpc/CartpoleSwingup-v0", {"CEM + DAE": "cem_dae", "SAC": "sac", "TD3": "td3", "DDPG": "ddpg"}),
        ("regmpc/Reacher7DoF-v0", {"CEM + DAE": "cem_dae", "SAC": "sac", "TD3": "td3", "DDPG": "ddpg"}),
        ("regmpc/Pusher7DoF-v1", {"Adam + DAE": "adam_dae", "SAC": "sac", "TD3": "td3", "DDPG": "ddpg"}),
    ],
)
def test_the_front_page_results_are_the_regenerated_episodes_8_to_10(regenerated, task, rows):
    readme = (ROOT / "README.md").read_text()
    label = {
        "HalfCheetah-v5": "HalfCheetah-v5",
        "regmpc/AntGear30-v5": "gear-30 Ant",
        "regmpc/CartpoleSwingup-v0": "Cartpole",
        "regmpc/Reacher7DoF-v0": "Reacher",
        "regmpc/Pusher7DoF-v1": "Pusher v1",
    }[task]
    (line,) = [row for row in readme.splitlines() if row.startswith(f"| {label}")]
    cells = line.split("|")[2:6]
    for name, agent in rows.items():
        late = regenerated[(task, agent)][1]
        if name in ("SAC", "TD3", "DDPG"):
            assert late in cells[("SAC", "TD3", "DDPG").index(name) + 1], (task, name)
        else:
            assert f"{name} {late}" in cells[0], (task, name)


def test_the_50k_rows_of_both_pages_are_the_regenerated_later_episodes(tmp_path):
    folders = [RESULTS / "halfcheetah_50k", RESULTS / "halfcheetah_50k_regmpc"]
    markdown = report(folders, tmp_path, tasks=["HalfCheetah-v5"]).read_text()
    later = table_rows(markdown, 7)
    assert {parts[1] for parts in later} >= {"adam_dae", "sac", "td3"}
    page, readme = (ROOT / "BENCHMARKS.md").read_text(), (ROOT / "README.md").read_text()
    for _, agent, seeds, episodes, last_20, early, late in later:
        assert f"| {agent} | {seeds} | {episodes} | {last_20} | {early} | {late} |" in page, agent
        assert last_20 in readme, agent


@pytest.mark.parametrize("task, agent", [("regmpc/CartpoleSwingup-v0", "gp_e"), ("HalfCheetah-v5", "cem_dae")])
def test_the_front_pages_sentences_quote_the_regenerated_episodes_8_to_10(regenerated, task, agent):
    assert regenerated[(task, agent)][1] in (ROOT / "README.md").read_text(), (task, agent)


def test_the_200_step_rows_quote_the_regenerated_last_20_episodes_and_finals(tmp_path):
    markdown = report([RESULTS / "halfcheetah_200"], tmp_path, tasks=["HalfCheetah-v5"]).read_text()
    finals = {parts[1]: parts[6] for parts in table_rows(markdown, 8)}
    later = {parts[1]: parts[4] for parts in table_rows(markdown, 7)}
    assert set(later) >= {"adam_dae", "cem_dae", "sac", "td3"}
    page = (ROOT / "BENCHMARKS.md").read_text()
    start = page.index("## HalfCheetah-v5, 200-step episodes")
    section = page[start : page.index("\n## ", start)]
    rows = {line.split("|")[1].strip(): line for line in section.splitlines() if line.startswith("| ")}
    for agent, last_20 in later.items():
        assert f"| {last_20} | {finals[agent]} |" in rows[agent], agent


def test_the_held_out_rows_are_the_regenerated_report(tmp_path):
    markdown = report([RESULTS / "halfcheetah_heldout"], tmp_path, tasks=["HalfCheetah-v5"]).read_text()
    rows = table_rows(markdown, 8)
    assert {parts[1] for parts in rows} == {"adam_dae", "cem_dae"}
    page = (ROOT / "BENCHMARKS.md").read_text()
    for _, agent, seeds, _, first, late, final, _ in rows:
        assert f"| {agent} | {seeds} | {first} | {late} | {final} |" in page, agent


def test_the_ant_50k_rows_are_the_regenerated_returns_and_velocities(tmp_path):
    markdown = report([RESULTS / "antgear30_50k"], tmp_path, agents=["sac", "td3"], tasks=["regmpc/AntGear30-v5"]).read_text()
    later = {parts[1]: parts[4:7] for parts in table_rows(markdown, 7)}
    velocity = {parts[1]: parts[4:6] for parts in table_rows(markdown, 6)}
    finals = {parts[1]: parts[6] for parts in table_rows(markdown, 8)}
    page = (ROOT / "BENCHMARKS.md").read_text()
    for agent in ("sac", "td3"):
        assert f"| {agent} | 3 | " + " | ".join([*later[agent], *velocity[agent], finals[agent]]) + " |" in page, agent

"""Every entry of the shipped zoo_configs builds the agent it describes."""

import pathlib

import pytest
import yaml

from regmpc.cli import ZOO_ONLY_KEYS
from regmpc.zoo import ZOO_ALGORITHMS

CONFIGS = pathlib.Path(__file__).parent.parent / "zoo_configs"
ENTRIES = [
    (algo, env_id)
    for algo in ZOO_ALGORITHMS
    for env_id in yaml.safe_load((CONFIGS / f"{algo}.yml").read_text())
    if env_id != "default"
]


@pytest.mark.parametrize("algo, env_id", ENTRIES, ids=[f"{a}-{e}" for a, e in ENTRIES])
def test_config_entry_builds_its_agent(algo, env_id):
    algorithm, planner = ZOO_ALGORITHMS[algo]
    settings = yaml.safe_load((CONFIGS / f"{algo}.yml").read_text())[env_id]
    keywords = {key: value for key, value in settings.items() if key not in ZOO_ONLY_KEYS}
    if isinstance(settings.get("policy_kwargs"), str):  # rl_zoo3 evaluates these strings
        keywords["policy_kwargs"] = eval(settings["policy_kwargs"])
    agent = algorithm(env_id, **keywords, _init_setup_model=False)
    assert agent.planner == planner == settings.get("planner", "cem")
    assert agent.env_id == env_id
    for key, value in keywords.items():
        assert getattr(agent, key) == value, key


def test_new_planners_have_half_cheetah_and_cartpole_entries():
    for algo in ("regmpc_mppi", "regmpc_icem", "regmpc_random"):
        entries = yaml.safe_load((CONFIGS / f"{algo}.yml").read_text())
        assert {"HalfCheetah-v5", "regmpc/CartpoleSwingup-v0"} <= set(entries)

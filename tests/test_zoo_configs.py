"""Every entry of the shipped zoo_configs builds the agent it describes."""

import pathlib

import pytest
import yaml

from regmpc.common.configs import ZOO_ONLY_KEYS
from regmpc.common.rewards import get_reward_spec
from regmpc.zoo import zoo_algorithms

CONFIGS = pathlib.Path(__file__).parent.parent / "zoo_configs"
ENTRIES = [
    (algo, env_id)
    for algo in zoo_algorithms()
    if (CONFIGS / f"{algo}.yml").exists()
    for env_id in yaml.safe_load((CONFIGS / f"{algo}.yml").read_text())
    if env_id != "default"
]


@pytest.mark.parametrize("algo, env_id", ENTRIES, ids=[f"{a}-{e}" for a, e in ENTRIES])
def test_config_entry_builds_its_agent(algo, env_id):
    algorithm, planner = zoo_algorithms()[algo]
    settings = yaml.safe_load((CONFIGS / f"{algo}.yml").read_text())[env_id]
    keywords = {key: value for key, value in settings.items() if key not in ZOO_ONLY_KEYS}
    agent = algorithm(env_id, **keywords)  # the whole agent: the parts' *_kwargs are checked too
    assert agent.planner == planner == settings.get("planner", "cem")
    assert agent.env_id == env_id
    for key, value in keywords.items():
        if isinstance(value, dict):  # a class may add its defaults (PETS's ensemble) to a part's settings
            assert getattr(agent, key).items() >= value.items(), key
        elif key == "reward_fn":  # a registered reward, by name
            assert agent.reward_fn is get_reward_spec(value).reward_fn, value
        else:
            assert getattr(agent, key) == value, key
    assert agent.policy.planner.name == planner


def test_new_planners_have_half_cheetah_and_cartpole_entries():
    for algo in ("regmpc_mppi", "regmpc_icem", "regmpc_random"):
        entries = yaml.safe_load((CONFIGS / f"{algo}.yml").read_text())
        assert {"HalfCheetah-v5", "regmpc/CartpoleSwingup-v0"} <= set(entries)

"""Sharing a saved agent on the Hugging Face Hub, in the layout SB3's and the RL Zoo's models use
(one repository per agent: ``<algo>-<env>.zip``, a ``README.md`` model card whose metadata the Hub
reads, ``results.json``), with a card that says how to load it with regmpc. A repository is
built in a local folder first (``package``), then uploaded; loading takes a repository id or such a
folder. An agent from the Hub is data: it loads without running code (see README, "Saved files and trust")."""

from __future__ import annotations

import json
import pathlib
import shutil
from typing import Any

from regmpc.app.commands import load_agent, saved_algorithm
from regmpc.common.archive import SavedFileError, atomic_destination

LIBRARY = "regmpc"


def model_name(algo: str, env_id: str) -> str:
    """The Zoo's file name of an agent: ``<algo>-<env id with / as ->``."""
    return f"{algo}-{env_id.replace('/', '-')}"


def model_card(repo_id: str, algo: str, env_id: str, results: dict[str, Any] | None) -> str:
    """The repository's README.md: the Hub's metadata (library, tags, the evaluation) and how to load it."""
    name = model_name(algo, env_id)
    metadata = [
        "---",
        f"library_name: {LIBRARY}",
        "tags:",
        *(f"- {tag}" for tag in (env_id, "deep-reinforcement-learning", "reinforcement-learning", "model-based-rl", LIBRARY)),
    ]
    if results is not None:
        metadata += [
            "model-index:",
            f"- name: {algo}",
            "  results:",
            "  - task: {type: reinforcement-learning, name: reinforcement-learning}",
            f"    dataset: {{name: {env_id}, type: {env_id}}}",
            "    metrics:",
            f"    - {{type: mean_reward, value: {results['mean']:.2f} +/- {results['std']:.2f}, name: mean_reward}}",
        ]
    evaluated = (
        f"Mean return {results['mean']:.2f} +/- {results['std']:.2f} over {len(results['returns'])} deterministic "
        "episodes (`regmpc evaluate`)."
        if results is not None
        else "Not evaluated before upload."
    )
    return "\n".join(
        [
            *metadata,
            "---",
            "",
            f"# {algo} on {env_id}",
            "",
            "A model-based agent of [regmpc](https://pypi.org/project/regmpc/): model-predictive control on a learned",
            "dynamics model, regularised by a denoising autoencoder (Boney et al., NeurIPS 2019).",
            "",
            evaluated,
            "",
            "## Usage",
            "",
            "```bash",
            "pip install regmpc[hub]",
            f"regmpc hub load {repo_id} -o {name}.zip",
            f"regmpc evaluate {name}.zip --env {env_id}",
            "```",
            "",
            "```python",
            "from regmpc.app.hub import load_from_hub",
            "",
            f'agent = load_from_hub("{repo_id}")  # plain data and tensors: loading runs no code from the file',
            "```",
            "",
        ]
    )


def package(
    agent_path: str | pathlib.Path,
    env_id: str,
    repo_id: str,
    folder: str | pathlib.Path,
    results: dict[str, Any] | None = None,
) -> pathlib.Path:
    """Build the Hub repository of the agent saved at ``agent_path`` in ``folder`` (made, or emptied
    of what an earlier package put there): the agent, its model card and ``results.json``.

    :param results: ``regmpc evaluate --json``'s output (mean, std, returns), or None.
    :raises SavedFileError: the file is not a regmpc agent that loads without trust.
    :return: the folder.
    """
    agent_path, folder = pathlib.Path(agent_path), pathlib.Path(folder)
    kind = saved_algorithm(agent_path)
    if kind not in ("regmpc", "pets"):
        raise SavedFileError(agent_path, f"a {kind} archive: regmpc hub shares regmpc's own agents (RegularizedMPC, PETS).")
    agent = load_agent(agent_path, kind)  # it must load as data, as whoever downloads it will load it
    algo = type(agent).config_name(agent.planner)  # the zoo's name: regmpc_adam, pets, ...
    folder.mkdir(parents=True, exist_ok=True)
    name = model_name(algo, env_id)
    shutil.copyfile(agent_path, folder / f"{name}.zip")
    for file_name, text in (
        ("README.md", model_card(repo_id, algo, env_id, results)),
        ("results.json", json.dumps({"env_id": env_id, "algo": algo, **(results or {})}, indent=1)),
    ):
        with atomic_destination(folder / file_name) as temporary:
            temporary.write_text(text)
    return folder


def push(folder: str | pathlib.Path, repo_id: str, token: str | None = None) -> str:
    """Upload a folder from :func:`package` to the Hub repository ``repo_id`` (made if missing); return its URL."""
    from regmpc.common.extras import require_extra

    require_extra("huggingface_hub", "hub", "regmpc hub push")
    from huggingface_hub import HfApi

    api = HfApi(token=token)
    api.create_repo(repo_id, exist_ok=True)
    api.upload_folder(folder_path=str(folder), repo_id=repo_id, commit_message="regmpc hub push")
    return f"https://huggingface.co/{repo_id}"


def agent_file(source: str | pathlib.Path) -> pathlib.Path:
    """The agent zip of a repository: ``source`` as a local folder in the Hub's layout, else a
    repository id downloaded from the Hub (the ``hub`` extra).

    :raises FileNotFoundError: the folder or repository holds no agent zip.
    """
    folder = pathlib.Path(source)
    if not folder.is_dir():
        from regmpc.common.extras import require_extra

        require_extra("huggingface_hub", "hub", f"loading {source} from the Hub")
        from huggingface_hub import snapshot_download

        folder = pathlib.Path(snapshot_download(repo_id=str(source), allow_patterns=["*.zip", "results.json"]))
    zips = sorted(folder.glob("*.zip"))
    if len(zips) != 1:
        listed = ", ".join(z.name for z in zips)
        raise FileNotFoundError(f"{source} holds {len(zips)} agent zips ({listed}); a regmpc repository holds one.")
    return zips[0]


def load_from_hub(source: str | pathlib.Path, env: Any = None) -> Any:
    """The agent of a Hub repository (an id such as ``user/regmpc_adam-HalfCheetah-v5``) or of a
    local folder in its layout, loaded as data (no pickle is read; an archive that needs trust is refused)."""
    path = agent_file(source)
    return load_agent(path, None, env=env)

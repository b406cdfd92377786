"""Evaluating a saved or live agent: SB3's ``evaluate_policy`` (what ``EvalCallback`` runs), its
``predict`` state threaded through, with a progress bar over episodes."""

from __future__ import annotations

from typing import Any

import gymnasium as gym


def evaluate(agent: Any, env: gym.Env, episodes: int, seed: int, progress: bool = True) -> list[float]:
    """Returns of ``episodes`` deterministic episodes of ``agent`` on ``env``, seeded once with ``seed``."""
    from stable_baselines3.common.evaluation import evaluate_policy
    from stable_baselines3.common.vec_env import DummyVecEnv
    from tqdm.auto import tqdm

    vec_env = DummyVecEnv([lambda: env])
    vec_env.seed(seed)
    with tqdm(total=episodes, desc="evaluating", disable=not progress, unit="episode") as bar:

        def count_episodes(local_variables: dict[str, Any], global_variables: dict[str, Any]) -> None:
            if local_variables.get("done"):
                bar.update(1)

        returns, _ = evaluate_policy(
            agent,
            vec_env,
            n_eval_episodes=episodes,
            deterministic=True,
            return_episode_rewards=True,
            warn=False,
            callback=count_episodes,
        )
    assert isinstance(returns, list)  # return_episode_rewards=True
    return [float(value) for value in returns]

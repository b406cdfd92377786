"""Evaluating a saved or live agent: SB3's ``evaluate_policy`` (what ``EvalCallback`` runs), its
``predict`` state threaded through, with a progress bar over episodes."""

from __future__ import annotations

from typing import Any

import gymnasium as gym

from regmpc.common.progress import progress_bar


class SeededResets(gym.Wrapper):
    """Episode k starts from ``reset(seed=seed + k)``: every evaluation sees the same start states,
    whatever ran before (a VecEnv seeds only its first reset)."""

    def __init__(self, env: gym.Env, seed: int) -> None:
        super().__init__(env)
        self.next_seed = seed

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> Any:
        self.next_seed += 1
        return self.env.reset(seed=self.next_seed - 1 if seed is None else seed, options=options)


def evaluate(
    agent: Any, env: gym.Env, episodes: int, seed: int, progress: bool = True, deterministic: bool = True
) -> list[float]:
    """Returns of ``episodes`` episodes of ``agent`` on ``env`` (``predict(deterministic=...)``), episode
    k from ``reset(seed=seed + k)``.

    :raises ValueError: the agent was made for other observation or action spaces than ``env``'s.
    """
    for kind in ("observation", "action"):
        own, given = getattr(agent, f"{kind}_space", None), getattr(env, f"{kind}_space")
        if own is not None and own != given:
            name = env.spec.id if env.spec is not None else "the environment"
            raise ValueError(
                f"The agent was made for the {kind} space {own}; {name} has {given}: evaluate it on the environment "
                "it was trained on (or one with the same spaces)."
            )
    from stable_baselines3.common.evaluation import evaluate_policy
    from stable_baselines3.common.vec_env import DummyVecEnv

    vec_env = DummyVecEnv([lambda: SeededResets(env, seed)])
    with progress_bar(total=episodes, desc="evaluating", enabled=progress, unit="episode") as bar:

        def count_episodes(local_variables: dict[str, Any], global_variables: dict[str, Any]) -> None:
            if local_variables.get("done"):
                bar.update(1)

        returns, _ = evaluate_policy(
            agent,
            vec_env,
            n_eval_episodes=episodes,
            deterministic=deterministic,
            return_episode_rewards=True,
            warn=False,
            callback=count_episodes,
        )
    assert isinstance(returns, list)  # return_episode_rewards=True
    return [float(value) for value in returns]

"""What RegularizedMPC does between episodes: fit the dynamics model and the regulariser on the
whole replay buffer (``model_epochs`` passes, bounded by ``fit_samples``), and give the policy the
penalty weight of the episode about to be planned (``reg_weight_warmup``, ``reg_weight_fade``); a mixin the algorithm
class lists before SB3's base."""

from __future__ import annotations

from typing import Any


class FitSchedule:
    """For an agent with SB3's ``replay_buffer``, ``policy`` (:class:`regmpc.regmpc.policies.MPCPolicy`),
    ``logger`` and learning-rate schedule, and RegularizedMPC's fit settings as attributes."""

    replay_buffer: Any
    policy: Any
    logger: Any
    lr_schedule: Any
    n_envs: int
    verbose: int
    _current_progress_remaining: float
    model_epochs: int
    regularizer_epochs: int | None
    model_val_fraction: float
    fit_samples: int | None
    reg_weight: float
    reg_weight_warmup: int
    reg_weight_fade: tuple[int, int] | None
    n_model_fits: int
    last_fit_metrics: dict[str, float]
    seconds_spent: dict[str, float]

    def train(self, gradient_steps: int, batch_size: int) -> None:
        """Fit the dynamics model and the regulariser on the whole replay buffer (``model_epochs`` passes,
        fewer where ``fit_samples`` bounds the fit)."""
        assert self.replay_buffer is not None
        self.policy.set_training_mode(True)
        transitions = self.replay_buffer.size() * self.n_envs
        metrics = self.policy.fit(
            self.replay_buffer,
            epochs=self._passes(self.model_epochs, transitions),
            batch_size=batch_size,
            learning_rate=float(self.lr_schedule(self._current_progress_remaining)),
            regularizer_epochs=None if self.regularizer_epochs is None else self._passes(self.regularizer_epochs, transitions),
            val_fraction=self.model_val_fraction,
            progress=self.verbose >= 2 or getattr(self, "_fit_progress", False),  # the fit moves, not the steps
        )
        self.policy.set_training_mode(False)
        self.n_model_fits += 1
        self._schedule_reg_weight()  # the weight of the episode this fit's model plans
        self.last_fit_metrics = metrics
        self.seconds_spent["model_fit"] += metrics.get("model_seconds", 0.0)
        self.seconds_spent["regularizer_fit"] += metrics.get("regularizer_seconds", 0.0)
        self.logger.record("train/n_fits", self.n_model_fits)
        self.logger.record("train/transitions", self.replay_buffer.size() * self.n_envs)
        for key, value in metrics.items():
            self.logger.record(f"train/{key}", value)

    def _schedule_reg_weight(self) -> None:
        """Give the policy the penalty weight of the episode about to be planned (see ``reg_weight_warmup`` and
        ``reg_weight_fade``); ``reg_weight`` itself, the saved setting, stays. Without either, the policy's weight
        is left as it is (a weight changed with ``change_settings`` keeps)."""
        if self.reg_weight_warmup == 0 and self.reg_weight_fade is None:
            return
        share = 1.0
        if self.reg_weight_warmup > 0:
            share = min(1.0, self.n_model_fits / (self.reg_weight_warmup + 1))
        if self.reg_weight_fade is not None:
            first, last = self.reg_weight_fade
            share *= min(1.0, max(0.0, (last - self.n_model_fits) / (last - first)))
        self.policy.change_settings(reg_weight=self.reg_weight * share)

    def _passes(self, epochs: int, transitions: int) -> int:
        """Passes of a fit over ``transitions``: ``epochs``, at most ``fit_samples // transitions`` (and at least 1)."""
        if self.fit_samples is None:
            return epochs
        return min(epochs, max(1, self.fit_samples // max(transitions, 1)))

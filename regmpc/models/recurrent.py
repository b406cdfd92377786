"""Recurrent dynamics model for partially observed plants: an LSTM over the measurement and control
history with a linear readout predicting the next measurements (Boney et al. 2019, appendix A)."""

from __future__ import annotations

import time
from collections.abc import Sequence

import torch
from torch import nn

from regmpc.common.checks import check_hidden_sizes
from regmpc.models.base import Dynamics, History, StepFn, TransitionSource
from regmpc.models.frozen import FLOAT32, Precision
from regmpc.models.mlp import check_parameter_count
from regmpc.models.training import member_indices, run_epochs, split_validation

SCALINGS = ("derivative", "standard")


class RecurrentDynamics(Dynamics):
    """LSTM (default one layer of 80 units) + linear readout: ``o_{t+1} = o_t + readout(h_t)`` in scaled units.

    With ``scaling="derivative"`` (the paper's option) each measured variable is divided by the
    standard deviation of its one-step changes (times one common factor that gives the scaled
    values unit spread on average), so slow and fast variables weigh the same in the loss;
    ``"standard"`` divides by each variable's standard deviation. Controls are standardised.

    :param obs_dim: measurements O. :param act_dim: controls A.
    :param hidden_sizes: the LSTM's layers, all of one width (the paper's reactor: [80]).
    :param scaling: "derivative" or "standard", as above.
    :param window: training window in steps; while planning, the LSTM is warmed up on the last
        ``window - horizon`` steps (at least one) so warm-up plus rollout spans about one window.
    :param learn_reward: must be False: the LSTM predicts the measurements only.
    """

    obs_mean: torch.Tensor
    obs_scale: torch.Tensor
    act_mean: torch.Tensor
    act_scale: torch.Tensor

    def __init__(
        self,
        obs_dim: int,
        act_dim: int,
        hidden_sizes: Sequence[int] = (80,),
        scaling: str = "derivative",
        window: int = 50,
        learn_reward: bool = False,
    ) -> None:
        super().__init__()
        if scaling not in SCALINGS:
            raise ValueError(f"Unknown scaling {scaling!r}; choose one of {', '.join(SCALINGS)}.")
        hidden_sizes = check_hidden_sizes("hidden_sizes", hidden_sizes)
        if len(hidden_sizes) < 1 or len(set(hidden_sizes)) != 1:
            raise ValueError(
                f"The recurrent model takes hidden_sizes as layers of one width, e.g. [80], got {list(hidden_sizes)}."
            )
        if window < 2:
            raise ValueError(f"The recurrent model's window must be at least 2 steps, got {window}.")
        if learn_reward:
            raise ValueError(
                "dynamics='recurrent' predicts the measurements only: pass reward_fn=(obs, action, next_obs) -> reward, "
                "or use an environment with a registered reward."
            )
        width, inputs = hidden_sizes[0], obs_dim + act_dim
        check_parameter_count(4 * width * (inputs + width + 2) + 4 * width * (2 * width + 2) * (len(hidden_sizes) - 1))
        self.obs_dim, self.act_dim, self.scaling, self.window = obs_dim, act_dim, scaling, window
        self.hidden_sizes = list(hidden_sizes)
        self.lstm = nn.LSTM(obs_dim + act_dim, hidden_sizes[0], len(hidden_sizes), batch_first=True)
        self.readout = nn.Linear(hidden_sizes[0], obs_dim)
        for name, size in (("obs_mean", obs_dim), ("obs_scale", obs_dim), ("act_mean", act_dim), ("act_scale", act_dim)):
            self.register_buffer(name, torch.zeros(size) if name.endswith("mean") else torch.ones(size))

    # ------------------------------------------------------------------ scaled units
    def scale_obs(self, obs: torch.Tensor) -> torch.Tensor:
        return (obs - self.obs_mean) / self.obs_scale

    def unscale_obs(self, scaled: torch.Tensor) -> torch.Tensor:
        return scaled * self.obs_scale + self.obs_mean

    def scale_act(self, action: torch.Tensor) -> torch.Tensor:
        return (action - self.act_mean) / self.act_scale

    def unscale_act(self, scaled: torch.Tensor) -> torch.Tensor:
        return scaled * self.act_scale + self.act_mean

    @torch.no_grad()
    def fit_scaling(self, observations: torch.Tensor, actions: torch.Tensor, next_observations: torch.Tensor) -> None:
        """Scaling statistics from transitions: ``observations`` (..., O), ``actions`` (..., A) and
        ``next_observations`` (..., O), any matching leading shape."""
        flat_obs = observations.reshape(-1, self.obs_dim)
        self.obs_mean.copy_(flat_obs.mean(0))
        value_spread = flat_obs.std(0).clamp_min(1e-8)
        if self.scaling == "standard":
            spread = value_spread
        else:
            # Equal std of every variable's one-step change; one common factor then gives the scaled
            # values unit spread on average, so slow variables do not end up in the thousands.
            spread = (next_observations - observations).reshape(-1, self.obs_dim).std(0).clamp_min(1e-8)
            spread = spread * (value_spread / spread).mean()
        self.obs_scale.copy_(spread)
        flat_act = actions.reshape(-1, self.act_dim)
        self.act_mean.copy_(flat_act.mean(0))
        act_spread = flat_act.std(0)
        self.act_scale.copy_(torch.where(act_spread > 1e-8, act_spread, torch.ones_like(act_spread)))

    # ------------------------------------------------------------------ the dynamics interface
    def history_length(self, horizon: int) -> int:
        return max(1, self.window - horizon)

    def planning_step(
        self,
        history: History | None,
        n_particles: int,
        propagation: str,
        generator: torch.Generator | None = None,
        precision: Precision = FLOAT32,
    ) -> RecurrentPlanningStep:
        """Every rollout starts from each start state's LSTM state after ``history`` (None: a fresh
        state). It plans in float32 whatever ``precision`` says: bfloat16 is not implemented for the LSTM."""
        if n_particles != 1 or propagation != "expectation":
            raise ValueError("dynamics='recurrent' is a single network: use n_particles=1 and propagation='expectation'.")
        if history is None:
            raise ValueError("The recurrent model plans from a history: pass the recent past (it may be empty).")
        return RecurrentPlanningStep(self, self.warm_state(*history))

    def fit_buffer(
        self,
        buffer: TransitionSource,
        epochs: int,
        batch_size: int,
        learning_rate: float,
        val_fraction: float,
        progress: bool = False,
        matmul_dtype: torch.dtype = torch.float32,
    ) -> dict[str, float]:
        """:meth:`fit_windows` on the buffer's windows of ``window`` steps (shorter while no episode is that long);
        always in float32 (``matmul_dtype`` is unused: the LSTM's recurrence is not autocast)."""
        window = self.window
        windows = buffer.transition_windows(window)
        while len(windows["observations"]) == 0 and window > 1:
            window = max(1, window // 2)
            windows = buffer.transition_windows(window)
        device = self.obs_mean.device
        observations, actions, next_observations = (
            windows[key].to(device) for key in ("observations", "actions", "next_observations")
        )
        return self.fit_windows(
            observations, actions, next_observations, epochs, batch_size, learning_rate, val_fraction, progress
        )

    # ------------------------------------------------------------------ prediction
    def step_scaled(
        self, obs: torch.Tensor, action: torch.Tensor, state: tuple[torch.Tensor, torch.Tensor] | None
    ) -> tuple[torch.Tensor, tuple[torch.Tensor, torch.Tensor]]:
        """One step in scaled units: (B, O), (B, A) -> next (B, O) and the LSTM state ((L, B, H) each).

        The cell is written out with the LSTM's own weights: stepping ``nn.LSTM`` one sample at a
        time makes back-propagation through a 300-step rollout about 20 times slower on CPU.
        """
        layers = self.lstm.num_layers
        if state is None:
            zeros = obs.new_zeros(layers, obs.shape[0], self.lstm.hidden_size)
            state = (zeros, zeros)
        x = torch.cat([obs, action], -1)
        hidden, cell = [], []
        for layer in range(layers):
            gates = torch.addmm(
                getattr(self.lstm, f"bias_ih_l{layer}") + getattr(self.lstm, f"bias_hh_l{layer}"),
                x,
                getattr(self.lstm, f"weight_ih_l{layer}").T,
            )
            gates = gates + state[0][layer] @ getattr(self.lstm, f"weight_hh_l{layer}").T
            input_gate, forget_gate, candidate, output_gate = gates.chunk(4, -1)
            c = torch.sigmoid(forget_gate) * state[1][layer] + torch.sigmoid(input_gate) * torch.tanh(candidate)
            x = torch.sigmoid(output_gate) * torch.tanh(c)
            hidden.append(x)
            cell.append(c)
        return obs + self.readout(x), (torch.stack(hidden), torch.stack(cell))

    def rollout(self, history_obs: torch.Tensor, history_actions: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
        """Free-running prediction in environment units.

        :param history_obs: (B, T0 + 1, O) measured so far; the last row is the current measurement.
        :param history_actions: (B, T0, A) the controls applied between them (T0 may be 0).
        :param actions: (B, H, A) future controls.
        :return: (B, H, O) imagined measurements after each future control.
        """
        scaled_history = self.scale_obs(history_obs)
        state = None
        if history_actions.shape[1] > 0:
            pairs = torch.cat([scaled_history[:, :-1], self.scale_act(history_actions)], -1)
            _, state = self.lstm(pairs, state)
        obs = scaled_history[:, -1]
        predictions = []
        for action in self.scale_act(actions).unbind(1):
            obs, state = self.step_scaled(obs, action, state)
            predictions.append(obs)
        return self.unscale_obs(torch.stack(predictions, 1))

    @torch.no_grad()
    def warm_state(
        self, history_obs: torch.Tensor, history_actions: torch.Tensor, valid: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """The LSTM state after the measured history, rows of different history lengths together.

        :param history_obs: (B, T, O) past measurements, oldest first, in environment units.
        :param history_actions: (B, T, A) the controls applied after each of them.
        :param valid: (B, T) bool; invalid steps (before an episode's start) leave the state as it is.
        :return: (h, c), each (L, B, hidden), in the form :meth:`step_scaled` takes.
        """
        zeros = history_obs.new_zeros(self.lstm.num_layers, history_obs.shape[0], self.lstm.hidden_size)
        state = (zeros, zeros)
        scaled_obs, scaled_act = self.scale_obs(history_obs), self.scale_act(history_actions)
        for t in range(history_obs.shape[1]):
            _, stepped = self.step_scaled(scaled_obs[:, t], scaled_act[:, t], state)
            keep = valid[:, t].view(1, -1, 1)
            state = (torch.where(keep, stepped[0], state[0]), torch.where(keep, stepped[1], state[1]))
        return state

    # ------------------------------------------------------------------ training
    def fit(
        self,
        observations: torch.Tensor,
        actions: torch.Tensor,
        epochs: int = 30,
        window: int = 50,
        batch_size: int = 256,
        learning_rate: float = 1e-3,
        val_fraction: float = 0.1,
        progress: bool = False,
        generator: torch.Generator | None = None,
    ) -> dict[str, float]:
        """One-step-ahead MSE (scaled units) on windows of ``window`` steps cut from whole episodes
        (half-overlapping), validated on held-out episodes.

        :param observations: (N, T + 1, O) episodes of measurements; :param actions: (N, T, A).
        :return: ``train_mse`` (last epoch), ``val_mse`` (held-out episodes), ``seconds``.
        """
        n_episodes, steps = actions.shape[:2]
        window = min(window, steps)
        train_episodes, val_episodes = split_validation(n_episodes, val_fraction, generator)
        starts = torch.arange(0, steps - window + 1, window // 2 or 1)
        index = starts[:, None] + torch.arange(window)

        def crops(episodes: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
            rows = episodes[:, None, None]
            return (
                observations[rows, index].flatten(0, 1),
                actions[rows, index].flatten(0, 1),
                observations[rows, index + 1].flatten(0, 1),
            )

        self.fit_scaling(observations[:, :-1], actions, observations[:, 1:])
        return self._train(crops(train_episodes), crops(val_episodes), epochs, batch_size, learning_rate, progress, generator)

    def fit_windows(
        self,
        observations: torch.Tensor,
        actions: torch.Tensor,
        next_observations: torch.Tensor,
        epochs: int = 30,
        batch_size: int = 256,
        learning_rate: float = 1e-3,
        val_fraction: float = 0.1,
        progress: bool = False,
        generator: torch.Generator | None = None,
    ) -> dict[str, float]:
        """The same training on ready-cut windows of consecutive transitions (a replay buffer's
        ``transition_windows``), each starting from a zero LSTM state; validated on held-out windows.

        :param observations, next_observations: (N, W, O); :param actions: (N, W, A).
        """
        self.fit_scaling(observations, actions, next_observations)
        train_rows, val_rows = split_validation(len(observations), val_fraction, generator)
        windows = (observations, actions, next_observations)
        train = tuple(part[train_rows] for part in windows)
        val = tuple(part[val_rows] for part in windows)
        return self._train(train, val, epochs, batch_size, learning_rate, progress, generator)  # type: ignore[arg-type]

    def _train(
        self,
        train: tuple[torch.Tensor, torch.Tensor, torch.Tensor],
        val: tuple[torch.Tensor, torch.Tensor, torch.Tensor],
        epochs: int,
        batch_size: int,
        learning_rate: float,
        progress: bool,
        generator: torch.Generator | None,
    ) -> dict[str, float]:
        started = time.perf_counter()

        def scaled(windows: tuple[torch.Tensor, torch.Tensor, torch.Tensor]) -> tuple[torch.Tensor, torch.Tensor]:
            obs, act, next_obs = windows
            return torch.cat([self.scale_obs(obs), self.scale_act(act)], -1), self.scale_obs(next_obs)

        inputs, targets = scaled(train)
        optimizer = torch.optim.Adam(self.parameters(), lr=learning_rate)

        def loss_of(x: torch.Tensor, y: torch.Tensor) -> torch.Tensor:
            output, _ = self.lstm(x)
            return ((x[..., : self.obs_dim] + self.readout(output) - y) ** 2).mean()

        def step(batch: torch.Tensor) -> float:
            loss = loss_of(inputs[batch[0]], targets[batch[0]])
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            optimizer.step()
            return loss.item()

        with torch.enable_grad():
            indices = member_indices(len(inputs), 1, False, generator)
            train_mse = (
                run_epochs(step, indices, epochs, batch_size, "LSTM", progress, generator) if len(inputs) else float("nan")
            )
        val_mse = float("nan")
        if len(val[0]):
            with torch.no_grad():
                val_mse = float(loss_of(*scaled(val)))
        return {"train_mse": train_mse, "val_mse": val_mse, "seconds": time.perf_counter() - started}


class RecurrentPlanningStep:
    """The planning objective's step function for a recurrent model, warmed up on each start state's history.

    :meth:`begin` hands the objective a fresh step function for one rollout of ``n_candidates``
    sequences per start state, every candidate starting from its start state's LSTM state.
    Observations and actions are in the units the model was fitted in (actions scaled to [-1, 1]).
    """

    def __init__(self, model: RecurrentDynamics, state: tuple[torch.Tensor, torch.Tensor]) -> None:
        self.model, self.state = model, state

    def begin(self, n_candidates: int) -> StepFn:
        model = self.model
        carry = tuple(part.repeat_interleave(n_candidates, dim=1) for part in self.state)

        def step(obs: torch.Tensor, action: torch.Tensor) -> tuple[torch.Tensor, None]:
            nonlocal carry
            scaled, carry = model.step_scaled(model.scale_obs(obs), model.scale_act(action), carry)  # type: ignore[arg-type]
            return model.unscale_obs(scaled), None

        return step

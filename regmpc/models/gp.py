"""Gaussian-process dynamics (PETS's GP-E baseline): one exact GP per output of the state change, planned
on with the expectation of the next state.

Fitting uses GPyTorch (``pip install 'regmpc[gp]'``): the kernel's hyperparameters are fitted by Adam on
the exact marginal likelihood of a bounded set of transitions. Planning needs no GP library: the
posterior mean ``m + k(x, X) K^-1 (y - m)`` is a closed form over the kept points, differentiable in the
actions, so every planner (Adam included) plans on it as on the networks.
"""

from __future__ import annotations

import time
from typing import Any

import torch

from regmpc.common.checks import check_integer
from regmpc.common.types import History, StepFn
from regmpc.models.base import Dynamics, StatelessStep, TransitionSource, transitions_on
from regmpc.models.frozen import FLOAT32, Precision
from regmpc.models.normalizer import MIN_INPUT_STD, Normalizer
from regmpc.models.propagation import check_propagation
from regmpc.models.training import change_targets, split_validation

MAX_GP_POINTS = 20_000  # an exact GP's fit is cubic in the points: 20 000 is about 3 GB of kernel per output


class GaussianProcessDynamics(Dynamics):
    """GP-E: independent exact GPs (RBF kernel with a lengthscale per input, ARD) of ``next_obs - obs``
    (and the reward when ``learn_reward``), inputs and targets standardised, fitted in float64; the planner sees
    the mean, in float32.

    The cost is bounded by ``max_points``: a fit keeps at most that many transitions, drawn uniformly
    from all data so far (all of them while there are fewer), so a fit is at most O(max_points^3) per
    output and a planning step O(rows x max_points) whatever the data.

    :param obs_dim: observation size O.
    :param act_dim: action size A (actions scaled to [-1, 1]).
    :param learn_reward: also model the reward.
    :param max_points: transitions a fit keeps (1 to 20 000).
    :param min_noise: lower bound of the likelihood's noise variance (standardised targets).
    """

    n_points: torch.Tensor
    inputs: torch.Tensor
    weights: torch.Tensor
    lengthscales: torch.Tensor
    outputscales: torch.Tensor
    constants: torch.Tensor
    _scaled_points: torch.Tensor
    _half_norms: torch.Tensor
    _weights: torch.Tensor

    def __init__(
        self, obs_dim: int, act_dim: int, learn_reward: bool = False, max_points: int = 1000, min_noise: float = 1e-4
    ) -> None:
        super().__init__()
        check_integer("max_points", max_points, 1, MAX_GP_POINTS)
        if not min_noise > 0:
            raise ValueError(f"min_noise must be > 0, got {min_noise!r}.")
        self.obs_dim, self.act_dim, self.learn_reward = obs_dim, act_dim, learn_reward
        self.max_points, self.min_noise = max_points, float(min_noise)
        self.ensemble_size = 1
        self.out_dim = obs_dim + int(learn_reward)
        in_dim = obs_dim + act_dim
        self.input_normalizer = Normalizer(in_dim, MIN_INPUT_STD)
        self.target_normalizer = Normalizer(self.out_dim)
        # What planning needs, kept at its full size so a saved model's tensors have the size its settings give.
        self.register_buffer("n_points", torch.zeros((), dtype=torch.long))
        self.register_buffer("inputs", torch.zeros(max_points, in_dim))  # standardised, the first n_points rows
        self.register_buffer("weights", torch.zeros(self.out_dim, max_points))  # K^-1 (y - m) per output
        self.register_buffer("lengthscales", torch.ones(self.out_dim, in_dim))
        self.register_buffer("outputscales", torch.ones(self.out_dim))
        self.register_buffer("constants", torch.zeros(self.out_dim))
        for name in ("_scaled_points", "_half_norms", "_weights"):  # derived from the above: not saved
            self.register_buffer(name, torch.zeros(0), persistent=False)
        self._refresh()
        self.register_load_state_dict_post_hook(lambda module, _keys: module._refresh())

    # ----------------------------------------------------------------------------- planning
    def planning_step(
        self,
        history: History | None,
        n_particles: int,
        propagation: str,
        generator: torch.Generator | None = None,
        precision: Precision = FLOAT32,
    ) -> StatelessStep:
        """The expectation of the next state (GP-E): every particle of a candidate follows the mean, so
        only ``propagation="expectation"`` applies; ``precision`` is ignored (the GP plans in float32)."""
        check_propagation(propagation, n_particles, 1)
        if propagation != "expectation":
            raise ValueError(
                f"dynamics='gp' plans on the expectation of the next state (GP-E); got propagation={propagation!r}."
            )
        return StatelessStep(self.mean_step())

    def mean_step(self) -> StepFn:
        obs_dim, learn_reward = self.obs_dim, self.learn_reward

        def step(obs: torch.Tensor, action: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor | None]:
            change = self.mean_change(obs, action)
            return obs + change[..., :obs_dim], change[..., obs_dim] if learn_reward else None

        return step

    def mean_change(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """Posterior mean of the change (and reward) in environment units.

        :param obs: (..., O); ``action``: (..., A) scaled.
        :return: (..., O [+ 1]).
        """
        shape = obs.shape[:-1]
        x = self.input_normalizer.normalize(torch.cat([obs, action], dim=-1).reshape(-1, self.obs_dim + self.act_dim))
        if int(self.n_points) == 0:
            return torch.zeros(*shape, self.out_dim, dtype=obs.dtype, device=obs.device)
        scaled = x.unsqueeze(0) / self.lengthscales.unsqueeze(1)  # (out, N, D)
        # -|x - p|^2 / 2 = x.p - |p|^2 / 2 - |x|^2 / 2: one product over the kept points, the rest in place.
        exponent = torch.baddbmm(self._half_norms, scaled, self._scaled_points.transpose(1, 2))  # (out, N, M)
        kernel = exponent.sub_(0.5 * scaled.square().sum(-1, keepdim=True)).exp_()
        mean = self.constants.view(-1, 1) + torch.bmm(kernel, self._weights).squeeze(-1)  # (out, N)
        return self.target_normalizer.denormalize(mean.T).reshape(*shape, self.out_dim)

    @torch.no_grad()
    def _refresh(self) -> None:
        """What :meth:`mean_change` multiplies by, derived from the kept points (after a fit or a load)."""
        n = int(self.n_points)
        self._scaled_points = self.inputs[:n].unsqueeze(0) / self.lengthscales.unsqueeze(1)  # (out, n, D)
        self._half_norms = -0.5 * self._scaled_points.square().sum(-1).unsqueeze(1)  # (out, 1, n)
        self._weights = (self.outputscales.view(-1, 1) * self.weights[:, :n]).unsqueeze(-1)  # (out, n, 1)

    # ----------------------------------------------------------------------------- fitting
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
        """:meth:`fit` on the transitions in ``buffer`` (``epochs`` Adam steps on the marginal likelihood;
        ``batch_size`` is unused: an exact GP's likelihood takes all kept points at once; ``matmul_dtype`` too:
        its Cholesky factors need float32)."""
        data = transitions_on(buffer, self.inputs.device)
        return self.fit(
            data["observations"],
            data["actions"],
            data["next_observations"],
            data["rewards"],
            epochs,
            learning_rate,
            val_fraction,
        )

    def fit(
        self,
        obs: torch.Tensor,
        action: torch.Tensor,
        next_obs: torch.Tensor,
        reward: torch.Tensor | None = None,
        epochs: int = 100,
        learning_rate: float = 0.1,
        val_fraction: float = 0.1,
    ) -> dict[str, float]:
        """Fit the GPs' hyperparameters (``epochs`` full-batch Adam steps on the exact marginal log-likelihood)
        on at most ``max_points`` of the transitions and keep what planning needs.

        :param obs, action, next_obs: (N, O), (N, A), (N, O); ``reward`` (N,) when the model learns it.
        :return: ``nll`` (negative marginal log-likelihood per point and output), ``val_mse`` (held-out
            transitions, standardised targets), ``seconds``, ``points`` (kept).
        """
        from regmpc.common.extras import require_extra

        require_extra("gpytorch", "gp", "dynamics='gp'")
        import gpytorch

        started = time.perf_counter()
        inputs, targets = change_targets(obs, action, next_obs, reward, self.learn_reward)
        self.input_normalizer.fit(inputs)
        self.target_normalizer.fit(targets)
        x, y = self.input_normalizer.normalize(inputs).float(), self.target_normalizer.normalize(targets).float()
        train_rows, val_rows = split_validation(len(x), val_fraction, None)
        kept = train_rows[torch.randperm(len(train_rows))[: self.max_points]]
        # Float64: with near-noiseless outputs (a Cartpole state change) the kernel matrix is ill-conditioned and a
        # float32 Cholesky fails or its solve is far off. At the sizes max_points allows a fit costs about 1.5x float32.
        x_train, y_train = x[kept].double(), y[kept].T.contiguous().double()  # (M, D), (out, M)

        batch = torch.Size([self.out_dim])
        likelihood = gpytorch.likelihoods.GaussianLikelihood(
            batch_shape=batch, noise_constraint=gpytorch.constraints.GreaterThan(self.min_noise)
        )
        model = _independent_gps(gpytorch, x_train.expand(self.out_dim, -1, -1), y_train, likelihood, x.shape[-1]).double()
        likelihood.double()
        model.train(), likelihood.train()
        optimizer = torch.optim.Adam(model.parameters(), lr=learning_rate)
        objective = gpytorch.mlls.ExactMarginalLogLikelihood(likelihood, model)
        loss = torch.tensor(float("nan"))
        # Cholesky throughout (GPyTorch switches to conjugate gradients above 800 points by default): exact, and
        # faster at the sizes max_points allows on a CPU.
        with torch.enable_grad(), gpytorch.settings.max_cholesky_size(MAX_GP_POINTS):
            for _ in range(epochs):
                optimizer.zero_grad(set_to_none=True)
                loss = -objective(model(model.train_inputs[0]), y_train).sum() / self.out_dim
                loss.backward()
                optimizer.step()
        self._keep(model, likelihood, x_train, y_train)
        val_mse = float("nan")
        if len(val_rows):
            with torch.no_grad():
                predicted = self.target_normalizer.normalize(self.mean_change(obs[val_rows], action[val_rows]))
                val_mse = float(((predicted - y[val_rows]) ** 2).mean())
        return {"nll": loss.item(), "val_mse": val_mse, "seconds": time.perf_counter() - started, "points": float(len(kept))}

    @torch.no_grad()
    def _keep(self, model: Any, likelihood: Any, x_train: torch.Tensor, y_train: torch.Tensor) -> None:
        """The fitted hyperparameters and ``K^-1 (y - m)`` (by Cholesky), zero-padded to ``max_points``."""
        n = len(x_train)
        lengthscales = model.covar_module.base_kernel.lengthscale.reshape(self.out_dim, -1)
        outputscales = model.covar_module.outputscale.reshape(self.out_dim)
        constants = model.mean_module.constant.reshape(self.out_dim)
        noise = likelihood.noise.reshape(self.out_dim)
        scaled = x_train.unsqueeze(0) / lengthscales.unsqueeze(1)
        kernel = outputscales.view(-1, 1, 1) * torch.exp(-0.5 * torch.cdist(scaled, scaled).square())
        kernel = kernel + noise.view(-1, 1, 1) * torch.eye(n)
        factor, _ = torch.linalg.cholesky_ex(kernel.double())
        residual = (y_train - constants.view(-1, 1)).double().unsqueeze(-1)
        weights = torch.cholesky_solve(residual, factor).squeeze(-1).float()
        self.inputs.zero_(), self.weights.zero_()
        self.inputs[:n], self.weights[:, :n] = x_train, weights
        self.n_points.fill_(n)
        self.lengthscales.copy_(lengthscales), self.outputscales.copy_(outputscales), self.constants.copy_(constants)
        self._refresh()


def _independent_gps(gpytorch: Any, train_x: torch.Tensor, train_y: torch.Tensor, likelihood: Any, in_dim: int) -> Any:
    """GPyTorch's batch of independent exact GPs, one per output: constant mean, scaled ARD RBF kernel."""
    batch = train_y.shape[:-1]

    class IndependentGPs(gpytorch.models.ExactGP):
        def __init__(self) -> None:
            super().__init__(train_x, train_y, likelihood)
            self.mean_module = gpytorch.means.ConstantMean(batch_shape=batch)
            self.covar_module = gpytorch.kernels.ScaleKernel(
                gpytorch.kernels.RBFKernel(ard_num_dims=in_dim, batch_shape=batch), batch_shape=batch
            )

        def forward(self, x: torch.Tensor) -> Any:
            return gpytorch.distributions.MultivariateNormal(self.mean_module(x), self.covar_module(x))

    return IndependentGPs()

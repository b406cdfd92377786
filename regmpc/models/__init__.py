"""Learned models: dynamics (single network and ensemble in one class) and trajectory regularisers."""

from regmpc.models.dae import DenoisingAutoencoder
from regmpc.models.dynamics import ProbabilisticDynamics
from regmpc.models.gaussian import GaussianDensity
from regmpc.models.mlp import BatchedMLP
from regmpc.models.normalizer import Normalizer
from regmpc.models.regularizer import WindowRegularizer

__all__ = ["BatchedMLP", "DenoisingAutoencoder", "GaussianDensity", "Normalizer", "ProbabilisticDynamics", "WindowRegularizer"]

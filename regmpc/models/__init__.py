"""Learned models: dynamics (the MLP, its ensemble and the LSTM behind one interface) and trajectory regularisers."""

from regmpc.models.base import Dynamics, StatelessStep
from regmpc.models.dae import DenoisingAutoencoder
from regmpc.models.dynamics import ProbabilisticDynamics
from regmpc.models.gaussian import GaussianDensity
from regmpc.models.mlp import BatchedMLP
from regmpc.models.normalizer import Normalizer
from regmpc.models.recurrent import RecurrentDynamics
from regmpc.models.registry import DYNAMICS, REGULARIZERS, make_dynamics, make_regularizer
from regmpc.models.regularizer import WindowRegularizer

__all__ = [
    "DYNAMICS",
    "REGULARIZERS",
    "BatchedMLP",
    "DenoisingAutoencoder",
    "Dynamics",
    "GaussianDensity",
    "Normalizer",
    "ProbabilisticDynamics",
    "RecurrentDynamics",
    "StatelessStep",
    "WindowRegularizer",
    "make_dynamics",
    "make_regularizer",
]

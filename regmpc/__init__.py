"""regmpc: model-based RL with DAE-regularised trajectory optimisation, for Stable-Baselines3.

Importing it registers the project's Gymnasium environments (``regmpc_envs``; MuJoCo is loaded
only when one of them is made).
"""

import regmpc_envs

from regmpc.pets import PETS
from regmpc.regmpc import MlpPolicy, MPCPolicy, RegularizedMPC
from regmpc.version import __version__

regmpc_envs.register_envs()

__all__ = ["PETS", "MPCPolicy", "MlpPolicy", "RegularizedMPC", "__version__"]

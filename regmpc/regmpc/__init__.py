"""RegularizedMPC: Algorithm 1 of Boney et al. 2019 (``regmpc.py``) and its MPC policy (``policies.py``)."""

from regmpc.regmpc.policies import MlpPolicy, MPCPolicy, MPCSettings
from regmpc.regmpc.regmpc import RegularizedMPC

__all__ = ["MPCPolicy", "MPCSettings", "MlpPolicy", "RegularizedMPC"]

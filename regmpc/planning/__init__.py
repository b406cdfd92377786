"""Planners over an objective on action sequences, and the objective itself."""

from regmpc.planning.adam import AdamPlanner
from regmpc.planning.base import Planner
from regmpc.planning.cem import CEMPlanner
from regmpc.planning.icem import ICEMPlanner
from regmpc.planning.mppi import MPPIPlanner
from regmpc.planning.objective import Objective, TrajectoryObjective
from regmpc.planning.random_shooting import RandomShootingPlanner

PLANNERS = ("cem", "adam", "mppi", "icem", "random")

__all__ = [
    "PLANNERS",
    "AdamPlanner",
    "CEMPlanner",
    "ICEMPlanner",
    "MPPIPlanner",
    "Objective",
    "Planner",
    "RandomShootingPlanner",
    "TrajectoryObjective",
]

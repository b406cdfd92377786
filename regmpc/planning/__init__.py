"""Planners over an objective on action sequences, the objective itself, and the planners by name."""

from regmpc.planning.adam import AdamPlanner
from regmpc.planning.base import Planner
from regmpc.planning.cem import CEMPlanner
from regmpc.planning.icem import ICEMPlanner
from regmpc.planning.mppi import MPPIPlanner
from regmpc.planning.objective import Objective, TrajectoryObjective
from regmpc.planning.random_shooting import RandomShootingPlanner
from regmpc.planning.registry import make_planner, planner_class, planner_names, planner_settings, register_planner

__all__ = [
    "AdamPlanner",
    "CEMPlanner",
    "ICEMPlanner",
    "MPPIPlanner",
    "Objective",
    "Planner",
    "RandomShootingPlanner",
    "TrajectoryObjective",
    "make_planner",
    "planner_class",
    "planner_names",
    "planner_settings",
    "register_planner",
]

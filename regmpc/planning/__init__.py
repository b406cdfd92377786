"""Planners over an objective on action sequences, and the objective itself."""

from regmpc.planning.adam import AdamPlanner
from regmpc.planning.base import Planner
from regmpc.planning.cem import CEMPlanner
from regmpc.planning.objective import Objective, TrajectoryObjective

PLANNERS = ("cem", "adam")

__all__ = ["PLANNERS", "AdamPlanner", "CEMPlanner", "Objective", "Planner", "TrajectoryObjective"]

"""PETS (Chua et al. 2018) on RegularizedMPC's loop and policy."""

from regmpc.pets.pets import PETS

__all__ = ["PETS"]

"""Gymnasium environments of mooring-gym."""

from mooring_gym.envs.inline_mooring import InlineMooringEnv
from mooring_gym.start import StartDistribution

__all__ = ["InlineMooringEnv", "StartDistribution"]

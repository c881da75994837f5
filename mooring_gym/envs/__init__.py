"""Gymnasium environments of mooring-gym."""

from mooring_gym.envs.inline_mooring import InlineMooringEnv, StartDistribution

__all__ = ["InlineMooringEnv", "StartDistribution"]

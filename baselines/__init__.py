"""Reference policies for InlineMooring-v0, acting through stable-baselines3's ``predict``."""

from baselines.common.batching import Policy
from baselines.controllers.pd_tracker import PDPathTracker
from baselines.controllers.random_policy import RandomPolicy

__all__ = ["PDPathTracker", "Policy", "RandomPolicy"]

"""Reference policies for InlineMooring-v0, acting through stable-baselines3's ``predict``."""

from baselines.batching import Policy
from baselines.pd_tracker import PDPathTracker
from baselines.random_policy import RandomPolicy

__all__ = ["PDPathTracker", "Policy", "RandomPolicy"]

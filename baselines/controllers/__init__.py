"""Policies with stable-baselines3's ``predict``, and the ``--policy`` registry that builds them.

The NMPC and its estimator, the PD tracker, the random policy, distilled and SB3 policies (with
their statistics and residuals). It imports only :mod:`baselines.common`.
"""

"""Learning agents and judging them: training, distillation, ensembles, the benchmark.

``train`` (with seeds and the zoo's hyperparameter files), ``distill`` and its ensembles, the
residual's training env, and ``benchmark`` with its intervals. It stands on the other three
subpackages; nothing of theirs imports it.
"""

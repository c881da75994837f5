"""Studies: the experiments behind the docs' findings, beside the library, not installed.

Each module is one study and runs from the checkout as ``python -m studies.<name>``: the
robustness study's report and figures, the docs' table generator, the learning-aid ablation,
the off-policy exploration probe, the NMPC's tolerance of action noise, the sensitivity table
and the physics figures (plant, gusts, loading line). They import ``mooring_gym`` and
``baselines``; nothing there imports them.
"""

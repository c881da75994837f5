"""``python -m baselines.benchmark``: the command of :mod:`baselines.learning.benchmark`."""

from baselines.learning.benchmark import main

if __name__ == "__main__":
    main()

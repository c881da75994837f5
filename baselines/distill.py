"""``python -m baselines.distill``: the command of :mod:`baselines.learning.distill`."""

from baselines.learning.distill import main

if __name__ == "__main__":
    main()

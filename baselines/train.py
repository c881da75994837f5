"""``python -m baselines.train``: the command of :mod:`baselines.learning.train`."""

from baselines.learning.train import main

if __name__ == "__main__":
    main()

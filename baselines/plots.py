"""``python -m baselines.plots``: the command of :mod:`baselines.running.plots`."""

from baselines.running.plots import main

if __name__ == "__main__":
    main()

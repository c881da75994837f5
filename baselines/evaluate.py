"""``python -m baselines.evaluate``: the command of :mod:`baselines.running.evaluate`."""

from baselines.running.evaluate import main

if __name__ == "__main__":
    main()

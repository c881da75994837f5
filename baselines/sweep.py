"""``python -m baselines.sweep``: the command of :mod:`baselines.running.sweep`."""

from baselines.running.sweep import main

if __name__ == "__main__":
    main()

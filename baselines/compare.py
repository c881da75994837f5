"""``python -m baselines.compare``: the command of :mod:`baselines.running.compare`."""

from baselines.running.compare import main

if __name__ == "__main__":
    main()

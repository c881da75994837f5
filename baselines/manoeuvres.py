"""``python -m baselines.manoeuvres``: the command of :mod:`baselines.running.manoeuvres`."""

from baselines.running.manoeuvres import main

if __name__ == "__main__":
    main()

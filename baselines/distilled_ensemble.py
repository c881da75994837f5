"""``python -m baselines.distilled_ensemble``: the command of its module in ``learning``."""

from baselines.learning.distilled_ensemble import main

if __name__ == "__main__":
    main()

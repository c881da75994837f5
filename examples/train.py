"""Train a stable-baselines3 agent on InlineMooring-v0: ``baselines.learning.train`` as a script.

    python examples/train.py --algo ppo --scenario none --out runs/ppo-none
    python examples/train.py --algo sac --total-timesteps 300000 --seed 1

Every option of ``python -m baselines.train --help`` (also installed as ``mooring-gym-train``).
"""

from baselines.learning.train import main

if __name__ == "__main__":
    main()

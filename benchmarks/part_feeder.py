"""The part_feeder scenario's benchmark: its supervisor's size for growing fences and its rollouts, supervised and not
(:mod:`scenario` for ``part_feeder``; the size options are ``--max-fences`` and ``--rollout-fences``).

    python benchmarks/part_feeder.py --part both --out benchmarks/results/part_feeder.json
"""
from scenario import main

if __name__ == "__main__":
    main("part_feeder")

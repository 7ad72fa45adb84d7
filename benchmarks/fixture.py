"""The fixture scenario's benchmark: its supervisor's size for growing clamps and its rollouts, supervised and not
(:mod:`scenario` for ``fixture``; the size options are ``--max-clamps`` and ``--rollout-clamps``).

    python benchmarks/fixture.py --part both --out benchmarks/results/fixture.json
"""
from scenario import main

if __name__ == "__main__":
    main("fixture")

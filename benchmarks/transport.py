"""The transport scenario's benchmark: its supervisor's size for growing robots and its rollouts, supervised and not
(:mod:`scenario` for ``transport``; the size options are ``--max-robots`` and ``--rollout-robots``).

    python benchmarks/transport.py --part both --out benchmarks/results/transport.json
"""
from scenario import main

if __name__ == "__main__":
    main("transport")

"""The fingers scenario for every N = 3 … 8: each under its synthesized supervisor and without it.

    python benchmarks/fingers_agents.py --out benchmarks/results/fingers_agents.json

For each N: synthesize supC for the scenario's model (the seed's for N agents plus LIFT_HOLD; symbolic engine,
no cache), compile it to tables, and roll out ``--envs`` environments × ``--steps`` steps twice with the same
seeds and the scripted policy (ε = ``--epsilon``): supervised and unsupervised (:func:`jaxsim.rollout.run`
over :class:`jaxsim.shield.SupervisorWrapper`). Records per arm: orientation reached, violations, environments
with a physical failure, failures by kind, model mismatches of detections, and the wall times of synthesis,
compilation and the rollout. Each N runs in this process, one after the other; the record is written after every
N (atomically), so an interrupted run keeps what it measured.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path[:0] = [HERE, os.path.join(HERE, os.pardir)]


def measure(agents: int, envs: int, steps: int, epsilon: float, seed: int) -> dict:
    import jax
    import numpy as np

    import symsup
    from jaxsim import rollout
    from jaxsim.manipulation.brax_env import Outcome
    from jaxsim.manipulation.scenario import fingers, fingers_problem
    from jaxsim.shield import SupervisorWrapper

    t0 = time.perf_counter()
    problem = fingers_problem(agents)
    sup = symsup.synthesize(problem)
    synthesis_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    env = fingers(agents, supervisor=sup)
    policy = env.policy(epsilon=epsilon)
    tables_s = time.perf_counter() - t0
    keys = jax.random.split(jax.random.PRNGKey(seed), envs)
    rec = {"agents": agents, "controlled_states": int(sup.controlled_states), "synthesis_seconds": synthesis_s,
           "tables_seconds": tables_s, "table_form": type(env.tables.psi).__name__,
           "guide": policy.guide is not None}
    arms = {label: SupervisorWrapper(env, env.tables, shielded=label == "supervised")
            for label in ("supervised", "unsupervised")}
    t0 = time.perf_counter()
    carry = rollout.start(arms["supervised"], policy, keys)
    exe = rollout.compiled(envs, steps).lower(arms["supervised"], policy, carry, jax.numpy.int32(0)).compile()
    rec["compile_seconds"] = time.perf_counter() - t0       # one program for both arms (shielded is a leaf)
    for label, wrapped in arms.items():
        carry = rollout.start(wrapped, policy, keys)
        t0 = time.perf_counter()
        end, _ = exe(wrapped, policy, carry, jax.numpy.int32(0))
        m = Outcome.of(jax.block_until_ready(end.totals))
        run_s = time.perf_counter() - t0
        rec[label] = {"reached": float(m.reached.mean()), "violations": int(m.violations.sum()),
                      "envs_violating": int((m.violations > 0).sum()), "envs_failed": int(m.failed.sum()),
                      "physical_failures": {k: int(v.sum()) for k, v in m.failures.items()},
                      "mismatches": int(m.mismatches.sum()), "detections": int(m.detections.sum()),
                      "mismatch_rate": float(m.mismatches.sum() / max(int(m.detections.sum()), 1)),
                      "blocked": int(m.blocked.sum()), "env_steps": envs * steps,
                      "seconds": run_s,
                      "spec_envs_violating": {k: int((v > 0).sum()) for k, v in m.spec_violations.items()},
                      "spec_envs_failed_after": {k: int((v > 0).sum()) for k, v in m.failed_after.items()},
                      "max_penetration_m": float(np.max(m.penetration))}
    return rec


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--agents", type=int, nargs="+", default=[3, 4, 5, 6, 7, 8])
    ap.add_argument("--envs", type=int, default=128)
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--epsilon", type=float, default=0.3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--devices", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    if args.devices > 1:
        os.environ["XLA_FLAGS"] = (os.environ.get("XLA_FLAGS", "")
                                   + f" --xla_force_host_platform_device_count={args.devices}")
    import jaxsim._quiet  # noqa: F401
    from runner import machine_info
    from symsup.io.atomic import write_text_atomic

    out = {"envs": args.envs, "steps": args.steps, "epsilon": args.epsilon, "seed": args.seed,
           "machine": machine_info(("jax", "jaxlib", "mujoco", "mujoco-mjx", "brax", "numpy", "dd")), "runs": []}
    for n in args.agents:
        rec = measure(n, args.envs, args.steps, args.epsilon, args.seed)
        out["runs"].append(rec)
        s, u = rec["supervised"], rec["unsupervised"]
        print(f"N={n}: supervised reached {s['reached']:.1%}, {s['violations']} violations, {s['envs_failed']} "
              f"envs failed, {s['mismatches']}/{s['detections']} mismatches; unsupervised reached "
              f"{u['reached']:.1%}, {u['envs_failed']} envs failed", flush=True)
        if args.out:
            write_text_atomic(args.out, json.dumps(out, indent=2) + "\n")


if __name__ == "__main__":
    main()

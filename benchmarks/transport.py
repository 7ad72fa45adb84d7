"""The transport scenario: its supervisor's size for growing N, and rollouts under it and without it.

    python benchmarks/transport.py --part sizes --out benchmarks/results/transport_sizes.json
    python benchmarks/transport.py --part rollouts --out benchmarks/results/transport.json

1. **Sizes.** For N = 1, 2, … robots (k = N): supC of :func:`symsup.examples.transport.transport_problem` with
   the symbolic engine (and the explicit one while N ≤ ``--explicit-up-to``, both counts compared), until the
   symbolic engine needs more than ``--cap`` seconds or N reaches ``--max-robots``.
2. **Rollouts.** For each N of ``--rollout-robots`` (the scene's 3 … 6): ``--envs`` environments × ``--steps``
   steps, supervised and unsupervised with the same seeds and the scripted policy (ε = ``--epsilon``), through
   :func:`jaxsim.rollout.run` over :class:`jaxsim.shield.SupervisorWrapper`; one compiled program per N serves
   both arms (in chunks of ``--chunk`` environments on one device: the scene's step at 1,024 environments a
   chunk, or on two devices, left XLA:CPU's threads waiting on one another for good). Records per arm: the
   object at its goal, violations, environments with a physical failure, failures by kind, model mismatches,
   the largest heading error, per specification the environments violating
   it and those failing within K steps of a violation, and the rollout's seconds.

The record is written after every measurement (atomically), so an interrupted run keeps what it measured.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path[:0] = [HERE, os.path.join(HERE, os.pardir)]


def size(robots: int, cap: float, explicit: bool) -> dict:
    """supC's size for ``robots`` robots, symbolic (and explicit)."""
    import symsup
    from symsup.errors import BudgetExceeded
    from symsup.examples.transport import transport_problem

    problem = transport_problem(robots)
    rec: dict = {"robots": robots, "components": len(problem.components), "events": len(problem.events)}
    for method in ("symbolic",) + (("explicit",) if explicit else ()):
        t0 = time.perf_counter()
        try:
            sup = symsup.synthesize(problem, method=method, time_limit=cap)
        except BudgetExceeded as exc:
            rec[method] = {"status": "over the cap", "seconds": time.perf_counter() - t0, "message": str(exc)}
            continue
        rec[method] = {"status": "ok", "seconds": time.perf_counter() - t0,
                       "controlled_states": int(sup.controlled_states)}
    return rec


def rollouts(robots: int, envs: int, steps: int, epsilon: float, seed: int, chunk: int) -> dict:
    """Both arms of the transport for ``robots`` robots (module docstring)."""
    import jax
    import numpy as np

    from jaxsim import rollout
    from jaxsim.shield import SupervisorWrapper
    from jaxsim.transport.env import Outcome
    from jaxsim.transport.scenario import transport

    t0 = time.perf_counter()
    env = transport(robots, cache="")
    policy = env.policy(epsilon=epsilon)
    rec = {"robots": robots, "envs": envs, "steps": steps, "chunk": chunk,
           "controlled_states": int(env.synthesis["controlled_states"]),
           "setup_seconds": time.perf_counter() - t0, "failure_window": env.failure_window}
    keys = jax.random.split(jax.random.PRNGKey(seed), envs)
    arms = {label: SupervisorWrapper(env, env.tables, shielded=label == "supervised")
            for label in ("supervised", "unsupervised")}
    t0 = time.perf_counter()
    carry = rollout.start(arms["supervised"], policy, keys)
    program = rollout.compiled(envs, steps, chunk=chunk)
    exe = program.lower(arms["supervised"], policy, carry, jax.numpy.int32(0)).compile()
    rec["compile_seconds"] = time.perf_counter() - t0
    for label, wrapped in arms.items():
        carry = rollout.start(wrapped, policy, keys)
        t0 = time.perf_counter()
        end, _ = exe(wrapped, policy, carry, jax.numpy.int32(0))
        m = Outcome.of(jax.block_until_ready(end.totals))
        seconds = time.perf_counter() - t0
        rec[label] = {"reached": float(m.reached.mean()), "completed": float((m.steps >= 0).mean()),
                      "violations": int(m.violations.sum()), "envs_violating": int((m.violations > 0).sum()),
                      "envs_failed": int(m.failed.sum()),
                      "physical_failures": {k: int(v.sum()) for k, v in m.failures.items()},
                      "mismatches": int(m.mismatches.sum()), "detections": int(m.detections.sum()),
                      "blocked": int(m.blocked.sum()), "env_steps": envs * steps, "seconds": seconds,
                      "env_steps_per_second": envs * steps / seconds, "max_turn_rad": float(np.max(m.turn)),
                      "spec_envs_violating": {k: int((v > 0).sum()) for k, v in m.spec_violations.items()},
                      "spec_envs_failed_after": {k: int((v > 0).sum()) for k, v in m.failed_after.items()}}
    return rec


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cap", type=float, default=60.0, help="seconds per engine and size")
    ap.add_argument("--max-robots", type=int, default=64)
    ap.add_argument("--explicit-up-to", type=int, default=5, help="the explicit engine for N up to this")
    ap.add_argument("--rollout-robots", type=int, nargs="*", default=[3, 4, 5, 6])
    ap.add_argument("--envs", type=int, default=2048)
    ap.add_argument("--steps", type=int, default=500)
    ap.add_argument("--epsilon", type=float, default=0.3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--chunk", type=int, default=256, help="environments per vmapped chunk (1,024: XLA:CPU hangs)")
    ap.add_argument("--devices", type=int, default=1)
    ap.add_argument("--part", choices=("sizes", "rollouts", "both"), default="both")
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    if args.devices > 1:
        os.environ["XLA_FLAGS"] = (os.environ.get("XLA_FLAGS", "")
                                   + f" --xla_force_host_platform_device_count={args.devices}")
    import jaxsim._quiet  # noqa: F401
    from runner import machine_info
    from symsup.io.atomic import write_text_atomic

    out = {"command": "python benchmarks/transport.py " + " ".join(sys.argv[1:]), "cap": args.cap,
           "epsilon": args.epsilon, "seed": args.seed,
           "machine": machine_info(("jax", "jaxlib", "mujoco", "mujoco-mjx", "brax", "numpy", "dd")),
           "sizes": [], "rollouts": []}

    def save() -> None:
        if args.out:
            write_text_atomic(args.out, json.dumps(out, indent=2) + "\n")

    for n in range(1, args.max_robots + 1 if args.part != "rollouts" else 1):
        rec = size(n, args.cap, n <= args.explicit_up_to)
        out["sizes"].append(rec)
        save()
        sym = rec["symbolic"]
        print(f"N={n}: symbolic {sym['status']} in {sym['seconds']:.2f} s, "
              f"{sym.get('controlled_states', '-')} states", flush=True)
        if sym["status"] != "ok" or sym["seconds"] > args.cap:
            break
    for n in (args.rollout_robots if args.part != "sizes" else ()):
        rec = rollouts(n, args.envs, args.steps, args.epsilon, args.seed, args.chunk)
        out["rollouts"].append(rec)
        save()
        s, u = rec["supervised"], rec["unsupervised"]
        print(f"N={n}: supervised at goal {s['reached']:.1%}, {s['violations']} violations, {s['envs_failed']} envs "
              f"failed, {s['env_steps_per_second']:,.0f} env-steps/s; unsupervised at goal {u['reached']:.1%}, "
              f"{u['envs_failed']} envs failed", flush=True)


if __name__ == "__main__":
    main()

"""A simulated scenario's benchmark: its supervisor's size for a growing size parameter, and rollouts under the
supervisor and without it (``benchmarks/fixture.py``, ``benchmarks/part_feeder.py``, … call it for theirs).

    python benchmarks/fixture.py --part sizes --out benchmarks/results/fixture_sizes.json
    python benchmarks/part_feeder.py --part both --out benchmarks/results/part_feeder.json

1. **Sizes.** For n = 1, 2, …: supC of the scenario's DES model (``symsup.demo.SCENARIOS[name].problem``) with the
   symbolic engine (and the explicit one while n is at most ``--explicit-up-to``, both counts compared), until the
   symbolic engine needs more than ``--cap`` seconds (its ``time_limit`` is checked between fixed-point steps, so
   the last size may run past it) or n passes ``--max-size`` (alias ``--max-<size option>``).
2. **Rollouts.** For each n of ``--rollout-sizes`` (alias ``--rollout-<size option>``): ``--envs`` environments ×
   ``--steps`` steps (default: the scenario's episode), supervised and unsupervised with the same seeds and the
   scripted policy (ε = ``--epsilon``), through :func:`jaxsim.rollout.run` over
   :class:`jaxsim.shield.SupervisorWrapper`; one compiled program per n serves both arms. Records per arm: the
   task reached, done (reached and the DES marked), violations, environments with a physical failure, failures
   by kind, model mismatches, the scenario's own measures (its demo's ``arm_extras``), per specification the
   environments violating it and those failing within K steps of a violation, and the rollout's seconds.

The record is written after every measurement (atomically), so an interrupted run keeps what it measured.
"""
from __future__ import annotations

import argparse
import importlib
import json
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULTS = {"fixture": dict(most=64, explicit=5, sizes=[2, 3, 4]),
            "part_feeder": dict(most=64, explicit=4, sizes=[2, 3]),
            "transport": dict(most=64, explicit=5, sizes=[3, 4, 5, 6], steps=500, devices=1)}
"""Per scenario: the largest size tried, the largest the explicit engine runs, the sizes rolled out, and where
they differ from the defaults the steps (the scenario's episode) and the XLA devices (one per core; the
transport's scene on two devices left XLA:CPU's threads waiting on one another for good)."""


def _demo_spec(name: str):
    """The scenario's :class:`jaxsim.scenarios.demo.DemoSpec` (``jaxsim.<name>.demo.SPEC``)."""
    return importlib.import_module(f"jaxsim.{name}.demo").SPEC


def size(name: str, n: int, cap: float, explicit: bool) -> dict:
    """supC's size for size ``n`` of scenario ``name``, symbolic (and explicit)."""
    import symsup
    from symsup.demo import SCENARIOS, _call
    from symsup.errors import BudgetExceeded

    sc = SCENARIOS[name]
    problem = _call(sc.problem, n)
    rec: dict = {sc.size: n, "components": len(problem.components), "events": len(problem.events)}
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


def rollouts(name: str, n: int, envs: int, steps: int, epsilon: float, seed: int, chunk: int | None) -> dict:
    """Both arms of scenario ``name`` at size ``n`` (module docstring), in vmapped chunks of ``chunk`` environments
    (None: the scenario's demo chunk, else :data:`jaxsim.rollout.CHUNK`)."""
    import jax

    from jaxsim import rollout
    from jaxsim.shield import SupervisorWrapper

    spec = _demo_spec(name)
    if chunk is None:
        chunk = rollout.CHUNK if spec.chunk is None else spec.chunk(n)
    t0 = time.perf_counter()
    env = spec.make(n, cache="")
    policy = env.policy(epsilon=epsilon)
    rec = {spec.size: n, "envs": envs, "steps": steps, "chunk": min(chunk, envs),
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
        m = spec.outcome(jax.block_until_ready(end.totals))
        seconds = time.perf_counter() - t0
        rec[label] = {"reached": float(m.reached.mean()), "completed": float((m.steps >= 0).mean()),
                      "violations": int(m.violations.sum()),
                      "envs_violating": int((m.violations > 0).sum()), "envs_failed": int(m.failed.sum()),
                      "physical_failures": {k: int(v.sum()) for k, v in m.failures.items()},
                      "mismatches": int(m.mismatches.sum()), "detections": int(m.detections.sum()),
                      "blocked": int(m.blocked.sum()), "env_steps": envs * steps, "seconds": seconds,
                      "env_steps_per_second": envs * steps / seconds, **spec.arm_extras(m),
                      "spec_envs_violating": {k: int((v > 0).sum()) for k, v in m.spec_violations.items()},
                      "spec_envs_failed_after": {k: int((v > 0).sum()) for k, v in m.failed_after.items()}}
    return rec


def main(name: str, argv: list[str] | None = None) -> None:
    """The benchmark of scenario ``name`` (module docstring) on the command line ``argv``."""
    from symsup.demo import SCENARIOS

    sc = SCENARIOS[name]
    d = DEFAULTS[name]
    ap = argparse.ArgumentParser(description=f"The {name} scenario: {__doc__.splitlines()[0]}")
    ap.add_argument("--cap", type=float, default=60.0, help="seconds per engine and size")
    ap.add_argument("--max-size", f"--max-{sc.size}", dest="max_size", type=int, default=d["most"])
    ap.add_argument("--explicit-up-to", type=int, default=d["explicit"], help="the explicit engine up to this size")
    ap.add_argument("--rollout-sizes", f"--rollout-{sc.size}", dest="rollout_sizes", type=int, nargs="*",
                    default=d["sizes"])
    ap.add_argument("--envs", type=int, default=2048)
    ap.add_argument("--steps", type=int, default=d.get("steps", sc.steps))
    ap.add_argument("--chunk", type=int, default=None, help="environments per vmapped chunk (default: the scenario's)")
    ap.add_argument("--epsilon", type=float, default=0.3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--devices", type=int, default=d.get("devices", os.cpu_count() or 1))
    ap.add_argument("--part", choices=("sizes", "rollouts", "both"), default="both")
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)
    if args.devices > 1:
        os.environ["XLA_FLAGS"] = (os.environ.get("XLA_FLAGS", "")
                                   + f" --xla_force_host_platform_device_count={args.devices}")
    import jaxsim._quiet  # noqa: F401
    from runner import machine_info
    from symsup.io.atomic import write_text_atomic

    out = {"command": " ".join(["python", os.path.relpath(sys.argv[0], os.path.dirname(HERE)), *sys.argv[1:]]),
           "cap": args.cap, "epsilon": args.epsilon, "seed": args.seed,
           "machine": machine_info(("jax", "jaxlib", "mujoco", "mujoco-mjx", "brax", "numpy", "dd")),
           "sizes": [], "rollouts": []}

    def save() -> None:
        if args.out:
            write_text_atomic(args.out, json.dumps(out, indent=2) + "\n")

    for n in range(1, args.max_size + 1 if args.part != "rollouts" else 1):
        rec = size(name, n, args.cap, n <= args.explicit_up_to)
        out["sizes"].append(rec)
        save()
        sym = rec["symbolic"]
        print(f"{sc.size}={n}: symbolic {sym['status']} in {sym['seconds']:.2f} s, "
              f"{sym.get('controlled_states', '-')} states", flush=True)
        if sym["status"] != "ok" or sym["seconds"] > args.cap:
            break
    for n in (args.rollout_sizes if args.part != "sizes" else ()):
        rec = rollouts(name, n, args.envs, args.steps, args.epsilon, args.seed, args.chunk)
        out["rollouts"].append(rec)
        save()
        s, u = rec["supervised"], rec["unsupervised"]
        print(f"{sc.size}={n}: supervised reached {s['reached']:.1%}, {s['violations']} violations, "
              f"{s['envs_failed']} envs failed, {s['env_steps_per_second']:,.0f} env-steps/s; unsupervised reached "
              f"{u['reached']:.1%}, {u['envs_failed']} envs failed", flush=True)


if __name__ == "__main__":
    if len(sys.argv) < 2 or sys.argv[1] not in DEFAULTS:
        sys.exit(f"usage: python benchmarks/scenario.py {{{','.join(DEFAULTS)}}} [options]")
    main(sys.argv[1], sys.argv[2:])

"""Closed-loop rollout throughput: env-steps/s of the manipulation demo, supervised vs unsupervised.

One *env-step* is one environment advancing one physics step (MJX, ``timestep`` 5 ms) with its controllers,
detections, supervisor mask and DES update: one step of the closed loop :func:`jaxsim.rollout.run` over
``jaxsim.make("fingers")`` wrapped by :class:`jaxsim.shield.SupervisorWrapper`. Both rollouts run the same
compiled program (the wrapper's shielded flag is a traced leaf) with the same seeds, batch and policy; it is
compiled ahead of time (timed as ``compile_seconds``), then each figure is the best of ``--repeats`` runs, the two
interleaved. The overhead is 1 − (supervised rate / unsupervised rate): the programs are the same, so it measures
the machine's noise. Each run also records its outcome (orientation reached, violations, model mismatches per
detection, environments with a physical failure and the failures by kind, penetration), so solver settings can be
compared on quality and speed:

    python benchmarks/rollout.py --json --out benchmarks/results/rollout.json
    python benchmarks/rollout.py --solver 10:10 10:4 10:2 6:4 --envs 1024 --steps 400 --repeats 1 \\
        --devices 2 --json --out benchmarks/results/rollout_solver_sweep.json

``--devices N`` splits the host into N XLA devices (``--xla_force_host_platform_device_count``) and shards the
batch over them; ``--chunk`` bounds the environments per vmapped chunk (see
:func:`jaxsim.rollout.compiled`); a watchdog (``--timeout``) dumps every thread's stack and exits should
XLA ever hang. The last line of ``--json`` output is one JSON object.
"""
from __future__ import annotations

import argparse
import dataclasses
import faulthandler
import json
import os
import sys
import time


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--envs", type=int, default=4096)
    ap.add_argument("--agents", type=int, default=4, help="fingers, 3 … 8")
    ap.add_argument("--steps", type=int, default=250)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--chunk", type=int, default=1024)
    ap.add_argument("--devices", type=int, default=1)
    ap.add_argument("--solver", nargs="+", default=None, metavar="ITER:LS",
                    help="MJX CG iterations and line-search iterations to compare, e.g. 10:10 10:4 "
                         "(default: the scene's)")
    ap.add_argument("--timeout", type=float, default=1200.0,
                    help="watchdog: dump every thread's stack and exit (status 1) if still running after this many s")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    faulthandler.dump_traceback_later(args.timeout, exit=True)
    if args.devices > 1:
        os.environ["XLA_FLAGS"] = (os.environ.get("XLA_FLAGS", "")
                                   + f" --xla_force_host_platform_device_count={args.devices}")
    here = os.path.dirname(os.path.abspath(__file__))
    sys.path[:0] = [here, os.path.join(here, os.pardir)]
    import jax
    import jax.numpy as jnp

    from jaxsim import make, rollout
    from jaxsim.manipulation.brax_env import Outcome
    from jaxsim.manipulation.model import Params
    from jaxsim.shield import SupervisorWrapper
    from runner import machine_info

    machine = machine_info(("jax", "jaxlib", "mujoco", "mujoco-mjx", "brax", "numpy"))
    keys = jax.random.split(jax.random.PRNGKey(0), args.envs)
    settings = []
    default = f"{Params().solver_iterations}:{Params().ls_iterations}"
    for setting in args.solver or [default]:
        it, ls = (int(x) for x in setting.split(":"))
        env = make("fingers", agents=args.agents,
                   params=dataclasses.replace(Params(agents=args.agents), solver_iterations=it, ls_iterations=ls))
        policy = env.policy(epsilon=0.3)
        arms = {supervised: SupervisorWrapper(env, env.tables, shielded=supervised) for supervised in (False, True)}
        f = rollout.compiled(args.envs, args.steps, chunk=args.chunk)
        t0 = time.perf_counter()
        carry = rollout.start(arms[True], policy, keys)
        exe = f.lower(arms[True], policy, carry, jnp.int32(0)).compile()
        compile_s = time.perf_counter() - t0
        res, times, totals = {}, {False: [], True: []}, {}
        for _ in range(args.repeats):            # interleaved, so both see the same machine load
            for supervised in (False, True):
                start = rollout.start(arms[supervised], policy, keys)
                jax.block_until_ready(start)
                t0 = time.perf_counter()
                end, _ = exe(arms[supervised], policy, start, jnp.int32(0))
                totals[supervised] = jax.block_until_ready(end.totals)
                times[supervised].append(time.perf_counter() - t0)
        for supervised in (False, True):
            label = "supervised" if supervised else "unsupervised"
            m = Outcome.of(totals[supervised])
            res[label] = {"env_steps_per_second": args.envs * args.steps / min(times[supervised]),
                          "seconds": min(times[supervised]), "all_seconds": times[supervised],
                          "env_steps": args.envs * args.steps,
                          "reached": float(m.reached.mean()), "violations": int(m.violations.sum()),
                          "mismatches": int(m.mismatches.sum()), "detections": int(m.detections.sum()),
                          "mismatch_rate": float(m.mismatches.sum() / max(m.detections.sum(), 1)),
                          "envs_failed": int(m.failed.sum()),
                          "physical_failures": {k: int(v.sum()) for k, v in m.failures.items()},
                          "max_penetration_m": float(m.penetration.max()),
                          "mean_max_penetration_m": float(m.penetration.mean())}
            if not args.json:
                print(f"solver {it}:{ls}", label, res[label], flush=True)
        s, u = res["supervised"]["env_steps_per_second"], res["unsupervised"]["env_steps_per_second"]
        settings.append({"solver_iterations": it, "ls_iterations": ls, "compile_seconds": compile_s,
                         "supervised_env_steps_per_second": s, "unsupervised_env_steps_per_second": u,
                         "supervision_overhead": 1 - s / u, "runs": res})
    out = {"agents": args.agents, "envs": args.envs, "steps": args.steps, "chunk": args.chunk,
           "devices": len(jax.devices()),
           "device": jax.devices()[0].device_kind, "machine": machine,
           "goal_env_steps_per_second": 30000, "goal_overhead": 0.10, "settings": settings,
           **{k: settings[0][k] for k in ("supervised_env_steps_per_second", "unsupervised_env_steps_per_second",
                                          "supervision_overhead")}}
    if args.out:
        os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
        from symsup.io.atomic import write_text_atomic
        write_text_atomic(args.out, json.dumps(out, indent=2) + "\n")
    print(json.dumps(out))


if __name__ == "__main__":
    main()

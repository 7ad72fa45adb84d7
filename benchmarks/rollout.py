"""Closed-loop rollout throughput: env-steps/s of the manipulation demo, supervised vs unsupervised.

One *env-step* is one environment advancing one physics step (MJX, ``timestep`` 5 ms) with its controllers,
detections, supervisor mask (supervised only) and DES update. Both rollouts use the same seeds, batch and
policy; the overhead is 1 − (supervised rate / unsupervised rate). Each figure is the best of ``--repeats``
runs after one warm-up (compilation) run.

    python benchmarks/rollout.py --json --out benchmarks/results/rollout.json

``--devices N`` splits the host into N XLA devices (``--xla_force_host_platform_device_count``) and shards the
batch over them; ``--chunk`` bounds the environments per vmapped chunk (see
:func:`jaxsim.manipulation.rollout.run`); a watchdog (``--timeout``) dumps every thread's stack and exits should
XLA ever hang. The last line of ``--json`` output is one JSON object.
"""
from __future__ import annotations

import argparse
import faulthandler
import json
import os
import platform
import sys
import time


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--envs", type=int, default=4096)
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--chunk", type=int, default=1024)
    ap.add_argument("--devices", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=1200.0,
                    help="watchdog: dump every thread's stack and exit (status 1) if still running after this many s")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    faulthandler.dump_traceback_later(args.timeout, exit=True)
    if args.devices > 1:
        os.environ["XLA_FLAGS"] = (os.environ.get("XLA_FLAGS", "")
                                   + f" --xla_force_host_platform_device_count={args.devices}")
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir))
    import jax

    from jaxsim.des import compile_supervisor, des_components
    from jaxsim.manipulation import rollout
    from jaxsim.manipulation.env import ManipulationEnv
    from symsup import synthesize
    from symsup.examples.manipulation import manipulation_problem

    sup = synthesize(manipulation_problem(4))
    comps = des_components(sup.model, sup)
    tables = compile_supervisor(sup, components=comps)
    bridge = rollout.make_bridge(comps, tables)
    env = ManipulationEnv()
    keys = jax.random.split(jax.random.PRNGKey(0), args.envs)
    res = {}
    for supervised in (True, False):
        label = "supervised" if supervised else "unsupervised"
        t0 = time.perf_counter()
        jax.block_until_ready(rollout.run(env, tables, bridge, keys, args.steps, supervised=supervised,
                                          epsilon=0.3, chunk=args.chunk))
        compile_s = time.perf_counter() - t0
        best = float("inf")
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            m, _ = rollout.run(env, tables, bridge, keys, args.steps, supervised=supervised, epsilon=0.3,
                               chunk=args.chunk)
            jax.block_until_ready(m)
            best = min(best, time.perf_counter() - t0)
        res[label] = {"env_steps_per_second": args.envs * args.steps / best, "seconds": best,
                      "first_run_seconds": compile_s, "violations": int(m.violations.sum()),
                      "mismatches": int(m.mismatches.sum())}
        if not args.json:
            print(label, res[label], flush=True)
    sup, uns = res["supervised"]["env_steps_per_second"], res["unsupervised"]["env_steps_per_second"]
    out = {"envs": args.envs, "steps": args.steps, "chunk": args.chunk, "devices": len(jax.devices()),
           "device": jax.devices()[0].device_kind, "platform": platform.machine(), "cpus": os.cpu_count(),
           "supervised_env_steps_per_second": sup, "unsupervised_env_steps_per_second": uns,
           "supervision_overhead": 1 - sup / uns, "goal_env_steps_per_second": 30000, "goal_overhead": 0.10,
           "runs": res}
    if args.out:
        os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
        with open(args.out, "w") as f:
            json.dump(out, f, indent=2)
    print(json.dumps(out))


if __name__ == "__main__":
    main()

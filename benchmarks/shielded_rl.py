"""Shielded vs unshielded PPO (``brax.training.agents.ppo``) under the synthesized supervisor.

Each task is trained once per arm with the same seed, network, hyper-parameters and env-step budget. The policy is
a categorical distribution over the action events and idle, masked by the allowed set the observation carries
(:mod:`jaxsim.learn.masked`): the convention of masked PPO.

- ``shielded``: through :class:`jaxsim.shield.SupervisorWrapper` with Ψ (the mask is plant ∧ Ψ);
- ``shaped``: shielded, with potential-based shaping from the closed loop (:mod:`jaxsim.learn.shaping`: Φ = −d to
  the task's progress states; evaluation without the shaping term, so returns compare);
- ``unshielded``: plant-enabled only (the mask is the plant's), charged ``--penalty`` per violation.

Tasks:

- ``des_small_factory``: :class:`jaxsim.des.env.Env` over supC of Wonham's Small Factory (buffer 1), reward 1 per
  finished product (β2), uncontrollable events drawn with weights β_i = 1, λ_i = 0.1 and 1 for "nothing happens";
  the optimum is the best expected episode return, computed exactly by backward induction over the closed
  loop's reachable graph (:func:`jaxsim.des.env.optimal_return`); progress: b2;
- ``fingers``: ``jaxsim.make("fingers")`` (four fingers, MJX physics); the reference is the scripted policy's
  supervised success rate (:func:`jaxsim.rollout.run`, ε = 0) at the same horizon; progress: rotate. Beside
  training, ``random_policy``: the physical failures of uniformly random allowed commands at every step, shielded
  and unshielded (what the shield alone keeps physical, whatever a learner does).

Every env-step of training is counted on the host (:class:`jaxsim.shield.CountingWrapper`: violations and
physical failures summed per step, and the steps themselves, checked against PPO's own count). Rows per
evaluation: env_steps, return (mean eval episode return), success_rate (DES: episodes without a violation;
fingers: episodes that reached the goal), violations and physical_failures (cumulative over training so far),
env_steps_per_second (PPO's training throughput of the epoch before the evaluation). Per task: the env-steps to
80% of the reference success (fingers) or 95% of the optimum (DES) per arm, and the wrapper's overhead (env-steps/s
of a jitted, vmapped ``lax.scan`` of random scores through the bare env and through the wrapper).

    python benchmarks/shielded_rl.py --json benchmarks/results/shielded_rl.json \
        --plot benchmarks/results/shielded_rl.png
    python benchmarks/shielded_rl.py --quick            # a short run of every task
"""
from __future__ import annotations

import argparse
import functools
import json
import os
import platform
import subprocess
import sys
import time
from typing import Any

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

import jax  # noqa: E402
import jax.numpy as jnp  # noqa: E402
import numpy as np  # noqa: E402


def machine() -> dict[str, Any]:
    from importlib import metadata

    info: dict[str, Any] = {"platform": platform.platform(), "cores": os.cpu_count(),
                            "python": platform.python_version(),
                            "load_average_at_start": [round(x, 2) for x in os.getloadavg()]}
    try:
        with open("/proc/cpuinfo") as fh:
            info["cpu"] = next(ln.split(":", 1)[1].strip() for ln in fh if ln.startswith("model name"))
    except (OSError, StopIteration):
        info["cpu"] = platform.processor()
    git = subprocess.run(["git", "-C", ROOT, "rev-parse", "HEAD"], capture_output=True, text=True)
    info["commit"] = git.stdout.strip() or None
    dirty = subprocess.run(["git", "-C", ROOT, "status", "--porcelain", "--", "jaxsim", "benchmarks/shielded_rl.py"],
                           capture_output=True, text=True)
    info["dirty"] = bool(dirty.stdout.strip())
    versions = {}
    for m in ("jax", "jaxlib", "brax", "numpy", "mujoco", "mujoco-mjx", "flax", "optax"):
        try:
            versions[m] = metadata.version(m)
        except metadata.PackageNotFoundError:
            versions[m] = None
    info["versions"] = versions
    info["devices"] = [str(d) for d in jax.devices()]
    return info


# -- tasks ---------------------------------------------------------------------------------------------------------
FACTORY_WEIGHTS = {"b1": 1.0, "b2": 1.0, "l1": 0.1, "l2": 0.1}
FACTORY_IDLE = 1.0


def factory_env():
    from jaxsim.des.env import Env
    from symsup import synthesize
    from symsup.examples.textbook import small_factory

    sup = synthesize(small_factory(1))
    return Env.from_supervisor(sup, reward={"b2": 1.0}, weights=FACTORY_WEIGHTS, idle_weight=FACTORY_IDLE), sup


def fingers_env():
    from jaxsim import make

    env = make("fingers")
    return env, env.tables


# -- training ------------------------------------------------------------------------------------------------------
ARMS = ("shielded", "shaped", "unshielded")
PROGRESS = {"des_small_factory": ("b2",), "fingers": ("rotate",)}
"""The progress events of each task's shaping potential (the rewarded event; the fingers' turning command)."""


def train_arm(env, tables, arm: str, penalty: float, cfg: dict, success, progress: tuple[str, ...],
              log=print) -> dict[str, Any]:
    """One PPO run of ``arm`` (module docstring); returns its rows and totals."""
    from brax.envs.wrappers import training

    from jaxsim.learn.masked import masked_ppo_networks
    from jaxsim.learn.shaping import potential
    from jaxsim.shield import CountingWrapper, SupervisorWrapper, Tally, brax_ppo_train

    shielded = arm != "unshielded"
    phi = potential(tables, env.sizes, env.event_names, progress) if arm == "shaped" else None
    pen = 0.0 if shielded else penalty
    wrapped = SupervisorWrapper(env, tables, shielded=shielded, violation_penalty=pen, potential=phi,
                                discount=cfg["discounting"])
    eval_env = SupervisorWrapper(env, tables, shielded=shielded, violation_penalty=pen)
    keys = ("violations", "violated") + (("failed",) if "failed" in env.reset(jax.random.PRNGKey(0)).metrics else ())
    tally = Tally(keys)

    def wrap_env_fn(e, episode_length, action_repeat, randomization_fn=None):
        w = training.wrap(e, episode_length=episode_length, action_repeat=action_repeat,
                          randomization_fn=randomization_fn)
        return CountingWrapper(w, tally) if e is wrapped else w   # training env only; evaluation is not counted

    rows: list[dict[str, Any]] = []
    t0 = time.perf_counter()

    def progress_fn(step, metrics):
        total = tally.read()
        sps = metrics.get("training/sps")
        row = {"env_steps": int(step), "return": float(metrics["eval/episode_reward"]),
               "success_rate": float(success(metrics)), "violations": int(round(total["violations"])),
               "physical_failures": int(round(total.get("failed", 0.0))),
               "env_steps_per_second": None if sps is None else float(sps),
               "counted_env_steps": int(total["env_steps"]),
               "episodes_violating": int(round(total["violated"])),
               "wall_seconds": round(time.perf_counter() - t0, 1)}
        rows.append(row)
        log(f"    {arm} {row}")

    kwargs = dict(cfg)
    hidden = tuple(kwargs.pop("hidden"))
    kwargs["network_factory"] = functools.partial(masked_ppo_networks, mask_size=env.num_action_events,
                                                  idle=env.idle, policy_hidden_layer_sizes=hidden,
                                                  value_hidden_layer_sizes=hidden)
    brax_ppo_train()(environment=wrapped, eval_env=eval_env, wrap_env_fn=wrap_env_fn, progress_fn=progress_fn,
                     **kwargs)
    seconds = time.perf_counter() - t0
    total = tally.read()
    trained = rows[-1]["env_steps"]
    return {"rows": rows, "seconds": seconds, "counted_env_steps": int(total["env_steps"]),
            "ppo_env_steps": int(trained), "every_step_counted": int(total["env_steps"]) == int(trained),
            "violations": int(round(total["violations"])),
            "physical_failures": int(round(total.get("failed", 0.0)))}


def first_reaching(rows: list[dict[str, Any]], key: str, level: float) -> int | None:
    """The env-steps of the first evaluation whose ``key`` is at least ``level`` (None: never)."""
    return next((r["env_steps"] for r in rows if r[key] >= level), None)


def ppo_config(task: str, quick: bool, budget: int | None, seed: int) -> dict[str, Any]:
    if task == "des_small_factory":
        steps = budget or (200_000 if quick else 2_000_000)
        return dict(num_timesteps=steps, episode_length=1000 if not quick else 200, num_envs=256, batch_size=256,
                    num_minibatches=8, unroll_length=20, num_updates_per_batch=4, learning_rate=3e-4,
                    entropy_cost=1e-2, discounting=0.97, reward_scaling=1.0, normalize_observations=False,
                    num_evals=3 if quick else 11, num_eval_envs=128, seed=seed, max_grad_norm=1.0, hidden=(64, 64))
    steps = budget or (40_960 if quick else 3_000_000)
    return dict(num_timesteps=steps, episode_length=400 if not quick else 100, num_envs=512 if not quick else 64,
                batch_size=512 if not quick else 64, num_minibatches=8, unroll_length=20, num_updates_per_batch=4,
                learning_rate=3e-4, entropy_cost=1e-2, discounting=0.99, reward_scaling=1.0,
                normalize_observations=True, num_evals=11 if not quick else 2, num_eval_envs=128 if not quick else 16,
                seed=seed, max_grad_norm=1.0, hidden=(128, 128))


# -- wrapper overhead ----------------------------------------------------------------------------------------------
def overhead(env, tables, n_envs: int, steps: int, repeats: int) -> dict[str, Any]:
    """env-steps/s of ``steps`` random-score steps of ``n_envs`` environments, bare vs wrapped (same program
    shape, interleaved repeats, best of ``repeats``)."""
    from jaxsim.shield import SupervisorWrapper

    arms = {"unwrapped": env, "shielded": SupervisorWrapper(env, tables, shielded=True),
            "unshielded": SupervisorWrapper(env, tables, shielded=False, violation_penalty=1.0)}

    def program(e):
        def one(key):
            s = e.reset(key)

            def body(s, k):
                s = e.step(s, jax.random.normal(k, (e.action_size,)))
                return s, s.reward

            s, r = jax.lax.scan(body, s, jax.random.split(key, steps))
            return jnp.sum(r)

        return jax.jit(jax.vmap(one))

    progs = {k: program(e) for k, e in arms.items()}
    keys = jax.random.split(jax.random.PRNGKey(1), n_envs)
    compile_s = {}
    for k, f in progs.items():
        t = time.perf_counter()
        jax.block_until_ready(f(keys))
        compile_s[k] = time.perf_counter() - t
    best = {k: 0.0 for k in progs}
    for r in range(repeats):
        for k, f in progs.items():
            t = time.perf_counter()
            jax.block_until_ready(f(jax.random.split(jax.random.PRNGKey(2 + r), n_envs)))
            best[k] = max(best[k], n_envs * steps / (time.perf_counter() - t))
    return {"n_envs": n_envs, "steps": steps, "repeats": repeats,
            "env_steps_per_second": {k: round(v, 1) for k, v in best.items()},
            "overhead_shielded": round(1.0 - best["shielded"] / best["unwrapped"], 4),
            "overhead_unshielded": round(1.0 - best["unshielded"] / best["unwrapped"], 4),
            "first_call_seconds": {k: round(v, 1) for k, v in compile_s.items()},
            "load_average": [round(x, 2) for x in os.getloadavg()]}


# -- the scripted reference --------------------------------------------------------------------------------------
def scripted_success(n_envs: int, steps: int, seed: int) -> dict[str, Any]:
    from jaxsim import make, rollout
    from jaxsim.manipulation.brax_env import Outcome
    from jaxsim.shield import SupervisorWrapper

    env = make("fingers")
    t = time.perf_counter()
    carry, _ = rollout.run(SupervisorWrapper(env, env.tables), env.policy(epsilon=0.0),
                           jax.random.split(jax.random.PRNGKey(seed), n_envs), steps, chunk=min(n_envs, 256))
    m = Outcome.of(carry.totals)
    return {"success_rate": float(np.mean(m.reached)), "violations": int(m.violations.sum()),
            "n_envs": n_envs, "steps": steps, "epsilon": 0.0, "seconds": round(time.perf_counter() - t, 1)}


def random_policy(n_envs: int, steps: int, seed: int) -> dict[str, Any]:
    """Physical failures of the fingers under a policy that fires a uniformly random allowed command at every
    step (ε = 1, rate 1), shielded and unshielded: what the shield alone keeps physical, whatever the learner
    does (the same seeds both ways)."""
    from jaxsim import make, rollout
    from jaxsim.manipulation.brax_env import Outcome
    from jaxsim.shield import SupervisorWrapper

    env = make("fingers")
    policy = env.policy(epsilon=1.0, rate=1.0)
    keys = jax.random.split(jax.random.PRNGKey(seed), n_envs)
    out: dict[str, Any] = {"n_envs": n_envs, "steps": steps, "epsilon": 1.0, "rate": 1.0}
    for arm, shielded in (("shielded", True), ("unshielded", False)):
        carry, _ = rollout.run(SupervisorWrapper(env, env.tables, shielded=shielded), policy, keys, steps,
                               chunk=min(n_envs, 256))
        m = Outcome.of(carry.totals)
        out[arm] = {"violations": int(m.violations.sum()), "envs_failed": int(m.failed.sum()),
                    "physical_failures": {k: int(v.sum()) for k, v in m.failures.items()},
                    "reached": float(np.mean(m.reached))}
    return out


# -- main ----------------------------------------------------------------------------------------------------------
def run_task(task: str, args, log) -> dict[str, Any]:
    cfg = ppo_config(task, args.quick, args.des_steps if task == "des_small_factory" else args.fingers_steps,
                     args.seed)
    out: dict[str, Any] = {"ppo": {k: v for k, v in cfg.items()}, "violation_penalty": args.penalty,
                           "policy": "categorical masked by the allowed set (jaxsim.learn.masked)",
                           "progress_events": list(PROGRESS[task])}
    if task == "des_small_factory":
        from jaxsim.des.env import optimal_return

        env, sup = factory_env()
        tables = env.tables
        opt = optimal_return(env, cfg["episode_length"])
        out.update(optimum=opt.value, optimum_method=(
            "backward induction (exact finite-horizon dynamic programming over every allowed action, with the "
            "uncontrollable draws' probabilities) on the closed loop's reachable graph from q0; horizon = "
            "episode_length"), optimum_throughput_per_step=opt.gain, closed_loop_states=opt.states,
            closed_loop_outcomes=opt.transitions, controlled_states=int(sup.controlled_states),
            weights=FACTORY_WEIGHTS, idle_weight=FACTORY_IDLE, reward={"b2": 1.0})

        def success(m):
            return 1.0 - float(m.get("eval/episode_violated", 0.0))
        out["success_rate_meaning"] = "fraction of evaluation episodes without a specification violation"
    else:
        env, tables = fingers_env()
        log("  scripted reference ...")
        out["scripted"] = scripted_success(args.scripted_envs if not args.quick else 32, cfg["episode_length"],
                                           args.seed)
        out["optimum"] = None
        out["scripted_success_rate"] = out["scripted"]["success_rate"]
        log("  random allowed commands ...")
        out["random_policy"] = random_policy(args.scripted_envs if not args.quick else 32, cfg["episode_length"],
                                             args.seed)
        log(f"    {out['random_policy']}")

        def success(m):
            return float(m.get("eval/episode_reoriented", 0.0))
        out["success_rate_meaning"] = "fraction of evaluation episodes that reached the goal (reoriented)"
    log(f"  overhead ({task}) ...")
    n, steps = (256, 1000) if task == "des_small_factory" else (128, 200)
    out["wrapper_overhead"] = overhead(env, tables, n if not args.quick else 32, steps if not args.quick else 50,
                                       args.repeats)
    log(f"    {out['wrapper_overhead']}")
    for arm in args.arms:
        log(f"  PPO {task} {arm} ...")
        res = train_arm(env, tables, arm, args.penalty, cfg, success, PROGRESS[task], log)
        out[arm] = res.pop("rows")
        out[f"{arm}_totals"] = res
        if out.get("optimum"):
            res["env_steps_to_95_percent_of_optimum"] = first_reaching(out[arm], "return", 0.95 * out["optimum"])
        else:
            res["env_steps_to_80_percent_success"] = first_reaching(out[arm], "success_rate", 0.8)
            res["env_steps_to_scripted_success"] = first_reaching(out[arm], "success_rate",
                                                                  out["scripted_success_rate"])
    if out.get("optimum") and "shielded" in out:
        best = max(r["return"] for r in out["shielded"])
        out["shielded_best_fraction_of_optimum"] = best / out["optimum"]
        out["shielded_final_fraction_of_optimum"] = out["shielded"][-1]["return"] / out["optimum"]
    if task == "fingers" and "shielded" in out:
        out["budget_1e7"] = budget(out["shielded"])
    return out


def budget(rows: list[dict[str, Any]], target: float = 1e7) -> dict[str, Any]:
    """Wall time that ``target`` env-steps would take at this run's pace: env-steps over wall seconds between
    the first and the last evaluation after training started (training and its evaluations, compilation
    excluded: the first epoch compiles), and at PPO's own training throughput (median over the epochs after
    the first)."""
    trained = [r for r in rows if r["env_steps"] > 0]
    out: dict[str, Any] = {"target_env_steps": target}
    if len(trained) >= 2:
        steps = trained[-1]["env_steps"] - trained[0]["env_steps"]
        wall = trained[-1]["wall_seconds"] - trained[0]["wall_seconds"]
        out["env_steps_per_wall_second"] = steps / wall
        out["hours_at_wall_pace"] = target / (steps / wall) / 3600
    sps = [r["env_steps_per_second"] for r in trained[1:] if r["env_steps_per_second"]]
    if sps:
        out["training_env_steps_per_second_median"] = float(np.median(sps))
        out["hours_at_training_throughput"] = target / float(np.median(sps)) / 3600
    out["method"] = budget.__doc__.split("\n\n")[0].replace("\n    ", " ")
    return out


def plot(result: dict[str, Any], path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tasks = list(result["tasks"])
    fig, axes = plt.subplots(2, len(tasks), figsize=(5.5 * len(tasks), 6.5), squeeze=False)
    for j, task in enumerate(tasks):
        t = result["tasks"][task]
        for arm, color in (("shielded", "tab:blue"), ("shaped", "tab:green"), ("unshielded", "tab:red")):
            if arm not in t:
                continue
            rows = t[arm]
            x = [r["env_steps"] for r in rows]
            axes[0, j].plot(x, [r["return"] for r in rows], "o-", color=color, label=arm)
            axes[1, j].plot(x, [r["violations"] for r in rows], "o-", color=color, label=arm)
        if t.get("optimum"):
            axes[0, j].axhline(t["optimum"], color="k", ls="--", lw=1, label="optimum (exact)")
            axes[0, j].axhline(0.95 * t["optimum"], color="k", ls=":", lw=1, label="95% of optimum")
        axes[0, j].set_title(task)
        axes[0, j].set_ylabel("eval episode return")
        axes[1, j].set_ylabel("violations during training (cumulative)")
        axes[1, j].set_xlabel("env-steps")
        axes[0, j].legend(fontsize=8)
        axes[1, j].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="short runs of both tasks")
    ap.add_argument("--json", metavar="OUT", help="write the results here")
    ap.add_argument("--plot", metavar="OUT", help="learning-curve plot (png or svg)")
    ap.add_argument("--tasks", nargs="+", default=["des_small_factory", "fingers"],
                    choices=["des_small_factory", "fingers"])
    ap.add_argument("--arms", nargs="+", default=list(ARMS), choices=ARMS)
    ap.add_argument("--des-steps", type=int, default=None, help="env-step budget of the DES task")
    ap.add_argument("--fingers-steps", type=int, default=None, help="env-step budget of the fingers task")
    ap.add_argument("--penalty", type=float, default=1.0, help="reward charged per violation (unshielded arm)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeats", type=int, default=5, help="overhead measurement repeats (best of)")
    ap.add_argument("--scripted-envs", type=int, default=256)
    ap.add_argument("--update", action="store_true",
                    help="keep the other tasks already in the --json file (each task records its own machine)")
    args = ap.parse_args(argv)
    log = functools.partial(print, file=sys.stderr, flush=True)
    result: dict[str, Any] = {"machine": machine(), "command": " ".join(["python"] + sys.argv), "quick": args.quick,
                              "tasks": {}}
    if args.update and args.json and os.path.exists(args.json):
        with open(args.json) as fh:
            result["tasks"] = json.load(fh).get("tasks", {})
    for task in args.tasks:
        log(f"task {task}")
        started = machine()
        out = run_task(task, args, log)
        started["load_average_at_end"] = [round(x, 2) for x in os.getloadavg()]
        out["machine"] = started
        out["command"] = result["command"]
        result["tasks"][task] = out
        result["machine"]["load_average_at_end"] = [round(x, 2) for x in os.getloadavg()]
        if args.json:                      # after every task, atomically: an interrupted run keeps what it measured
            from symsup.io.atomic import write_text_atomic
            write_text_atomic(args.json, json.dumps(result, indent=2) + "\n")
        if args.plot:
            plot(result, args.plot)
    if not args.json:
        print(json.dumps(result, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

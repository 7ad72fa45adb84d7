"""Sensor selection for the fingers, checked in the physics: which detectors may the supervisor go without?

    python benchmarks/sensors.py --agents 3 --envs 256 --steps 400 --out benchmarks/results/sensors.json

1. **Selection.** The fingers' DES model (``jaxsim.manipulation.scenario.fingers_problem``, the scene's: the
   seed's specifications and LIFT_HOLD), K* = supC under full observation, and as sensor candidates every
   uncontrollable event (the physics detectors: contact made/broken, relocated, misaligned, workspace per finger;
   force closure and its loss, unstable contact (slip), reoriented). A set D of candidates may go unobserved iff
   K* is observable with D unobservable (:func:`symsup.observation.checks.observability_counterexample`, one
   twin-plant search per set); then the observer-based supervisor that sees only the rest achieves K* exactly.
   One maximal D (so a minimal sensor set) is found greedily: D ← D ∪ {c} for each candidate c in order where
   D ∪ {c} is still feasible (|candidates| tests; maximal because feasibility is down-closed). The exhaustive
   search :func:`symsup.observation.sensors.select_sensors` (every minimal set, cheapest first) needs at least
   |candidates| tests per feasible set it extends; it runs with ``--select-tests`` > 0, capped there (its
   ``exhaustive`` flag says whether it finished).
2. **Physics.** Rollouts of the fingers scene (``--envs`` × ``--steps``, the scripted policy with exploration
   ``--epsilon``, the same seeds for every arm, one compiled program: every supervisor is compiled by
   :func:`jaxsim.des.observed.compile_observed` as the observer component y, padded to one size) under:
   ``full``: K* with every event observed; ``chosen``: K* on observations only, D hidden from y (the plant and
   specification components still see every detection, so violations are counted against the full
   specification); ``chosen_relative``: ``supervise(problem, D, "relative")``; ``bad_naive``: D plus one
   candidate the selection says is needed (the first one the greedy pass rejected), hidden, K* on observations
   only; ``bad_relative``: ``supervise(problem, D ∪ {c}, "relative")`` for it (when nonempty); ``unsupervised``.
   The policy has no closed-loop guide in any arm (the product of the component sizes with y does not fit the
   guide's int32 codes), so its step 2 (follow the supervisor's shortest paths) never applies. Per arm: task
   reached, completed, violations (total and per specification), envs violating, physical failures, model
   mismatches, blocked, and the environments whose observer ended in LOST (an observation its belief excluded).
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)


def candidates_of(problem) -> list[str]:
    """The detector events: every uncontrollable event of the model."""
    return [e.name for e in problem.events if not e.controllable]


def greedy_selection(problem, candidates: list[str], progress) -> dict:
    """One maximal droppable set D (module docstring, 1) and the test of each candidate."""
    from symsup.explicit import synthesize
    from symsup.model.problem import Problem
    from symsup.observation.checks import observability_counterexample

    star = synthesize(problem)
    closed = Problem(problem.plants, [star.to_automaton()])
    dropped: list[str] = []
    tests = []
    t0 = time.perf_counter()
    for c in candidates:
        t = time.perf_counter()
        cex = observability_counterexample(closed, dropped + [c])
        ok = cex is None
        tests.append({"candidate": c, "dropped_with": list(dropped), "feasible": ok, "seconds": time.perf_counter() - t,
                      "counterexample": None if ok else cex.as_json()})
        progress(f"  {c}: {'may be dropped' if ok else 'needed'} ({tests[-1]['seconds']:.1f} s)")
        if ok:
            dropped.append(c)
    return {"supervisor_states": int(star.controlled_states), "dropped": dropped,
            "sensors": [c for c in candidates if c not in dropped], "tests": tests,
            "seconds": time.perf_counter() - t0}


def physics(problem, agents: int, arms_spec: dict, envs: int, steps: int, epsilon: float, seed: int, chunk: int,
            progress) -> dict:
    """The rollouts of module docstring, 2: ``arms_spec`` maps an arm's name to its ObservedSupervisor."""
    import jax
    import numpy as np

    from jaxsim import rollout
    from jaxsim.des.observed import LOST, observed_tables
    from jaxsim.manipulation.brax_env import Outcome
    from jaxsim.manipulation.model import Params
    from jaxsim.manipulation.scenario import Fingers
    from jaxsim.shield import SupervisorWrapper

    t0 = time.perf_counter()
    size = max(s.observer.num_classes for s in arms_spec.values()) + 1
    built = {name: observed_tables(s, "dense", size=size) for name, s in arms_spec.items()}
    first = next(iter(arms_spec))
    comps0 = built[first][0]
    env = Fingers(problem, comps0, jax.tree_util.tree_map(np.asarray, built[first][1]),
                  arms_spec[first].summary(), params=Params(agents=agents))
    policy = env.policy(epsilon=epsilon, guide_max_states=0)
    rec: dict = {"envs": envs, "steps": steps, "epsilon": epsilon, "seed": seed, "observer_size": size,
                 "setup_seconds": time.perf_counter() - t0, "arms": {}}
    keys = jax.random.split(jax.random.PRNGKey(seed), envs)
    t0 = time.perf_counter()
    wrapped0 = SupervisorWrapper(env, built[first][1])
    program = rollout.compiled(envs, steps, chunk=min(chunk, envs))
    exe = program.lower(wrapped0, policy, rollout.start(wrapped0, policy, keys), jax.numpy.int32(0)).compile()
    rec["compile_seconds"] = time.perf_counter() - t0
    progress(f"  compiled in {rec['compile_seconds']:.0f} s (observer padded to {size} states)")
    runs = [(name, built[name][1], True) for name in arms_spec] + [("unsupervised", built[first][1], False)]
    for name, tables, shielded in runs:
        wrapped = SupervisorWrapper(env, tables, shielded=shielded)
        t0 = time.perf_counter()
        end, _ = exe(wrapped, policy, rollout.start(wrapped, policy, keys), jax.numpy.int32(0))
        m = Outcome.of(jax.block_until_ready(end.totals))
        y = np.asarray(end.state.info["des"].q)[:, -1]
        lost = comps0.locations[-1].index(LOST) if name == "unsupervised" else \
            arms_spec[name].observer.num_classes
        sup = arms_spec.get(name)
        rec["arms"][name] = {
            **({"observation": sup.observation, "unobservable": list(sup.unobservable_events),
                "controlled_states": int(sup.recognizer.num_states), "observer_classes": sup.observer.num_classes}
               if sup is not None else {}),
            "reached": float(m.reached.mean()), "completed": float((m.steps >= 0).mean()),
            "violations": int(m.violations.sum()), "envs_violating": int((m.violations > 0).sum()),
            "spec_violations": {k: int(v.sum()) for k, v in m.spec_violations.items()},
            "envs_failed": int(m.failed.sum()), "physical_failures": {k: int(v.sum()) for k, v in m.failures.items()},
            "mismatches": int(m.mismatches.sum()), "detections": int(m.detections.sum()),
            "blocked": int(m.blocked.sum()), "envs_lost": None if sup is None else int((y == lost).sum()),
            "seconds": time.perf_counter() - t0}
        a = rec["arms"][name]
        progress(f"  {name}: reached {a['reached']:.1%}, {a['violations']} violations in {a['envs_violating']} envs, "
                 f"{a['envs_failed']} envs failed, lost {a['envs_lost']}")
    return rec


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--agents", type=int, default=3, help="fingers (the demo's 4: ~2 min per observability test)")
    ap.add_argument("--envs", type=int, default=256)
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--epsilon", type=float, default=0.3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--chunk", type=int, default=256)
    ap.add_argument("--select-tests", type=int, default=0,
                    help="also run select_sensors, capped at this many observability tests (0: not)")
    ap.add_argument("--relative-time-limit", type=float, default=120.0,
                    help="seconds for each supervise(..., 'relative') (over it: recorded, the arm left out)")
    ap.add_argument("--selection-from", default=None,
                    help="a results file of this script: take its greedy selection instead of repeating it")
    ap.add_argument("--bad", nargs="*", default=None,
                    help="needed sensors to drop, one bad choice each (default: the first the greedy pass kept)")
    ap.add_argument("--no-physics", action="store_true")
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)
    import jaxsim._quiet  # noqa: F401
    from runner import machine_info
    from jaxsim.des.observed import full_observation_supervisor, naive_supervisor
    from jaxsim.manipulation.scenario import fingers_problem
    from symsup.io.atomic import write_text_atomic
    from symsup.observation import supervise

    def progress(msg: str) -> None:
        print(msg, flush=True)

    out: dict = {"command": " ".join(["python", os.path.relpath(sys.argv[0], os.path.dirname(HERE)), *sys.argv[1:]]),
                 "agents": args.agents,
                 "machine": machine_info(("jax", "jaxlib", "mujoco", "mujoco-mjx", "brax", "numpy", "scipy", "dd"))}

    def save() -> None:
        if args.out:
            write_text_atomic(args.out, json.dumps(out, indent=2) + "\n")

    problem = fingers_problem(args.agents)
    cands = candidates_of(problem)
    if args.selection_from:
        with open(args.selection_from) as fh:
            sel = json.load(fh)["greedy"]
        sel["from"] = args.selection_from
    else:
        progress(f"{args.agents} fingers: {len(cands)} sensor candidates; greedy selection")
        sel = greedy_selection(problem, cands, progress)
    out["candidates"] = cands
    out["greedy"] = sel
    save()
    progress(f"minimal sensor set: {sel['sensors']} (dropped {sel['dropped']}) in {sel['seconds']:.0f} s")
    if args.select_tests > 0:
        from symsup.observation.sensors import select_sensors

        t0 = time.perf_counter()
        report = select_sensors(problem, cands, max_tests=args.select_tests)
        out["select_sensors"] = {**report.as_json(), "max_tests": args.select_tests,
                                 "seconds": time.perf_counter() - t0}
        save()
        progress(f"select_sensors: {len(report.choices)} sets, exhaustive {report.exhaustive}")
    if args.no_physics:
        return
    dropped = sel["dropped"]
    needed = [t["candidate"] for t in sel["tests"] if not t["feasible"]]
    t0 = time.perf_counter()
    full = full_observation_supervisor(problem)
    progress(f"K* as an observed supervisor in {time.perf_counter() - t0:.0f} s")
    arms = {"full": full, "chosen": naive_supervisor(problem, dropped, full)}
    from symsup.errors import BudgetExceeded

    def relative(hidden: list[str]):
        progress(f"supervise(problem, {len(hidden)} hidden, 'relative')")
        t = time.perf_counter()
        try:
            sup = supervise(problem, hidden, "relative", time_limit=args.relative_time_limit)
        except BudgetExceeded as exc:
            return None, {"status": "over the time limit", "time_limit": args.relative_time_limit,
                          "seconds": time.perf_counter() - t, "message": str(exc)}
        return sup, {"status": "ok", **sup.summary()}

    rel, summary = relative(dropped)
    out["supervisors"] = {"chosen_relative": summary}
    if rel is not None and not rel.empty:
        arms["chosen_relative"] = rel
    out["bad_choices"] = []
    for sensor in (needed[:1] if args.bad is None else args.bad):
        if sensor not in needed:
            raise SystemExit(f"--bad {sensor}: not a sensor the selection keeps ({', '.join(needed)})")
        bad = dropped + [sensor]
        out["bad_choices"].append({"dropped": bad, "needed_sensor_dropped": sensor})
        arms[f"bad_naive:{sensor}"] = naive_supervisor(problem, bad, full)
        bad_rel, out["supervisors"][f"bad_relative:{sensor}"] = relative(bad)
        if bad_rel is not None and not bad_rel.empty:
            arms[f"bad_relative:{sensor}"] = bad_rel
    out["supervisors_seconds"] = time.perf_counter() - t0
    save()
    progress(f"supervisors in {out['supervisors_seconds']:.0f} s: " +
             ", ".join(f"{k} {s.recognizer.num_states} states / {s.observer.num_classes} classes"
                       for k, s in arms.items()))
    out["physics"] = physics(problem, args.agents, arms, args.envs, args.steps, args.epsilon, args.seed, args.chunk,
                             progress)
    save()


if __name__ == "__main__":
    main()

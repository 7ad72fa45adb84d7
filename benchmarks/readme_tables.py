"""Regenerate the README's and the docs' result tables from the results files (never hand-copied).

    .venv/bin/python benchmarks/readme_tables.py [--check]

The README and the pages of ``docs/`` mark each generated block with ``<!-- generated: NAME -->`` …
``<!-- /generated -->``; this script replaces the inside of each block from ``benchmarks/results/``:

* ``scoreboard``: per scalable family, from ``synthesis.json``: the largest size libFAUDES finished within the
  cap, with libFAUDES, the symbolic and the explicit engine there, and the largest size the symbolic engine
  finished within the cap;
* ``symbolic-vs-explicit``: the slowest symbolic/explicit ratio over the rows above 10^4 states of G ‖ E;
* ``orders``: one line from ``orders.json`` (one hard model under every static order);
* ``scale``: ``scale.md`` (the largest models, ``benchmarks/scale.py``);
* ``mutants``: ``mutants.md`` (the mutation score of the core, ``scripts/mutants.sh``);
* ``cif-models``: ``cif_models.json`` (default settings) beside ``cif_models_escet.json`` (ESCET's order chain,
  no forward reachability), one row per model that ran;
* ``reduction``: ``reduction.json`` (symsup.reduce against TCT's supreduce and libFAUDES' SupReduce) and, where
  present, ``reduction_guards.json`` (guard BDD sizes before/after), by ``benchmarks/reduction.py``'s renderers;
* ``fixture-demo``: ``fixture_demo.json`` (``benchmarks/demo.py --scenario fixture``), as ``demo``;
* ``fixture``: ``fixture.json`` (``benchmarks/fixture.py``: supC's size per number of clamps, rollouts per C);
* ``part_feeder``, ``transport`` (and ``NAME-demo``): ``NAME.json`` and ``NAME_sizes.json`` (``benchmarks/NAME.py``)
  as ``fixture`` (:data:`SCENARIO_BLOCKS`), ``NAME_demo.json`` as ``demo``;
* ``scenarios``: one row per scenario, supervised against unsupervised (:data:`SCENARIO_ROWS`: the fingers'
  ``demo.json``, the others' ``NAME.json``);
* ``lut``, ``planners``: ``lut.json`` (``benchmarks/lut.py``: Ψ lookups per table form), ``planners.json``
  (``benchmarks/planners.py``: the nonprehensile planners);
* ``shielded-rl``: ``shielded_rl.json`` (``benchmarks/shielded_rl.py``: PPO shielded and unshielded per task, the
  last evaluation, the optimum, every training step's violations, the wrapper overhead).

``--check`` exits 1 if a document is not up to date (nothing is written; the stale ones named on stderr).
"""
from __future__ import annotations

import argparse
import json
import pathlib
import re
import sys

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent
RESULTS = HERE / "results"
README = ROOT / "README.md"
sys.path.insert(0, str(HERE))

from runner import machine_line  # noqa: E402
from synthesis import _cell, _count  # noqa: E402  (benchmarks/synthesis.py: one number format for all tables)


def scoreboard(data: dict) -> str:
    rows = [r for r in data["rows"] if r["family"] != "escet" and r["variant"] == "default"]
    by: dict[str, dict[str, dict[str, dict]]] = {}
    for r in rows:
        by.setdefault(r["family"], {}).setdefault(json.dumps(r["params"]), {})[r["tool"]] = r
    cap = data["settings"]["cap"]
    lines = [f"From `benchmarks/results/synthesis.json` (`{data['settings']['command']}`, {data['finished_at']}; "
             f"{machine_line(data['machine'])}). Cap {cap:g} s per tool and size.", "",
             "| family | largest size libFAUDES finishes | G ‖ E | libFAUDES s | symbolic s | explicit s | "
             "libFAUDES / symbolic | largest symbolic size | G ‖ E | symbolic s |",
             "|---|---|---:|---:|---:|---:|---:|---|---:|---:|"]
    for fam, sizes in by.items():
        ok = lambda t, tool: t.get(tool) is not None and t[tool]["status"] == "ok"  # noqa: E731
        fau = [(p, t) for p, t in sizes.items() if ok(t, "libfaudes")]
        sym = [(p, t) for p, t in sizes.items() if ok(t, "symbolic")]
        cells = [fam]
        if fau:
            p, t = fau[-1]
            ratio = (t["libfaudes"]["seconds"] / t["symbolic"]["seconds"]) if ok(t, "symbolic") else None
            cells += [",".join(map(str, json.loads(p))), _count(t["libfaudes"].get("product_states")),
                      _cell(t["libfaudes"]), _cell(t.get("symbolic")), _cell(t.get("explicit")),
                      f"**{ratio:.0f}×**" if ratio and ratio >= 10 else (f"{ratio:.2f}×" if ratio else "–")]
        else:
            cells += ["–"] * 6
        if sym:
            p, t = sym[-1]
            product = next((t[x].get("product_states") for x in t if t[x].get("product_states")), None)
            cells += [",".join(map(str, json.loads(p))), _count(product), _cell(t["symbolic"])]
        else:
            cells += ["–"] * 3
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def symbolic_vs_explicit(data: dict) -> str:
    worst = None
    for fam_rows in _pairs(data):
        sym, exp = fam_rows
        if (sym.get("product_states") or exp.get("product_states") or 0) <= 10 ** 4:
            continue
        ratio = sym["seconds"] / exp["seconds"]
        if worst is None or ratio > worst[0]:
            worst = (ratio, sym, exp)
    if worst is None:
        return "No row above 10^4 states where both engines finished."
    ratio, sym, exp = worst
    product = sym.get("product_states") or exp.get("product_states")
    return (f"Symbolic against explicit on every row above 10^4 states of G ‖ E where both finished: the "
            f"slowest symbolic/explicit ratio is {ratio:.2f} ({sym['family']} {sym['params']}, "
            f"{_count(product)} states: symbolic {_cell(sym)} s, explicit {_cell(exp)} s).")


def _pairs(data: dict):
    by: dict[tuple, dict] = {}
    for r in data["rows"]:
        if r["variant"] == "default" and r["status"] == "ok" and r["tool"] in ("symbolic", "explicit"):
            by.setdefault((r["family"], json.dumps(r["params"])), {})[r["tool"]] = r
    for t in by.values():
        if len(t) == 2:
            yield t["symbolic"], t["explicit"]


def cif_models(default: dict, escet: dict | None) -> str:
    s = default["settings"]
    lines = [f"From `benchmarks/results/cif_models.json` (`{s['command']}`) and, right columns, "
             + (f"`cif_models_escet.json` (`{escet['settings']['command']}`)" if escet else "–")
             + f"; {machine_line(s['machine']) if isinstance(s['machine'], dict) else s['machine']}. "
             "Seconds include loading. *default*: order `force`, forward reachability (reachable controlled "
             "states); *ESCET-like*: order `escet`, no forward reachability (every state of the supC fixpoint, "
             "ESCET's default count).", "",
             "| model | default: controlled states | s | ESCET-like: states | s |", "|---|---:|---:|---:|---:|"]
    other = {r["model"]: r for r in (escet or {"models": []})["models"]}

    def cell(r: dict | None) -> tuple[str, str]:
        if r is None:
            return "–", "–"
        if r["status"] == "ok":
            return _count(r["controlled_states"]), f"{r['seconds']:.2f}"
        if r["status"].startswith("limit"):
            return "time limit", f"> {s['time_limit']:g}"
        return r["status"][:40], "–"
    for r in default["models"]:
        if not (r["status"] == "ok" or r["status"].startswith(("limit", "killed"))):
            continue  # parts of models and import cycles: listed in cif_models.md
        a, b = cell(r), cell(other.get(r["model"]))
        lines.append(f"| {r['model']} | {a[0]} | {a[1]} | {b[0]} | {b[1]} |")
    return "\n".join(lines)


def orders(data: dict) -> str:
    ok = [r for r in data["rows"] if r["status"] == "ok"]
    if not ok:
        return "No order finished."
    nodes = [r["peak_nodes"] for r in ok]
    fires = [r["firings"] for r in ok]
    secs = [r["seconds"] for r in ok]
    return (f"{data['case']}, {ok[0]['controlled_states']:,} controlled states, under each of {len(ok)} static "
            f"orders (`benchmarks/results/orders.md`): {min(nodes):,}–{max(nodes):,} peak BDD nodes, "
            f"{min(fires):,}–{max(fires):,} cluster firings, {min(secs):.1f}–{max(secs):.1f} s")


def demo(data: dict, bench: dict | None, source: str = "demo.json",
         reached: str = "orientation reached (lifted, turned, held at rest)",
         done: str = "done (reached, released, marked)") -> str:
    """The demo's table (the warm run of ``benchmarks/demo.py``), its wall times cold and warm, the baseline's
    figures of the same run and, if measured, the rollout benchmark (``benchmarks/rollout.py``); ``source``: the
    results file, ``reached`` and ``done``: the scenario's words for its task rows."""
    runs = data["runs"]
    w = runs["warm"]["summary"]
    pct = lambda x: f"{100 * x:.1f}%"  # noqa: E731
    command = data.get("command") or ("python benchmarks/demo.py" + (
        f" --baseline {runs['baseline']['commit']}" if "baseline" in runs else ""))
    lines = [f"From `benchmarks/results/{source}` (`{command}`; {machine_line(data['machine'])}); the table is the "
             f"warm run of `{runs['warm']['command'].split(' --json')[0]}` ({w['n_envs']:,} environments × "
             f"{w['steps']} steps, the same seeds and policy both ways):", "",
             "| | supervised | unsupervised |", "|---|---:|---:|",
             f"| specification violations | **{w['supervised_violations']:,}** | {w['unsupervised_violations']:,} "
             f"(in {w['unsupervised_envs_violating']:,} envs) |",
             f"| {reached} | **{pct(w['success_rate'])}** | "
             f"{pct(w['unsupervised_success_rate'])} |",
             f"| envs with a physical failure | **{w['envs_failed']:,}** | {w['unsupervised_envs_failed']:,} "
             f"({w['unsupervised_envs_failed'] / w['n_envs']:.1%}) |",
             *(f"| … {kind.replace('_', ' ')} | {w['physical_failures'][kind]:,} | "
               f"{w['unsupervised_physical_failures'][kind]:,} |" for kind in w['physical_failures']),
             f"| {done} | {pct(w['completed_rate'])} | "
             f"{pct(w['unsupervised_completed_rate'])} |",
             f"| model mismatches (of detections) | {w['model_mismatches']:,} of {w['detections']:,} "
             f"({w['mismatch_rate']:.3%}) | {w['unsupervised_model_mismatches']:,} of "
             f"{w['unsupervised_detections']:,} ({w['unsupervised_mismatch_rate']:.3%}) |",
             f"| env-steps/s ({w['devices']} XLA devices) | {w['env_steps_per_second']:,.0f} | "
             f"{w['unsupervised_env_steps_per_second']:,.0f} |", ""]
    times = [f"{name} cache {runs[name]['wall_seconds']:.0f} s "
             f"(compile {runs[name]['summary']['compile_seconds']:.0f} s)"
             for name in ("cold", "warm") if runs.get(name, {}).get("summary")]
    text = "Wall time of the whole command: " + ", ".join(times) + "."
    b = runs.get("baseline", {}).get("summary")
    if b:
        text += (f" Before this work (`{runs['baseline']['commit']}`, `symsup demo` in the same run): "
                 f"{runs['baseline']['wall_seconds']:.0f} s, orientation reached {pct(b['success_rate'])} "
                 f"supervised against {pct(b['unsupervised_success_rate'])} unsupervised, "
                 f"{b['model_mismatches']:,} model mismatches, {b['env_steps_per_second']:,.0f} env-steps/s.")
    lines.append(text)
    window = w["failure_window"]
    lines += ["", f"Per specification, unsupervised (supervised: {w['supervised_violations']:,} violations): the "
              f"environments that violated it "
              f"and those of them in which a physical failure followed within {window} steps "
              f"({window * 0.005:.1f} s; a failure counts for every specification violated before it, so the rows "
              f"overlap):", "",
              "| specification | envs violating | … then a physical failure |", "|---|---:|---:|"]
    for name, row in w["per_spec"].items():
        after = ("– (not violated)" if row["unsupervised_envs_violating"] == 0 else
                 f"{row['unsupervised_envs_failed_within_k']:,}" if row["physical_consequence"] else "0: none measured")
        lines.append(f"| {name} | {row['unsupervised_envs_violating']:,} | {after} |")
    if bench:
        lines += ["", f"`benchmarks/results/rollout.json` ({bench['envs']:,} environments × {bench['steps']} steps, "
                  f"{bench['devices']} XLA devices; {machine_line(bench['machine'])}): "
                  f"{bench['supervised_env_steps_per_second']:,.0f} supervised and "
                  f"{bench['unsupervised_env_steps_per_second']:,.0f} unsupervised env-steps/s (overhead "
                  f"{bench['supervision_overhead']:.1%}), "
                  f"{bench['settings'][0]['runs']['supervised']['violations']} violations and "
                  f"{bench['settings'][0]['runs']['supervised']['envs_failed']} environments with a physical "
                  f"failure in {bench['settings'][0]['runs']['supervised']['env_steps']:,} supervised env-steps."]
    return "\n".join(lines)


def shielded_rl(data: dict) -> str:
    """One row per task and arm: the last evaluation of PPO training (``benchmarks/shielded_rl.py``), with when
    the target was first reached (95% of the optimum, or 80% success and the scripted policy's success)."""
    lines = ["| task | arm | env-steps | eval return | of optimum | success | violations in training | "
             "physical failures in training | PPO env-steps/s |", "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    notes = []
    for key, label in (("des_small_factory", "Small Factory (DES)"), ("fingers", "fingers"),
                       ("manipulation", "fingers")):
        task = data["tasks"].get(key)
        if not task:
            continue
        opt = task.get("optimum")
        scripted = task.get("scripted_success_rate", task.get("reference_success_rate"))
        for arm in ("shielded", "shaped", "unshielded"):
            rows = task.get(arm)
            if not rows:
                continue
            last = rows[-1]
            frac = "–"
            if opt:
                frac = f"{last['return'] / opt:.1%}"
                first = next((r["env_steps"] for r in rows if r["return"] >= 0.95 * opt), None)
                frac += f" (95% by {first:,})" if first is not None else " (95% not reached)"
            success = f"{last['success_rate']:.0%}"
            if scripted is not None:
                first = next((r["env_steps"] for r in rows if r["success_rate"] >= 0.8), None)
                success += f" (80% by {first:,})" if first is not None else " (80% not reached)"
            bold = (lambda x: f"**{x:,}**") if arm != "unshielded" else (lambda x: f"{x:,}")  # noqa: E731
            failures = last.get("physical_failures")
            lines.append(f"| {label} | {arm} | {last['env_steps']:,} | {last['return']:.2f} | {frac} | {success} | "
                         f"{bold(last['violations'])} | {'–' if failures is None else f'{failures:,}'} | "
                         f"{last['env_steps_per_second']:,.0f} |")
        if scripted is not None:
            notes.append(f"{label}: the scripted policy's success {scripted:.0%} (supervised, ε = 0, same horizon)")
        rnd = task.get("random_policy")
        if rnd:
            kinds = lambda arm: ", ".join(f"{k} {v}" for k, v in rnd[arm]["physical_failures"].items())  # noqa
            notes.append(f"{label}: a uniformly random allowed command at every step ({rnd['n_envs']} envs × "
                         f"{rnd['steps']} steps) fails physically in {rnd['shielded']['envs_failed']} envs shielded "
                         f"({kinds('shielded')}; {rnd['shielded']['violations']} violations) and "
                         f"{rnd['unshielded']['envs_failed']} unshielded ({kinds('unshielded')}; "
                         f"{rnd['unshielded']['violations']:,} violations)")
        o = task.get("wrapper_overhead")
        if o:
            notes.append(f"{label}: wrapper overhead {o['overhead_shielded']:+.1%} shielded, "
                         f"{o['overhead_unshielded']:+.1%} unshielded against the bare env ({o['n_envs']} envs, "
                         "same run)")
        if opt:
            notes.append(f"{label}: optimum {opt:.2f} per {task['ppo']['episode_length']}-step episode, exact "
                         f"(dynamic programming over the closed loop's {task['closed_loop_states']} states)")
        b = task.get("budget_1e7")
        if b and "hours_at_wall_pace" in b:
            notes.append(f"{label}: 10^7 env-steps would take about {b['hours_at_wall_pace']:.1f} h at this run's pace")
        m = task.get("machine")
        if m:
            versions = ", ".join(f"{k} {v}" for k, v in m["versions"].items() if k in ("jax", "brax", "numpy"))
            notes.append(f"{label} measured at {m['commit'][:7]} on {m['cpu']}, {m['cores']} cores shared with other "
                         f"jobs, load average {m['load_average_at_start']} at the start ({versions})")
    return "\n".join(lines) + "\n\n" + "; ".join(notes) + "."


def fingers_agents(data: dict) -> str:
    """One row per number of fingers N: supervised and unsupervised outcomes (``benchmarks/fingers_agents.py``)."""
    lines = [f"From `benchmarks/results/fingers_agents.json` (`python benchmarks/fingers_agents.py`; "
             f"{machine_line(data['machine'])}): per N, {data['envs']:,} environments × {data['steps']} steps, "
             f"ε = {data['epsilon']}, the same seeds both ways:", "",
             "| N | supC states | reached sup. (unsup.) | violations sup. (unsup. envs) | envs failed sup. | "
             "envs failed unsup. | mismatches / detections sup. |", "|---:|---:|---:|---:|---:|---:|---:|"]
    for r in data["runs"]:
        s, u = r["supervised"], r["unsupervised"]
        lines.append(f"| {r['agents']} | {r['controlled_states']:,} | {100 * s['reached']:.1f}% "
                     f"({100 * u['reached']:.1f}%) | **{s['violations']}** ({u['envs_violating']}) | "
                     f"**{s['envs_failed']}** | {u['envs_failed']} ({u['envs_failed'] / data['envs']:.0%}) | "
                     f"{s['mismatches']} / {s['detections']:,} |")
    return "\n".join(lines)


def scenario(data: dict, sizes: dict | None, name: str, size_key: str, size_label: str, task: str,
             extra: tuple[str, str, str] | None = None) -> str:
    """A scenario's supervisor sizes for growing size (``sizes``: ``NAME_sizes.json``, else ``data``'s own) and its
    rollouts per size (``data``: ``NAME.json``, ``benchmarks/NAME.py``); ``task``: the task column's heading;
    ``extra``: one more rollout column (heading, the arm's key, its format)."""
    src, file = (sizes, f"{name}_sizes.json") if sizes is not None else (data, f"{name}.json")
    lines = [f"From `benchmarks/results/{file}` (`{src['command']}`; {machine_line(src['machine'])}); "
             f"cap {src['cap']:g} s per engine and size:", "",
             f"| {size_label} | components | events | supC states | symbolic s | explicit s |",
             "|---:|---:|---:|---:|---:|---:|"]
    for r in src["sizes"]:
        sym, exp = r["symbolic"], r.get("explicit")
        cell = lambda m: "—" if m is None else (f"{m['seconds']:.2f}" if m["status"] == "ok"  # noqa: E731
                                                else f"> {src['cap']:g}")
        states = f"{sym['controlled_states']:,}" if sym["status"] == "ok" else "—"
        lines.append(f"| {r[size_key]} | {r['components']} | {r['events']} | {states} | {cell(sym)} | "
                     f"{cell(exp)} |")
    if data["rollouts"]:
        r0 = data["rollouts"][0]
        kinds = tuple(r0["supervised"]["physical_failures"])
        head = "" if sizes is None else (f"From `benchmarks/results/{name}.json` (`{data['command']}`; "
                                         f"{machine_line(data['machine'])}). ")
        lines += ["", f"{head}Rollouts, per {size_label.split()[-1]}: {r0['envs']:,} environments × "
                      f"{r0['steps']} steps, ε = {data['epsilon']}, the same seeds both ways (supervised, "
                      "unsupervised in parentheses):", "",
                  f"| {size_label.split()[-1]} | {task} | violations | envs failed | failures "
                  f"({' / '.join(k.replace('_', ' ') for k in kinds)}) | "
                  + (f"{extra[0]} | " if extra else "") + "mismatches / detections | supervised env-steps/s |",
                  "|---:|---:|---:|---:|---:|---:|---:|" + ("---:|" if extra else "")]
        for r in data["rollouts"]:
            s, u = r["supervised"], r["unsupervised"]
            fail = lambda m: " / ".join(str(m["physical_failures"][k]) for k in kinds)  # noqa: E731
            more = f"{s[extra[1]]:{extra[2]}} ({u[extra[1]]:{extra[2]}}) | " if extra else ""
            lines.append(f"| {r[size_key]} | {100 * s['reached']:.1f}% ({100 * u['reached']:.1f}%) | "
                         f"**{s['violations']}** ({u['violations']:,}) | **{s['envs_failed']}** "
                         f"({u['envs_failed']:,}) | {fail(s)} ({fail(u)}) | {more}{s['mismatches']} / "
                         f"{s['detections']:,} | {s['env_steps_per_second']:,.0f} |")
    return "\n".join(lines)


def fixture(data: dict, sizes: dict | None = None) -> str:
    """The fixture's :func:`scenario` block (per number of clamps C, with the largest deviation from the datum)."""
    return scenario(data, sizes, "fixture", "clamps", "clamps C", "job held", ("largest deviation mm",
                                                                               "max_deviation_mm", ".2f"))


SCENARIO_BLOCKS = {"part_feeder": ("fences", "fences N", "parts oriented"),
                   "transport": ("robots", "robots N", "object at the goal")}
"""The other scenarios' :func:`scenario` blocks: name → (size key, size heading, task heading)."""


SCENARIO_ROWS = (("fingers", "demo.json", "N = {agents} fingers", "orientation reached"),
                 ("fixture", "fixture.json", "C = {clamps} clamps", "job held"),
                 ("part_feeder", "part_feeder.json", "N = {fences} fences", "parts oriented"),
                 ("transport", "transport.json", "N = {robots} robots", "object at the goal"))
"""The README's scenario summary: name, results file, size and task of each row."""


def scenarios(results: dict[str, dict]) -> str:
    """One row per scenario with results (``results``: file name → record): the supervised run against the
    unsupervised one (same seeds and policy) — task success, violations, environments with a physical failure,
    supervised env-steps/s; from the demo's warm run (``demo.json``) or the scenario benchmark's first rollout."""
    lines = ["| scenario | size | envs × steps | task success | violations | envs with a physical failure | "
             "supervised env-steps/s | from |", "|---|---|---:|---:|---:|---:|---:|---|"]
    for name, file, size, task in SCENARIO_ROWS:
        if file not in results:
            continue
        data = results[file]
        if "runs" in data:
            s = data["runs"]["warm"]["summary"]
            n = s["n_envs"]
            row = (size.format(**s), f"{n:,} × {s['steps']}", s["success_rate"], s["unsupervised_success_rate"],
                   s["supervised_violations"], s["unsupervised_violations"], s["envs_failed"],
                   s["unsupervised_envs_failed"], s["env_steps_per_second"])
        else:
            r = data["rollouts"][0]
            sup, uns = r["supervised"], r["unsupervised"]
            n = r["envs"]
            row = (size.format(**r), f"{n:,} × {r['steps']}", sup["reached"], uns["reached"], sup["violations"],
                   uns["violations"], sup["envs_failed"], uns["envs_failed"], sup["env_steps_per_second"])
        label, shape, ok, ok_u, v, v_u, f, f_u, speed = row
        lines.append(f"| {name} | {label} | {shape} | {task}: **{100 * ok:.1f}%** ({100 * ok_u:.1f}%) | **{v:,}** "
                     f"({v_u:,}) | **{f:,}** ({f_u:,} = {f_u / n:.0%}) | {speed:,.0f} | `{file}` |")
    lines += ["", "Where each row was measured: " + "; ".join(
        f"`benchmarks/results/{file}` ({machine_line(results[file]['machine'])})"
        for _, file, _, _ in SCENARIO_ROWS if file in results) + "."]
    return "\n".join(lines)


def lut(data: dict) -> str:
    """Ψ lookups and evaluations per second by table form (``lut.json``, ``benchmarks/lut.py``)."""
    lines = [f"From `benchmarks/results/lut.json` (`{data['command']}`; {machine_line(data['machine'])}): "
             f"{data['envs']:,} vmapped environments on {data['device']}; a lookup is one Ψ(σ, x) value, an "
             "evaluation one whole Ψ vector, a closed-loop step one plant ∧ Ψ step:", "",
             "| model | engine | table | care set | controlled states | bytes | lookups/s | Ψ vectors/s | "
             "closed-loop steps/s |", "|---|---|---|---|---:|---:|---:|---:|---:|"]
    for r in data["cases"]:
        shape = (f"dense ({r['components_read']} of {r['components']} components read)" if r["form"] == "dense"
                 else f"nodes ({r['nodes']} nodes, depth {r['depth']})")
        lines.append(f"| {r['model']} | {r['engine']} | {shape} | {r['care']} | {_count(r['controlled_states'])} | "
                     f"{r['table_bytes']:,} | {r['lookups_per_s']:.2e} | {r['evals_per_s']:.2e} | "
                     f"{r['closed_loop_steps_per_s']:.2e} |")
    return "\n".join(lines)


def planners(data: dict) -> str:
    """The nonprehensile planners' timings (``planners.json``, ``benchmarks/planners.py``)."""
    p, q = data["3r_planner"], data["3r_planner_unbatched"]
    exact, fd = data["one_joint_jax-exact"], data["one_joint_finite-difference"]
    return (f"From `benchmarks/results/planners.json` (`{data['command']}`; {machine_line(data['machine'])}): "
            f"3R best-first planner {p['plan_time_s']:.1f} s ({p['ms_per_expansion']:.2f} ms per expansion, "
            f"{p['expanded']:,} expansions, {p['segments']} segments; one node per step: {q['plan_time_s']:.1f} s), "
            f"time scaling {p['time_scaling_wall_s_incl_compile']:.1f} s with compilation (worst torque "
            f"{p['time_scaling_max_torque_ratio']:.3f} × the limit); one-joint optimiser with exact JAX gradients "
            f"{exact['nit']} iterations / {exact['nfev']} evaluations / {exact['time_s']:.2f} s, with finite "
            f"differences {fd['nit']} iterations / {fd['nfev']} evaluations / {fd['time_s']:.2f} s.")


def observation(data: dict) -> str:
    """Partial-observation synthesis against libFAUDES and TCT (``observation.json``, ``benchmarks/observation.py``)."""
    cap = data["cap"]
    lines = [f"From `benchmarks/results/observation.json` (`{data['command']}`; {machine_line(data['machine'])}). "
             f"Cap {cap:g} s per tool and size; `—`: over the cap:", "",
             "| family | observation | size | hidden events | ours s | peer | peer s | peer / ours | "
             "supervisor states (ours, peer) | same languages |", "|---|---|---:|---:|---:|---|---:|---:|---:|---|"]

    def sec(x):
        return "—" if x is None else f"{x:.3f}"
    for r in data["rows"]:
        if r["ours_seconds"] is None and r["peer_seconds"] is None:
            continue
        ratio = f"{r['peer_seconds'] / r['ours_seconds']:.2f}×" if r["ours_seconds"] and r["peer_seconds"] else "—"
        states = f"{r['ours_states'] if r['ours_states'] is not None else '—'}, " \
                 f"{r['peer_states'] if r['peer_states'] is not None else '—'}"
        same = {True: "yes", False: "**no**", None: "—"}[r["equal"]]
        lines.append(f"| {r['family']} | {r['observation']} | {r['size']} | {r['hidden']} | {sec(r['ours_seconds'])} "
                     f"| {r['peer']} | {sec(r['peer_seconds'])} | {ratio} | {states} | {same} |")
    return "\n".join(lines)


def sensors(data: dict) -> str:
    """The fingers' sensor selection and its physical check (``sensors.json``, ``benchmarks/sensors.py``)."""
    g, ph = data["greedy"], data["physics"]
    lines = [f"From `benchmarks/results/sensors.json` (`{data['command']}`; {machine_line(data['machine'])}). "
             f"{data['agents']} fingers, {len(data['candidates'])} sensor candidates; a minimal sensor set "
             f"(greedy, {len(g['tests'])} observability tests): {', '.join(f'`{x}`' for x in g['sensors'])}; "
             f"hidden from the supervisor: {len(g['dropped'])}. Rollouts: {ph['envs']} envs × {ph['steps']} "
             "steps, the same seeds per arm:", "",
             "| arm | supervisor states | observer states | task reached | violations | envs violating | "
             "envs with a physical failure |", "|---|---:|---:|---:|---:|---:|---:|"]
    for name, a in ph["arms"].items():
        lines.append(f"| {name} | {a.get('controlled_states', '—')} | {a.get('observer_classes', '—')} | "
                     f"{a['reached']:.1%} | {a['violations']:,} | {a['envs_violating']} | {a['envs_failed']} |")
    return "\n".join(lines)


def blocks() -> dict[str, str]:
    out = {}
    if (RESULTS / "orders.json").exists():
        out["orders"] = orders(json.loads((RESULTS / "orders.json").read_text()))
    synth = RESULTS / "synthesis.json"
    if synth.exists():
        data = json.loads(synth.read_text())
        out["scoreboard"] = scoreboard(data)
        out["symbolic-vs-explicit"] = symbolic_vs_explicit(data)
    if (RESULTS / "scale.md").exists():
        out["scale"] = (RESULTS / "scale.md").read_text().strip()
    if (RESULTS / "mutants.md").exists():
        out["mutants"] = (RESULTS / "mutants.md").read_text().strip()
    if (RESULTS / "cif_models.json").exists():
        escet = RESULTS / "cif_models_escet.json"
        out["cif-models"] = cif_models(json.loads((RESULTS / "cif_models.json").read_text()),
                                       json.loads(escet.read_text()) if escet.exists() else None)
    if (RESULTS / "reduction.json").exists():
        extra = {k: json.loads((RESULTS / f"reduction_{k}.json").read_text())
                 for k in ("tables", "guards") if (RESULTS / f"reduction_{k}.json").exists()}
        out["reduction"] = reduction_block(json.loads((RESULTS / "reduction.json").read_text()),
                                           extra.get("guards"), extra.get("tables"))
    if (RESULTS / "demo.json").exists():
        bench = RESULTS / "rollout.json"
        out["demo"] = demo(json.loads((RESULTS / "demo.json").read_text()),
                           json.loads(bench.read_text()) if bench.exists() else None)
    fixture_demo = RESULTS / "fixture_demo.json"
    if fixture_demo.exists() and "runs" in json.loads(fixture_demo.read_text()):
        out["fixture-demo"] = demo(json.loads(fixture_demo.read_text()), None, "fixture_demo.json",
                                   "job held in tolerance to its end", "done (held, every agent retracted)")
    if (RESULTS / "fingers_agents.json").exists():
        out["fingers-agents"] = fingers_agents(json.loads((RESULTS / "fingers_agents.json").read_text()))
    if (RESULTS / "fixture.json").exists():
        data = json.loads((RESULTS / "fixture.json").read_text())
        sizes = RESULTS / "fixture_sizes.json"
        out["fixture"] = fixture(data, json.loads(sizes.read_text()) if sizes.exists() else None)
    for name, (key, label, task) in SCENARIO_BLOCKS.items():
        if (RESULTS / f"{name}.json").exists():
            sizes = RESULTS / f"{name}_sizes.json"
            out[name] = scenario(json.loads((RESULTS / f"{name}.json").read_text()),
                                 json.loads(sizes.read_text()) if sizes.exists() else None, name, key, label, task)
        demo_file = RESULTS / f"{name}_demo.json"
        if demo_file.exists() and "runs" in json.loads(demo_file.read_text()):
            out[f"{name}-demo"] = demo(json.loads(demo_file.read_text()), None, demo_file.name, task,
                                       "done (task reached, DES marked)")
    found = {file: json.loads((RESULTS / file).read_text()) for _, file, _, _ in SCENARIO_ROWS
             if (RESULTS / file).exists()}
    if found:
        out["scenarios"] = scenarios(found)
    for name, render in (("lut", lut), ("planners", planners)):
        if (RESULTS / f"{name}.json").exists() and "machine" in json.loads((RESULTS / f"{name}.json").read_text()):
            out[name] = render(json.loads((RESULTS / f"{name}.json").read_text()))
    for name, render_block in (("observation", observation), ("sensors", sensors)):
        if (RESULTS / f"{name}.json").exists():
            out[name] = render_block(json.loads((RESULTS / f"{name}.json").read_text()))
    if (RESULTS / "shielded_rl.json").exists():
        out["shielded-rl"] = shielded_rl(json.loads((RESULTS / "shielded_rl.json").read_text()))
    return out


def reduction_block(data: dict, guards: dict | None, tables: dict | None = None) -> str:
    """The reduction table and, where measured, the lookup-table bytes and the guard table (benchmarks/reduction.py
    renders each)."""
    import reduction
    parts = [reduction.table(data)] + ([reduction.tables_table(tables)] if tables is not None else []) + \
        ([reduction.guards_table(guards)] if guards is not None else [])
    return "\n\n".join(parts)


def render(text: str, generated: dict[str, str]) -> str:
    def replace(m: re.Match) -> str:
        name = m.group(1)
        if name not in generated:
            return m.group(0)
        return f"<!-- generated: {name} -->\n{generated[name]}\n<!-- /generated -->"
    return re.sub(r"<!-- generated: ([\w-]+) -->\n.*?<!-- /generated -->", replace, text, flags=re.S)


def documents() -> list[pathlib.Path]:
    """The files with generated blocks: the README and the pages of ``docs/``."""
    return [README, *sorted((ROOT / "docs").glob("*.md"))]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true")
    args = ap.parse_args()
    generated, stale = blocks(), []
    for path in documents():
        old = path.read_text()
        new = render(old, generated)
        if new != old:
            stale.append(path)
            if not args.check:
                path.write_text(new)
    if args.check and stale:
        print("out of date: " + ", ".join(str(p.relative_to(ROOT)) for p in stale), file=sys.stderr)
    return 1 if args.check and stale else 0


if __name__ == "__main__":
    sys.exit(main())

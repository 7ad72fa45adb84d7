"""The synthesis benchmark suite: the explicit engine, the symbolic engine (default settings and the best
setting found per family), libFAUDES (``faudes.SupCon``) and TCT (``pitct.supcon``) on scalable families and on
the ESCET CIF benchmark models, all in one run on one machine.

    python benchmarks/synthesis.py [--quick] [--json OUT] [--plot OUT.png] [--md OUT.md] [--cap S]
                                   [--mem-cap MB] [--cif-cap S] [--budget S] [--families a,b] [--tools a,b]

Every (tool, family, size) is one child process (:mod:`benchmarks.runner`) under a wall-clock cap and an
address-space cap; a tool that does not finish a size is not run on the larger sizes of that family.  Seconds
are measured inside the child from the :class:`~symsup.model.problem.Problem` to the supervisor's state count,
so they include each tool's conversion of the problem to its own form (BDD encoding, ``faudes.System``, TCT
``.DES`` files) but not the interpreter start or imports (``wall_seconds`` has those).

The symbolic "best" variant: per family, every static variable order × exploration strategy (and dynamic
reordering) is tried at the largest size where the default setting took at most ``--cap``/20 s; the fastest is
then run on that size and the larger ones.  Every pair of tools that finished a size must agree on the
controlled (and reachable plant) state counts; a disagreement is printed loudly and the exit status is 1.

Writes JSON, markdown and PNG (default ``benchmarks/results/synthesis.{json,md,png}``; with ``--quick`` the
default is not to overwrite them but ``synthesis_quick.*`` there).
"""
from __future__ import annotations

import argparse
import json
import math
import pathlib
import sys
import tempfile
import time
from typing import Any

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path[:0] = [str(HERE), str(ROOT)]

import runner  # noqa: E402  (benchmarks/runner.py)

RESULTS = HERE / "results"
MODELS = ROOT.parent / "shared" / "models" / "cif" / "benchmarks"
TOOLS = ("explicit", "symbolic", "libfaudes", "tct")
DEFAULT_SETTING = {"order": "force", "strategy": "saturation", "reorder": False}
CIF_EXPLICIT_LIMIT = 200_000  # the explicit engine runs on a CIF model only up to this many controlled states


# -- families ---------------------------------------------------------------------------------------------------

def _families() -> dict[str, dict[str, Any]]:
    """name -> make(params) -> Problem, the full ladder of params, the quick ladder."""
    def sf(n: int, k: int):
        from symsup.examples.textbook import small_factory_chain
        return small_factory_chain(n, k)

    def tl(n: int):
        from symsup.examples.textbook import transfer_line_chain
        return transfer_line_chain(n)

    def dp(n: int):
        from symsup.examples.textbook import dining_philosophers
        return dining_philosophers(n)

    def cm(f: int, a: int):
        from symsup.examples.towers import cat_mouse_tower
        return cat_mouse_tower(f, a)

    def mp(n: int):
        from symsup.examples.manipulation import manipulation_problem
        return manipulation_problem(n)

    def fn(lines: int, length: int):
        from symsup.examples.large import factory_network
        return factory_network(lines, length)

    return {
        "small-factory": {"make": sf, "params": ["N", "K"],
                          "full": [(2, 3), (3, 3), (4, 3), (5, 3), (6, 3), (8, 3), (12, 3), (16, 3), (20, 3),
                                   (24, 3), (32, 3), (48, 3), (64, 3)],
                          "quick": [(2, 3), (3, 3)]},
        "transfer-line": {"make": tl, "params": ["N"],
                          "full": [(1,), (2,), (3,), (4,), (6,), (8,), (12,), (16,), (24,), (32,), (48,), (64,)],
                          "quick": [(1,), (2,)]},
        "dining-philosophers": {"make": dp, "params": ["N"],
                                "full": [(4,), (6,), (8,), (10,), (12,), (16,), (24,), (32,), (48,), (64,), (96,),
                                         (128,)],
                                "quick": [(4,), (5,)]},
        "cat-mouse-tower": {"make": cm, "params": ["floors", "animals"],
                            "full": [(1, 1), (2, 1), (1, 2), (4, 1), (2, 2), (8, 1), (3, 2), (4, 2), (2, 3), (5, 2),
                                     (3, 3), (6, 2), (4, 3)],
                            "quick": [(1, 1), (2, 1)]},
        "manipulation": {"make": mp, "params": ["agents"],
                         "full": [(3,), (4,), (5,), (6,), (8,), (12,), (16,), (25,), (32,), (48,)],
                         "quick": [(3,), (4,)]},
        "factory-network": {"make": fn, "params": ["lines", "length"], "default": False,
                            "full": [(1, 6), (1, 10), (2, 10), (4, 10), (10, 25), (20, 25), (40, 63)],
                            "quick": [(1, 4)]},
    }


def _variants(quick: bool) -> list[dict[str, Any]]:
    """Candidate settings of the symbolic engine for the "best" variant (the default excluded)."""
    from symsup.symbolic import ORDERS, STRATEGIES
    out = [{"order": o, "strategy": s, "reorder": False} for o in ORDERS for s in STRATEGIES]
    out.append({"order": "force", "strategy": "saturation", "reorder": True})
    out = [v for v in out if v != DEFAULT_SETTING]
    return out[:2] if quick else out


def setting_name(s: dict[str, Any]) -> str:
    return f"{s['order']}/{s['strategy']}" + ("+reorder" if s.get("reorder") else "")


# -- the CIF models ---------------------------------------------------------------------------------------------

def cif_models(quick: bool) -> list[str]:
    """Standalone ESCET models: files no other file imports, plus one file (System.cif if there is one) of each
    import cycle whose files are only imported from inside the cycle."""
    if not MODELS.is_dir():
        return []
    import cif_models as cm  # benchmarks/cif_models.py: its import graph helpers
    graph = {p.resolve(): q for p, q in cm.imports().items()}
    files = sorted(graph)
    imported_by: dict[pathlib.Path, set[pathlib.Path]] = {p: set() for p in files}
    for p, targets in graph.items():
        for t in targets:
            if t in imported_by and t != p:
                imported_by[t].add(p)
    groups: dict[frozenset, list[pathlib.Path]] = {}
    for p in files:
        groups.setdefault(cm.closure(p, graph), []).append(p)
    chosen = []
    for members in groups.values():
        inside = set(members)
        roots = [p for p in members if not (imported_by[p] - inside)]
        if len(members) == 1:
            if not imported_by[members[0]]:
                chosen.append(members[0])
        elif len(roots) == len(members):  # an import cycle that nothing outside imports
            chosen.append(next((p for p in members if p.name == "System.cif"), members[0]))
    names = sorted(str(p.relative_to(MODELS.resolve())) for p in chosen)
    if quick:
        names = [n for n in names if n.startswith(("dining_philosophers/", "swarm/swarm_aggregation"))]
    return names


# -- child side -------------------------------------------------------------------------------------------------

def _solve(tool: str, problem, setting: dict[str, Any] | None) -> dict[str, Any]:
    """supC of ``problem`` with ``tool``, timed from the Problem to the state count."""
    from symsup import synthesize
    if tool == "symbolic":
        s = setting or DEFAULT_SETTING
        t = time.perf_counter()
        sup = synthesize(problem, order=s["order"], strategy=s["strategy"], reorder=s["reorder"])
        seconds = time.perf_counter() - t
        return {"controlled_states": int(sup.controlled_states), "seconds": seconds,
                "peak_nodes": sup.stats["peak_nodes"], "product_states": sup.stats.get("product_states")}
    if tool == "explicit":
        t = time.perf_counter()
        sup = synthesize(problem, method="explicit")
        seconds = time.perf_counter() - t
        return {"controlled_states": int(sup.controlled_states), "seconds": seconds,
                "product_states": int(sup.stats["product_states"])}
    if tool == "libfaudes":
        import faudes
        from symsup.io.faudes_bridge import supcon_inputs, to_faudes
        faudes.Verbosity(0) if hasattr(faudes, "Verbosity") else None
        t = time.perf_counter()
        plants, specs = [to_faudes(a) for a in problem.plants], [to_faudes(a) for a in problem.specs]
        t1 = time.perf_counter()
        g, e = supcon_inputs(plants, specs)
        r = faudes.System()
        faudes.SupCon(g, e, r)
        t2 = time.perf_counter()
        return {"controlled_states": int(r.Size()), "plant_states": int(g.Size()), "seconds": t2 - t,
                "core_seconds": t2 - t1}
    if tool == "tct":
        from symsup.io.tct_bridge import supcon
        with tempfile.TemporaryDirectory(prefix="symsup-tct-") as d:
            t = time.perf_counter()
            res = supcon(problem, d + "/tct")
            seconds = time.perf_counter() - t
        return {"controlled_states": int(res["controlled_states"]), "plant_states": int(res["plant_states"]),
                "seconds": seconds, "core_seconds": res["core_seconds"]}
    raise ValueError(tool)


def _child(tool: str, family: str, params: Any, setting: dict[str, Any] | None, extras: bool) -> None:
    if tool == "symbolic":
        import dd.cudd  # noqa: F401 — the engine imports it lazily; imports are not timed, for every tool
    if family == "escet":
        return _child_cif(tool, params, setting)
    from symsup.examples.textbook import small_factory
    warm = _solve(tool, small_factory(1), setting)["seconds"]  # one warm-up run, the same for every tool
    problem = _families()[family]["make"](*params)
    base = {"events": len(problem.events), "components": len(problem.components), "warmup_seconds": warm}
    runner.emit({"status": "ok", **base, **_solve(tool, problem, setting)})
    if extras and tool == "symbolic":  # reachable plant states, after the measurement (a cap keeps it)
        from symsup.synthesis import plant_states
        runner.emit({"plant_states": plant_states(problem)})


def _child_cif(tool: str, model: str, setting: dict[str, Any] | None) -> None:
    from symsup import synthesize
    from symsup.cif import load
    from symsup.errors import InputError
    import symsup.symbolic  # noqa: F401 — imports before the clock
    import symsup.explicit  # noqa: F401
    try:
        m = load(MODELS / model)
    except InputError as exc:
        runner.emit({"status": "unsupported", "error": str(exc)[:200]})
        return
    t = time.perf_counter()
    if tool == "symbolic":
        s = setting or DEFAULT_SETTING
        sup = synthesize(m, order=s["order"], strategy=s["strategy"], reorder=s["reorder"])
        runner.emit({"status": "ok", "controlled_states": int(sup.controlled_states),
                     "seconds": time.perf_counter() - t, "peak_nodes": sup.stats["peak_nodes"],
                     "bdd_vars": sup.stats.get("bdd_vars")})
    else:
        sup = synthesize(m, method="explicit", max_states=4 * CIF_EXPLICIT_LIMIT)
        runner.emit({"status": "ok", "controlled_states": int(sup.controlled_states),
                     "seconds": time.perf_counter() - t, "product_states": sup.stats.get("product_states")})


# -- parent side ------------------------------------------------------------------------------------------------

class Suite:
    def __init__(self, args: argparse.Namespace) -> None:
        self.args = args
        self.rows: list[dict[str, Any]] = []
        self.calibration: list[dict[str, Any]] = []
        self.not_run: list[str] = []
        self.start = time.perf_counter()

    def over_budget(self) -> bool:
        return self.args.budget is not None and time.perf_counter() - self.start > self.args.budget

    def run(self, tool: str, family: str, params: Any, setting: dict[str, Any] | None = None,
            variant: str = "default", cap: float | None = None, extras: bool = False,
            record: bool = True) -> dict[str, Any]:
        cap = cap or self.args.cap
        argv = [__file__, "--child", json.dumps({"tool": tool, "family": family, "params": params,
                                                  "setting": setting, "extras": extras})]
        m = runner.measure(argv, cap, self.args.mem_cap)
        row = {"family": family, "params": params, "tool": tool, "variant": variant,
               "setting": setting_name(setting or DEFAULT_SETTING) if tool == "symbolic" else None,
               "plant_states": m.get("plant_states"), "controlled_states": m.get("controlled_states"),
               "seconds": None if m.get("seconds") is None else round(m["seconds"], 4),
               "peak_rss_mb": m.get("peak_rss_mb"), "peak_nodes": m.get("peak_nodes"), "status": m["status"],
               "cap_seconds": cap}
        for k in ("product_states", "core_seconds", "warmup_seconds", "events", "components", "error", "bdd_vars",
                  "wall_seconds"):
            if m.get(k) is not None:
                row[k] = round(m[k], 4) if isinstance(m[k], float) else m[k]
        if record:
            self.rows.append(row)
        print(f"  {family} {params} {tool}{'' if variant == 'default' else ' ' + variant}: {row['status']} "
              f"{row['seconds'] if row['seconds'] is not None else ''}s "
              f"{'' if row['controlled_states'] is None else row['controlled_states']}"
              f"{'  ' + row['error'] if row.get('error') else ''}", file=sys.stderr, flush=True)
        return row

    # a scalable family -------------------------------------------------------------------------------------
    def family(self, name: str, tools: list[str]) -> None:
        spec = _families()[name]
        ladder_params = [list(p) for p in spec["quick" if self.args.quick else "full"]]
        ladder = runner.Ladder()
        done_default: dict[int, dict[str, Any]] = {}
        for i, params in enumerate(ladder_params):
            if all(not ladder.runs(t) for t in tools):
                break
            for tool in tools:
                if not ladder.runs(tool):
                    continue
                if self.over_budget():
                    self.not_run.append(f"{name} {params} {tool}: total budget spent")
                    ladder.record(tool, "not-run", params)
                    continue
                row = self.run(tool, name, params, extras=(tool == "symbolic"))
                ladder.record(tool, row["status"], params)
                if tool == "symbolic" and row["status"] == "ok":
                    done_default[i] = row
        if "symbolic" in tools and not self.args.no_best and done_default:
            self.best(name, ladder_params, done_default)

    def best(self, name: str, ladder_params: list[list], done_default: dict[int, dict[str, Any]]) -> None:
        limit = max(0.5, self.args.cap / 20)
        fast = [i for i, r in done_default.items() if r["seconds"] <= limit]
        at = max(fast) if fast else min(done_default)
        base = done_default[at]
        cap = min(self.args.cap, 2 * base["seconds"] + 5)
        trials = [{"setting": setting_name(DEFAULT_SETTING), "seconds": base["seconds"], "status": "ok"}]
        best, best_s = DEFAULT_SETTING, base["seconds"]
        for s in _variants(self.args.quick):
            if self.over_budget():
                break
            r = self.run("symbolic", name, ladder_params[at], s, variant="calibration", cap=cap, record=False)
            trials.append({"setting": setting_name(s), "seconds": r["seconds"], "status": r["status"],
                           "cap_seconds": cap})
            if r["status"] == "ok" and r["controlled_states"] != base["controlled_states"]:
                self.rows.append({**r, "variant": "calibration"})  # let the agreement check see it
            if r["status"] == "ok" and r["seconds"] < 0.9 * best_s:  # a 10 % margin against noise
                best, best_s = s, r["seconds"]
        self.calibration.append({"family": name, "params": ladder_params[at], "trials": trials,
                                 "best": setting_name(best)})
        if best == DEFAULT_SETTING:  # the default rows are the best ones
            return
        ladder = runner.Ladder()
        for params in ladder_params[at:]:
            if not ladder.runs("best"):
                break
            if self.over_budget():
                self.not_run.append(f"{name} {params} symbolic best: total budget spent")
                break
            row = self.run("symbolic", name, params, best, variant="best")
            ladder.record("best", row["status"], params)

    # the ESCET models ---------------------------------------------------------------------------------------
    def escet(self, tools: list[str]) -> None:
        cap = self.args.cif_cap
        for model in cif_models(self.args.quick):
            if self.over_budget():
                self.not_run.append(f"escet {model}: total budget spent")
                continue
            sym = self.run("symbolic", "escet", model, cap=cap) if "symbolic" in tools else None
            if sym is not None and sym["status"] == "unsupported":
                continue
            if "explicit" in tools and sym is not None and sym["status"] == "ok" \
                    and sym["controlled_states"] <= CIF_EXPLICIT_LIMIT:
                self.run("explicit", "escet", model, cap=cap)
            for tool in ("libfaudes", "tct"):
                if tool in tools:
                    self.rows.append({"family": "escet", "params": model, "tool": tool, "variant": "default",
                                      "setting": None, "plant_states": None, "controlled_states": None,
                                      "seconds": None, "peak_rss_mb": None, "peak_nodes": None,
                                      "status": "unsupported",
                                      "error": "an EFA with data variables: no conversion to plain automata"})


# -- checks, table, plot ----------------------------------------------------------------------------------------

def _key(row: dict[str, Any]) -> tuple[str, str]:
    return row["family"], json.dumps(row["params"])


def check_and_fill(rows: list[dict[str, Any]]) -> list[str]:
    """Agreement of every finished tool per (family, params) on controlled and plant states; fills
    ``plant_states`` into the rows of tools that did not compute it; adds ``ratio_to_libfaudes``."""
    problems = []
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault(_key(r), []).append(r)
    for (family, params), rs in groups.items():
        ok = [r for r in rs if r["status"] == "ok"]
        for field in ("controlled_states", "plant_states", "product_states"):
            seen = {}
            for r in ok:
                if r.get(field) is not None:
                    seen.setdefault(r[field], []).append(f"{r['tool']}[{r.get('setting') or r['variant']}]")
            if len(seen) > 1:
                problems.append(f"DISAGREEMENT on {field} for {family} {params}: " +
                                "; ".join(f"{v}: {', '.join(t)}" for v, t in seen.items()))
            elif seen and field != "controlled_states":
                value = next(iter(seen))
                for r in rs:
                    if r.get(field) is None:
                        r[field] = value
        ref = next((r for r in ok if r["tool"] == "libfaudes"), None)
        for r in rs:
            r["ratio_to_libfaudes"] = round(r["seconds"] / ref["seconds"], 3) \
                if ref and r["status"] == "ok" and ref["seconds"] else None
    return problems


def _count(x: Any) -> str:
    if x is None:
        return "–"
    if isinstance(x, float):
        return f"{x:.3g}"
    return sci(x) if x >= 10 ** 6 else str(x)


def sci(n: int) -> str:
    """``d.dde+N`` of an exact integer of any size (float formatting overflows past 1.8e308)."""
    if n < 10 ** 300:
        return f"{n:.2e}"
    digits = str(n)
    head = round(int(digits[:4]) / 10) / 100  # three significant digits
    exp = len(digits) - 1
    if head >= 10:
        head, exp = head / 10, exp + 1
    return f"{head:.2f}e+{exp}"


def _axis(n: int) -> float:
    """A count as a float for a log axis; counts beyond 10^250 are drawn at 10^250 (near the end of the float
    range a log axis cannot place them)."""
    return float(n) if n < 10 ** 250 else 1e250


def _cell(r: dict[str, Any] | None) -> str:
    if r is None:
        return "–"
    if r["status"] == "ok":
        s = r["seconds"]
        return f"{s:.3f}" if s < 10 else f"{s:.1f}"
    if r["status"] == "timeout":
        return f">{r.get('cap_seconds', 0):.3g} (cap)"
    return r["status"]


def markdown(data: dict[str, Any]) -> str:
    m = data["machine"]
    s = data["settings"]
    lines = [
        "# Synthesis benchmark: explicit vs symbolic vs libFAUDES vs TCT", "",
        f"Command: `{s['command']}` — {s['total_seconds']:.0f} s in all, {data['finished_at']}." +
        (f" Merged from {len(data['machines'])} runs on this machine, one after the other: a later run covers "
         "the families that an earlier run's `--budget` left out (its rows of those families are replaced)."
         if len(data.get("machines", [])) > 1 else ""), "",
        f"Machine: {m.get('cpu', m.get('processor'))}, {m.get('cores')} cores, {m.get('memory_mb')} MB memory, "
        f"{m.get('platform')}; symsup at git {m.get('git', '?')}; Python {m.get('python')}, " +
        ", ".join(f"{k} {v}" for k, v in m.get("versions", {}).items()) + ". "
        f"**The machine was shared with other work** (load average {m.get('load_average_at_start')} at the "
        f"start, on {m.get('cores')} cores), so the seconds are noisy; the tools ran interleaved in the same run, "
        "so their ratios are more meaningful than the absolute times.", "",
        f"Caps: {s['cap']:g} s per tool and size ({s['cif_cap']:g} s per ESCET model), address space "
        f"{s['mem_cap']} MB per child; after a tool exceeds a cap on a family it is not run on that family's "
        "larger sizes (–). Seconds: from the `Problem` to the supervisor's state count in a fresh process, "
        "including the tool's conversion (BDD encoding, `faudes.System`, TCT `.DES` files), excluding interpreter "
        "start and imports. *plant*: reachable states of G = ‖ plants; *G‖E*: reachable states of the product "
        "with the specifications (the plot's x axis); *supC*: controlled states (all tools "
        "agree on every row where more than one finished, or the run fails). *best*: the fastest symbolic "
        "setting (static order/strategy/reordering) found by trying all of them at one size of the family "
        "(see the calibration list below), run from that size up; '= default' where the default won. "
        "Before the clock every child imports its tool and runs it once on Small Factory (capacity 1), so the "
        "one-time start-up (e.g. loading CUDD, ~0.5 s) is not in the seconds (`warmup_seconds` in the JSON). "
        "*sym/FAUDES*: symbolic default seconds over libFAUDES seconds "
        "(< 1: symbolic faster). RSS: peak resident MB of the child (explicit/symbolic/libFAUDES/TCT), "
        "including the interpreter and its imports (~60–100 MB).", ""]
    if data["disagreements"]:
        lines += ["**DISAGREEMENTS:**", ""] + [f"- {d}" for d in data["disagreements"]] + [""]
    head = ("| family | params | plant | G‖E | supC | explicit s | symbolic s | peak nodes | best s (setting) | "
            "libFAUDES s | TCT s | sym/FAUDES | RSS MB e/s/f/t |")
    lines += [head, "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|"]
    order: list[tuple[str, str]] = []
    by: dict[tuple[str, str], dict[str, dict[str, Any]]] = {}
    for r in data["rows"]:
        k = _key(r)
        if k not in by:
            order.append(k)
            by[k] = {}
        by[k][r["tool"] if r["variant"] == "default" else r["tool"] + ":" + r["variant"]] = r
    for k in order:
        t = by[k]
        rs = list(t.values())
        ok = [r for r in rs if r["status"] == "ok"]
        plant = next((r["plant_states"] for r in rs if r.get("plant_states") is not None), None)
        product = next((r["product_states"] for r in rs if r.get("product_states") is not None), None)
        sup = next((r["controlled_states"] for r in ok), None)
        sym, best, fau = t.get("symbolic"), t.get("symbolic:best"), t.get("libfaudes")
        cal = {c["family"]: c["best"] for c in data["calibration"]}
        best_cell = f"{_cell(best)} ({best['setting']})" if best is not None else \
            ("= default" if cal.get(k[0]) == data["settings"]["symbolic_default"] and sym else "–")
        ratio = f"{sym['ratio_to_libfaudes']:.2f}" if sym and sym.get("ratio_to_libfaudes") else "–"
        rss = "/".join("–" if t.get(x) is None or t[x].get("peak_rss_mb") is None else f"{t[x]['peak_rss_mb']:.0f}"
                       for x in TOOLS)
        params = k[1].strip('"') if k[0] == "escet" else ",".join(map(str, json.loads(k[1])))
        lines.append(f"| {k[0]} | {params} | {_count(plant)} | {_count(product)} | {_count(sup)} | "
                     f"{_cell(t.get('explicit'))} | "
                     f"{_cell(sym)} | {_count(sym.get('peak_nodes')) if sym else '–'} | {best_cell} | "
                     f"{_cell(fau)} | {_cell(t.get('tct'))} | {ratio} | {rss} |")
    if data["calibration"]:
        lines += ["", "Calibration of the symbolic *best* setting (seconds at one size; the fastest wins):", ""]
        for c in data["calibration"]:
            trials = ", ".join(f"{x['setting']} " + (_cell(x) if x["status"] != "timeout" or "cap_seconds" in x
                                                      else "timeout") for x in c["trials"])
            lines.append(f"- {c['family']} {','.join(map(str, c['params']))}: **{c['best']}** — {trials}")
    notes = [r for r in data["rows"] if r["status"] != "ok" and r.get("error")
             and not (r["family"] == "escet" and r["tool"] in ("libfaudes", "tct"))]
    if notes:
        lines += ["", "Messages of the runs that did not finish (a cap is a plain time-out when none is listed):", ""]
        lines += [f"- {r['family']} {r['params']} {r['tool']}: {r['status']}: {r['error']}" for r in notes]
    if data.get("not_run"):
        lines += ["", "Not run (total budget): " + "; ".join(data["not_run"])]
    if data.get("plot"):
        lines += ["", f"![time vs product size]({data['plot']})"]
    return "\n".join(lines) + "\n"


def plot(data: dict[str, Any], path: pathlib.Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fams = [f for f in dict.fromkeys(r["family"] for r in data["rows"]) if f != "escet"]
    has_escet = any(r["family"] == "escet" and r["status"] == "ok" for r in data["rows"])
    n = len(fams) + has_escet
    cols = min(3, max(n, 1))
    fig, axes = plt.subplots(math.ceil(n / cols), cols, figsize=(5.2 * cols, 4.2 * math.ceil(n / cols)),
                             squeeze=False)
    styles = {"explicit": ("tab:blue", "o"), "symbolic": ("tab:red", "s"), "symbolic:best": ("tab:orange", "D"),
              "libfaudes": ("tab:green", "^"), "tct": ("tab:purple", "v")}
    for ax, fam in zip(axes.flat, fams):
        for series, (color, marker) in styles.items():
            tool, _, variant = series.partition(":")
            rs = [r for r in data["rows"] if r["family"] == fam and r["tool"] == tool
                  and r["variant"] == (variant or "default") and r.get("product_states")]
            pts = sorted((_axis(r["product_states"]), r["seconds"]) for r in rs if r["status"] == "ok")
            if pts:
                ax.plot(*zip(*pts), color=color, marker=marker, label=series.replace(":", " "), ms=4)
            cut = [(_axis(r["product_states"]), r["cap_seconds"]) for r in rs if r["status"] in ("timeout", "memory")]
            if cut:
                ax.scatter(*zip(*cut), color=color, marker="x", s=50)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(fam)
        ax.set_xlabel("reachable states of G ‖ E")
        ax.set_ylabel("seconds")
        ax.grid(True, which="major", alpha=0.3)
        ax.legend(fontsize=7)
    if has_escet:
        ax = axes.flat[len(fams)]
        for tool, (color, marker) in styles.items():
            pts = [(_axis(r["controlled_states"]), r["seconds"]) for r in data["rows"]
                   if r["family"] == "escet" and r["tool"] == tool and r["status"] == "ok"]
            if pts:
                ax.scatter(*zip(*pts), color=color, marker=marker, label=tool, s=18)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title("ESCET CIF models")
        ax.set_xlabel("controlled states")
        ax.set_ylabel("seconds")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    fig.suptitle("supC synthesis time (x: cap exceeded, plotted at the cap; counts above 10^250 drawn at 10^250)",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def merge(parts: list[dict[str, Any]]) -> dict[str, Any]:
    """Several runs' results as one: rows and calibrations in order; a later run's family replaces an earlier
    run's rows of that family; "not run" entries of families that a later run covered are dropped."""
    rows: list[dict[str, Any]] = []
    calibration: list[dict[str, Any]] = []
    not_run: list[str] = []
    for part in parts:
        fams = {r["family"] for r in part["rows"]}
        rows = [r for r in rows if r["family"] not in fams] + part["rows"]
        calibration = [c for c in calibration if c["family"] not in fams] + part["calibration"]
        not_run = [x for x in not_run if x.split()[0] not in fams] + part.get("not_run", [])
    for r in rows:
        r.pop("ratio_to_libfaudes", None)
    s0 = parts[0]["settings"]
    settings = {**s0, "command": " ; ".join(p["settings"]["command"] for p in parts),
                "total_seconds": sum(p["settings"]["total_seconds"] for p in parts)}
    data = {"machine": parts[0]["machine"], "machines": [p["machine"] for p in parts], "settings": settings,
            "finished_at": parts[-1]["finished_at"], "calibration": calibration, "not_run": not_run, "rows": rows}
    data["disagreements"] = check_and_fill(rows)
    return data


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small sizes and short caps: a smoke check (< 5 min)")
    ap.add_argument("--json", type=pathlib.Path, help="JSON output path")
    ap.add_argument("--plot", type=pathlib.Path, help="PNG output path")
    ap.add_argument("--md", type=pathlib.Path, help="markdown output path")
    ap.add_argument("--cap", type=float, default=None, help="seconds per tool and size (default 60, quick 10)")
    ap.add_argument("--cif-cap", type=float, default=None, help="seconds per ESCET model (default min(cap, 30))")
    ap.add_argument("--mem-cap", type=float, default=4096, help="address-space MB per child (default 4096)")
    ap.add_argument("--budget", type=float, default=None, help="seconds for the whole run: later runs are skipped")
    ap.add_argument("--families", default=None, help="comma-separated families (and/or 'escet')")
    ap.add_argument("--tools", default=",".join(TOOLS))
    ap.add_argument("--no-best", action="store_true", help="skip the symbolic best-setting variant")
    ap.add_argument("--render", type=pathlib.Path, help="only rewrite the markdown and plot from this JSON")
    ap.add_argument("--merge", type=pathlib.Path, nargs="+",
                    help="combine the JSON results of several runs (e.g. the families left by --budget, run "
                         "afterwards) into --json, re-checking agreement, and render them")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.merge:
        data = merge([json.loads(p.read_text()) for p in args.merge])
        out = args.json or RESULTS / "synthesis.json"
        data["settings"]["command"] += " ; python benchmarks/synthesis.py " + " ".join(
            sys.argv[1:] if argv is None else argv) + " (merged)"
        png = args.plot or out.with_suffix(".png")
        plot(data, png)
        data["plot"] = png.name
        out.write_text(json.dumps(data, indent=1) + "\n")
        (args.md or out.with_suffix(".md")).write_text(markdown(data))
        print(markdown(data))
        return 1 if data["disagreements"] else 0
    if args.render:
        data = json.loads(args.render.read_text())
        png = args.plot or args.render.with_suffix(".png")
        plot(data, png)
        (args.md or args.render.with_suffix(".md")).write_text(markdown(data))
        return 1 if data["disagreements"] else 0
    if args.child:
        c = json.loads(args.child)
        runner.worker(lambda: _child(c["tool"], c["family"], c["params"], c["setting"], c["extras"]))
        return 0
    args.cap = args.cap or (10.0 if args.quick else 60.0)
    args.cif_cap = args.cif_cap or min(args.cap, 30.0)
    suffix = "_quick" if args.quick else ""
    out_json = args.json or RESULTS / f"synthesis{suffix}.json"
    out_md = args.md or out_json.with_suffix(".md")
    out_png = args.plot or out_json.with_suffix(".png")
    tools = [t for t in args.tools.split(",") if t]
    fams = _families()
    chosen = (args.families.split(",") if args.families
              else [f for f in fams if fams[f].get("default", True)] + ["escet"])
    suite = Suite(args)
    machine = runner.machine_info()
    for fam in chosen:
        print(f"{fam}:", file=sys.stderr, flush=True)
        suite.escet(tools) if fam == "escet" else suite.family(fam, tools)
    problems = check_and_fill(suite.rows)
    data = {"machine": machine,
            "settings": {"command": "python benchmarks/synthesis.py "
                         + " ".join(sys.argv[1:] if argv is None else argv),
                         "cap": args.cap, "cif_cap": args.cif_cap, "mem_cap": args.mem_cap, "quick": args.quick,
                         "total_seconds": round(time.perf_counter() - suite.start, 1),
                         "symbolic_default": setting_name(DEFAULT_SETTING)},
            "finished_at": time.strftime("%Y-%m-%d %H:%M %Z"),
            "disagreements": problems, "calibration": suite.calibration, "not_run": suite.not_run,
            "rows": suite.rows}
    for p in (out_json, out_md, out_png):
        p.parent.mkdir(parents=True, exist_ok=True)
    try:
        plot(data, out_png)
        data["plot"] = out_png.name if out_png.parent == out_md.parent else str(out_png)
    except Exception as exc:  # a plot failure must not lose the measurements
        print(f"plot failed: {exc}", file=sys.stderr)
    out_json.write_text(json.dumps(data, indent=1) + "\n")
    out_md.write_text(markdown(data))
    print(markdown(data))
    for d in problems:
        print("!" * 20 + " " + d, file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())

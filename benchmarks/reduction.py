"""Supervisor reduction benchmark: ``symsup.reduce`` against TCT's ``supreduce`` (PyPI ``pitct``) and libFAUDES'
``SupReduce`` on the scalable families, all in one run on one machine.

    python benchmarks/reduction.py [--cap S] [--mem-cap MB] [--families a,b] [--json OUT] [--md OUT]
    python benchmarks/reduction.py --guards [--cap S]  # reduced guards (symbolic route): BDD sizes before/after
    python benchmarks/reduction.py --tables            # lookup-table bytes before/after (jaxsim.des), 4 agents
    python benchmarks/reduction.py --render            # the markdown again from the JSON files

Every (tool, family, size) is one child process (:mod:`benchmarks.runner`) under a wall-clock cap and an
address-space cap; a tool that does not finish a size is not run on the larger sizes of that family. Each tool
first synthesizes its own supervisor S (not timed: symsup's explicit engine, TCT's ``supcon``, libFAUDES'
``SupCon``); *seconds* is the reduction alone (symsup: ``reduce``; TCT: ``condat`` + ``supreduce``; libFAUDES:
``SupReduce``). After the measurement each child checks what it can (a cap then keeps the measurement):
symsup's R by language equality (L(R) ∩ L(G) = L(S/G), Lm(R) ∩ Lm(G) = Lm(S/G), up to 300,000 states of S),
libFAUDES' R by its own Parallel and LanguageEquality (marked and closed languages). Every tool must report
the same |S|; otherwise the run exits 1.

``--guards``: per family size and ESCET benchmark model (``../shared/models/cif/benchmarks``, the standalone
files of benchmarks/synthesis.py), the symbolic engine's supervisor (default settings, not timed) and then
``symsup.reduction.guards.reduced_guards`` (timed): BDD nodes summed over Σc of X ∧ Pre_σ(X) (*full*), of the
engine's restricted guards and of the reduced guards, and the model variables they read; into
``benchmarks/results/reduction_guards.json``.

``--tables``: the seed's four-agent example (``manipulation_problem(4)``) compiled by
``jaxsim.des.compile_supervisor`` with S's Ψ and with R (``reduced=``), dense and node tables: bytes of Ψ's
table and of all the tables, into ``benchmarks/results/reduction_tables.json``.

Writes ``benchmarks/results/reduction.{json,md}``; ``benchmarks/readme_tables.py`` renders the README block.
"""
from __future__ import annotations

import argparse
import json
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
TOOLS = ("symsup", "tct", "libfaudes")
VERIFY_LIMIT = 300_000


def families() -> dict[str, dict[str, Any]]:
    """name -> make(*params) -> Problem and the ladder of params (the families of benchmarks/synthesis.py)."""
    from symsup.examples.manipulation import manipulation_problem
    from symsup.examples.textbook import dining_philosophers, small_factory, small_factory_chain, transfer_line_chain
    from symsup.examples.towers import cat_mouse_tower
    return {
        "small-factory": {"make": lambda n, k: small_factory(k) if n == 1 else small_factory_chain(n, k),
                          "params": ["N", "K"], "sizes": [(1, 1), (2, 3), (3, 3), (4, 3), (5, 3)]},
        "transfer-line": {"make": transfer_line_chain, "params": ["N"], "sizes": [(1,), (2,), (3,), (4,)]},
        "dining-philosophers": {"make": dining_philosophers, "params": ["N"], "sizes": [(4,), (5,), (6,), (8,)]},
        "cat-mouse-tower": {"make": cat_mouse_tower, "params": ["floors", "animals"],
                            "sizes": [(1, 1), (2, 1), (1, 2), (4, 1)]},
        "manipulation": {"make": manipulation_problem, "params": ["agents"], "sizes": [(3,), (4,)]},
    }


# -- the tools (child side) -------------------------------------------------------------------------------------------
def tct_supreduce(problem, workdir: str) -> dict[str, Any]:
    """TCT: SUP = supcon(PLANT, SPEC) (symsup/io/tct_bridge.py), then DAT = condat(PLANT, SUP) and
    SIM = supreduce(PLANT, SUP, DAT), the last two timed."""
    import pitct
    from symsup.io.tct_bridge import supcon
    res = supcon(problem, workdir)
    t = time.perf_counter()
    pitct.condat("DAT", "PLANT", "SUP")
    pitct.supreduce("SIM", "PLANT", "SUP", "DAT")
    return {"controlled_states": int(res["controlled_states"]), "reduced_states": int(pitct.statenum("SIM")),
            "reduced_transitions": int(pitct.transnum("SIM")), "seconds": time.perf_counter() - t}


GUARD_SIZES = {"small-factory": [(1, 1), (3, 3), (8, 3), (16, 3)], "transfer-line": [(1,), (4,), (8,)],
               "dining-philosophers": [(6,), (16,), (32,)], "cat-mouse-tower": [(2, 1), (3, 2)],
               "manipulation": [(4,), (8,)]}


def _guards_child(family: str, params: Any) -> None:
    from symsup import synthesize
    from symsup.reduction.guards import reduced_guards, summary
    if family == "escet":
        from symsup.cif import load
        model: Any = load(ROOT.parent / "shared" / "models" / "cif" / "benchmarks" / params)
    else:
        model = families()[family]["make"](*params)
    sup = synthesize(model)
    _, sizes, seconds = reduced_guards(sup)
    runner.emit({"status": "ok", "controlled_states": str(sup.controlled_states), "events": len(sizes),
                 "seconds": seconds, **summary(sizes, seconds)})


def run_guards(args: argparse.Namespace) -> dict[str, Any]:
    from synthesis import cif_models
    machine = runner.machine_info()
    cases: list[tuple[str, Any]] = [(f, list(p)) for f, sizes in GUARD_SIZES.items() for p in sizes]
    cases += [("escet", m) for m in cif_models(False)]
    rows = []
    for family, params in cases:
        m = runner.measure([__file__, "--guards-child", json.dumps([family, params])], args.cap, args.mem_cap)
        row = {"family": family, "params": params, "status": m["status"], "cap_seconds": args.cap}
        for k in ("controlled_states", "events", "seconds", "guard_nodes", "guard_variables", "error"):
            if m.get(k) is not None:
                row[k] = round(m[k], 4) if isinstance(m[k], float) else m[k]
        rows.append(row)
        print(f"  guards {family} {params}: {row['status']} {row.get('guard_nodes', '')}", file=sys.stderr,
              flush=True)
    return {"machine": machine, "settings": {"cap": args.cap, "mem_cap_mb": args.mem_cap,
                                             "command": "python benchmarks/reduction.py " + " ".join(sys.argv[1:])},
            "finished_at": time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime()), "rows": rows}


def guards_table(data: dict[str, Any]) -> str:
    """Guard BDD sizes before/after (README and reduction.md)."""
    lines = [f"From `benchmarks/results/reduction_guards.json` (`{data['settings']['command']}`, "
             f"{data['finished_at']}; {runner.machine_line(data['machine'])}). Nodes and model variables read, "
             "summed over the controllable events: *full* X ∧ Pre_σ(X), *restrict* the engine's guards "
             "(Coudert–Madre restrict to X ∧ PE_σ), *reduced* after variable elimination on that care set; "
             "seconds: the reduction (not the synthesis).", "",
             "| model | controlled states | Σc | full nodes | restrict nodes | reduced nodes | full / reduced | "
             "variables full → reduced | s |",
             "|---|---:|---:|---:|---:|---:|---:|---|---:|"]
    from synthesis import _count
    for r in data["rows"]:
        name = r["params"] if r["family"] == "escet" else f"{r['family']} {','.join(map(str, r['params']))}"
        if r["status"] != "ok":
            lines.append(f"| {name} | {r['status']} | | | | | | | |")
            continue
        g, v = r["guard_nodes"], r["guard_variables"]
        ratio = f"{g['full'] / g['reduced']:.1f}×" if g["reduced"] else "–"
        lines.append(f"| {name} | {_count(int(r['controlled_states']))} | {r['events']} | {g['full']:,} | "
                     f"{g['restricted']:,} | {g['reduced']:,} | {ratio} | {v['full']:,} → {v['reduced']:,} | "
                     f"{r['seconds']:.3f} |")
    return "\n".join(lines)


def lookup_tables(agents: int = 4) -> dict[str, Any]:
    """Bytes of the compiled tables of S and of R for the manipulation example (``--tables``)."""
    from jaxsim import des
    from symsup import reduce, synthesize
    from symsup.examples.manipulation import manipulation_problem
    sup = synthesize(manipulation_problem(agents), method="explicit")
    red = reduce(sup)
    comps = des.des_components(sup.model, sup)
    out: dict[str, Any] = {"machine": runner.machine_info(), "agents": agents,
                           "controlled_states": int(sup.controlled_states), "reduced_states": red.num_states,
                           "reduced_transitions": red.num_transitions, "reduce_seconds": round(red.seconds, 3),
                           "forms": {}}
    for form in ("dense", "nodes"):
        s = des.compile_supervisor(sup, form=form, components=comps)
        r = des.compile_supervisor(sup, form=form, components=comps, reduced=red)
        out["forms"][form] = {"psi_bytes": des.table_bytes(s.psi), "psi_bytes_reduced": des.table_bytes(r.psi),
                              "all_bytes": des.table_bytes(s), "all_bytes_reduced": des.table_bytes(r),
                              "next_shape": list(s.next.shape), "next_shape_reduced": list(r.next.shape)}
    return out


def tables_table(t: dict[str, Any]) -> str:
    """Lookup-table bytes before/after (README and reduction.md)."""
    lines = [f"The seed's {t['agents']}-agent example: S has {t['controlled_states']:,} states, R "
             f"{t['reduced_states']:,} states and {t['reduced_transitions']:,} transitions (reduced in "
             f"{t['reduce_seconds']} s); `jaxsim.des.compile_supervisor(sup, form=...)` against "
             f"`compile_supervisor(sup, form=..., reduced=R)` (`python benchmarks/reduction.py --tables`, "
             f"symsup {t['machine'].get('git')}). *all*: every array the runtime reads (component automata "
             "`next[c, q, e]` padded to the largest component, which R's states now set).", "",
             "| table | Ψ bytes (S) | Ψ bytes (R) | all bytes (S) | all bytes (R) | next[] shape S → R |",
             "|---|---:|---:|---:|---:|---|"]
    for form, f in t["forms"].items():
        lines.append(f"| {form} | {f['psi_bytes']:,} | {f['psi_bytes_reduced']:,} | {f['all_bytes']:,} | "
                     f"{f['all_bytes_reduced']:,} | {f['next_shape']} → {f['next_shape_reduced']} |")
    return "\n".join(lines)


def _child(tool: str, family: str, params: list[Any]) -> None:
    problem = families()[family]["make"](*params)
    if tool == "symsup":
        from symsup import reduce, synthesize
        from symsup.reduction import control_equivalent
        sup = synthesize(problem, method="explicit")
        red = reduce(sup)
        runner.emit({"status": "ok", "controlled_states": int(sup.controlled_states), "seconds": red.seconds,
                     "reduced_states": red.num_states, "reduced_transitions": red.num_transitions,
                     "start_cells": red.stats.get("reduce_start_cells")})
        if sup.controlled_states <= VERIFY_LIMIT:
            runner.emit({"verified": bool(control_equivalent(sup, red.automaton))})
    elif tool == "tct":
        with tempfile.TemporaryDirectory(prefix="symsup-tct-") as d:
            runner.emit({"status": "ok", **tct_supreduce(problem, d + "/tct")})
    elif tool == "libfaudes":
        import faudes
        from symsup.io.faudes_bridge import supcon_inputs, to_faudes
        plant, spec = supcon_inputs([to_faudes(a) for a in problem.plants], [to_faudes(a) for a in problem.specs])
        sup = faudes.System()
        faudes.SupCon(plant, spec, sup)
        t = time.perf_counter()
        red = faudes.System()
        faudes.SupReduce(plant, sup, red)
        seconds = time.perf_counter() - t
        runner.emit({"status": "ok", "controlled_states": int(sup.Size()), "seconds": seconds,
                     "reduced_states": int(red.Size()), "reduced_transitions": int(red.TransRelSize())})
        loop = faudes.System()
        faudes.Parallel(red, plant, loop)
        closed = [faudes.System(loop), faudes.System(sup)]
        for g in closed:
            faudes.PrefixClosure(g)
        runner.emit({"verified": bool(faudes.LanguageEquality(loop, sup)),
                     "closed_verified": bool(faudes.LanguageEquality(*closed))})
    else:
        raise ValueError(tool)


# -- parent side ------------------------------------------------------------------------------------------------------
def run(args: argparse.Namespace) -> dict[str, Any]:
    machine = runner.machine_info()
    rows: list[dict[str, Any]] = []
    fams = families()
    chosen = args.families.split(",") if args.families else list(fams)
    for family in chosen:
        ladder = runner.Ladder()
        for params in fams[family]["sizes"]:
            for tool in TOOLS:
                if not ladder.runs(tool):
                    continue
                m = runner.measure([__file__, "--child", json.dumps([tool, family, list(params)])], args.cap,
                                   args.mem_cap)
                status = m["status"]
                if m.get("returncode") in (-11, -6) and (m.get("peak_rss_mb") or 0) < args.mem_cap / 4:
                    status = "crash"  # a signal far below the memory cap (libFAUDES' SupReduce segfaults)
                row = {"family": family, "params": list(params), "tool": tool, "status": status,
                       "cap_seconds": args.cap}
                for k in ("controlled_states", "reduced_states", "reduced_transitions", "seconds", "verified",
                          "closed_verified", "start_cells", "peak_rss_mb", "wall_seconds", "error"):
                    if m.get(k) is not None:
                        row[k] = round(m[k], 4) if isinstance(m[k], float) else m[k]
                rows.append(row)
                if status != "crash":  # a crash depends on the model, not its size: larger sizes still run
                    ladder.record(tool, status, params)
                print(f"  {family} {list(params)} {tool}: {row['status']} {row.get('seconds', '')} s "
                      f"{row.get('controlled_states', '')} -> {row.get('reduced_states', '')}"
                      f"{'  ' + row['error'] if row.get('error') else ''}", file=sys.stderr, flush=True)
    return {"machine": machine, "settings": {"cap": args.cap, "mem_cap_mb": args.mem_cap,
                                             "command": "python benchmarks/reduction.py " + " ".join(sys.argv[1:])},
            "finished_at": time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime()), "rows": rows}


def disagreements(data: dict[str, Any]) -> list[str]:
    """Sizes where the tools' supervisors differ in |S| (each tool synthesizes its own)."""
    by: dict[str, dict[str, int]] = {}
    for r in data["rows"]:
        if r["status"] == "ok" and r.get("controlled_states") is not None:
            by.setdefault(f"{r['family']} {r['params']}", {})[r["tool"]] = r["controlled_states"]
    return [f"{k}: {v}" for k, v in by.items() if len(set(v.values())) > 1]


def grouped(data: dict[str, Any]) -> list[tuple[str, list[Any], dict[str, dict[str, Any]]]]:
    """(family, params, {tool: row}) in run order."""
    out: dict[str, tuple[str, list[Any], dict[str, dict[str, Any]]]] = {}
    for r in data["rows"]:
        key = f"{r['family']} {r['params']}"
        out.setdefault(key, (r["family"], r["params"], {}))[2][r["tool"]] = r
    return list(out.values())


def _size(r: dict[str, Any] | None) -> str:
    if r is None:
        return "not run"
    if r["status"] != "ok":
        return f"{r['status']}" + (f" (> {r['cap_seconds']:g} s)" if r["status"] == "timeout" else "")
    mark = "" if r.get("verified", True) else " ✗"
    return f"{r['reduced_states']:,}{mark}"


def _secs(r: dict[str, Any] | None) -> str:
    if r is None or r["status"] != "ok":
        return "–" if r is None or r["status"] != "timeout" else f"> {r['cap_seconds']:g}"
    return f"{r['seconds']:.3f}"


def _gigabytes(mb: float | None) -> str:
    return "" if mb is None else f" ({mb / 1024:g} GB)"


def table(data: dict[str, Any]) -> str:
    """The comparison table (README and reduction.md)."""
    lines = [f"From `benchmarks/results/reduction.json` (`{data['settings']['command']}`, {data['finished_at']}; "
             f"{runner.machine_line(data['machine'])}). Cap {data['settings']['cap']:g} s per tool and size; "
             "seconds are the reduction alone. ✗: the reduced supervisor is not control-equivalent "
             "(libFAUDES: R ‖ G has the closed but not the marked language of S/G). *crash*: the child died of "
             "SIGSEGV/SIGABRT (libFAUDES' SupReduce on small models; for TCT on large ones possibly a failed "
             "allocation under the address-space cap). *memory*: the address-space cap"
             f"{_gigabytes(data['settings'].get('mem_cap_mb'))} or the tool's own memory limit.", "",
             "| family | size | supervisor states | symsup | TCT supreduce | libFAUDES SupReduce | symsup s | TCT s "
             "| libFAUDES s | symsup ≤ TCT |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|---|"]
    for family, params, tools in grouped(data):
        s, t, f = tools.get("symsup"), tools.get("tct"), tools.get("libfaudes")
        states = next((r["controlled_states"] for r in (s, t, f) if r and r.get("controlled_states")), None)
        both = s and t and s["status"] == "ok" and t["status"] == "ok"
        verdict = ("yes" if s["reduced_states"] <= t["reduced_states"] else "**no**") if both else "–"
        if both and s["reduced_states"] < t["reduced_states"]:
            verdict = "yes (smaller)"
        lines.append(f"| {family} | {','.join(map(str, params))} | {'' if states is None else f'{states:,}'} | "
                     f"{_size(s)} | {_size(t)} | {_size(f)} | {_secs(s)} | {_secs(t)} | {_secs(f)} | {verdict} |")
    return "\n".join(lines)


def markdown(data: dict[str, Any], guards: dict[str, Any] | None = None,
             tables: dict[str, Any] | None = None) -> str:
    bad = disagreements(data)
    unverified = [f"{r['family']} {r['params']} {r['tool']}" for r in data["rows"]
                  if r["status"] == "ok" and r.get("verified") is False]
    parts = ["# Supervisor reduction: symsup against TCT and libFAUDES", "", table(data), "",
             "Tools disagreeing on |S|: " + ("; ".join(bad) if bad else "none") + ".",
             "Reduced supervisors that are not control-equivalent: " +
             ("; ".join(unverified) if unverified else "none") + "."]
    if tables is not None:
        parts += ["", "## Lookup tables (jaxsim.des)", "", tables_table(tables)]
    if guards is not None:
        parts += ["", "## Reduced guards (symbolic route)", "", guards_table(guards)]
    return "\n".join(parts) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--child", help=argparse.SUPPRESS)
    ap.add_argument("--cap", type=float, default=60.0, help="seconds per tool and size")
    ap.add_argument("--mem-cap", type=float, default=8192.0, help="MB of address space per child")
    ap.add_argument("--families", help="comma-separated subset of " + ", ".join(families()))
    ap.add_argument("--json", default=str(RESULTS / "reduction.json"))
    ap.add_argument("--md", default=str(RESULTS / "reduction.md"))
    ap.add_argument("--render", action="store_true", help="only re-render the markdown from the JSON")
    ap.add_argument("--guards", action="store_true", help="measure the reduced guards instead")
    ap.add_argument("--guards-json", default=str(RESULTS / "reduction_guards.json"))
    ap.add_argument("--guards-child", help=argparse.SUPPRESS)
    ap.add_argument("--tables", action="store_true", help="measure the lookup-table bytes instead")
    ap.add_argument("--tables-json", default=str(RESULTS / "reduction_tables.json"))
    args = ap.parse_args(argv)
    if args.child:
        tool, family, params = json.loads(args.child)
        runner.worker(lambda: _child(tool, family, params))
        return 0
    if args.guards_child:
        family, params = json.loads(args.guards_child)
        runner.worker(lambda: _guards_child(family, params))
        return 0
    from symsup.io.atomic import write_text_atomic
    guards_path = pathlib.Path(args.guards_json)
    if args.guards:
        write_text_atomic(guards_path, json.dumps(run_guards(args), indent=1) + "\n")
    tables_path = pathlib.Path(args.tables_json)
    if args.tables:
        write_text_atomic(tables_path, json.dumps(lookup_tables(), indent=1) + "\n")
    if args.render or args.guards or args.tables:
        data = json.loads(pathlib.Path(args.json).read_text())
    else:
        data = run(args)
        write_text_atomic(args.json, json.dumps(data, indent=1) + "\n")
    guards = json.loads(guards_path.read_text()) if guards_path.exists() else None
    tables = json.loads(tables_path.read_text()) if tables_path.exists() else None
    write_text_atomic(args.md, markdown(data, guards, tables))
    bad = disagreements(data)
    if bad:
        print("DISAGREEMENT on |S|: " + "; ".join(bad), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

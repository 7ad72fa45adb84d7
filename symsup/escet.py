"""ESCET cifdatasynth's option names on ``symsup synth MODEL.cif`` (docs/cif.md): what each means here, its
checks, and the statistics of ESCET's ``--stats`` that symsup reports."""
from __future__ import annotations

import argparse
from typing import Any

from symsup.errors import InputError

ESCET_FIXED_POINT_ORDERS = ("nonblock-ctrl-reach", "nonblock-reach-ctrl", "ctrl-nonblock-reach", "ctrl-reach-nonblock",
                            "reach-nonblock-ctrl", "reach-ctrl-nonblock")
ESCET_STRATEGIES = {"saturation": "saturation", "chaining-fixed": "chaining", "chaining-workset": "chaining"}
ESCET_STATS = ("bdd-gc-collect", "bdd-gc-resize", "bdd-perf-cache", "bdd-perf-cont", "ctrl-sys-states",
               "bdd-perf-max-nodes", "timing", "max-memory")
ESCET_SIMPLIFY = ("guards-plants", "guards-req-auts", "guards-se-excl-plant-invs", "guards-se-excl-req-invs",
                  "guards-state-plant-invs", "guards-state-req-invs", "guards-ctrl-beh", "initial-unctrl",
                  "initial-state-plant-invs")
_EDGE_ORDERS = ("model", "reverse-model", "sorted", "reverse-sorted", "random")
_ON = {"on": True, "true": True, "yes": True, "off": False, "false": False, "no": False}


def escet_fixpoint_order(fixed_point_order: str | None, forward_reach: str | None, ours: str) -> str:
    """Our ``--fixpoint-order`` from ESCET's ``--fixed-point-order`` and ``--forward-reach`` (docs/cif.md).

    ESCET names all three computations and performs ``reach`` only with forward reachability on (off by
    default); ours names the phases run: ``reach`` first (then also last, the count is of reachable states),
    or last, or not at all."""
    reach = None if forward_reach is None else _ON[forward_reach.lower()]
    if fixed_point_order is None:
        if reach is None:
            return ours
        core = "-".join(p for p in ours.split("-") if p != "reach")
        return (ours if ours.endswith("reach") else f"{core}-reach") if reach else core
    phases = fixed_point_order.split("-")
    core = "-".join("nb" if p == "nonblock" else p for p in phases if p != "reach")
    if not reach:
        return core
    return f"reach-{core}-reach" if phases[0] == "reach" else f"{core}-reach"


def _escet_list(flag: str, value: str | None, allowed: tuple[str, ...]) -> list[str]:
    """A comma-separated ESCET option value; ``+x``/``-x`` add to/remove from the defaults (``--bdd-simplify``)."""
    if value is None:
        return []
    items = [v.strip() for v in value.split(",") if v.strip()]
    plain = [v for v in items if v[0] not in "+-"]
    if plain and len(plain) != len(items):
        raise InputError(f"{flag}: replacements may not be combined with additions/removals (+/-)")
    for v in items:
        if v.lstrip("+-") not in allowed:
            raise InputError(f"{flag}: unknown value {v.lstrip('+-')!r} (one of {', '.join(allowed)})")
    if not plain and items:
        chosen = list(allowed)
        for v in items:
            name = v[1:]
            if v[0] == "+" and name not in chosen:
                chosen.append(name)
            elif v[0] == "-" and name in chosen:
                chosen.remove(name)
        return chosen
    return plain


def _escet_edge_order(flag: str, value: str | None) -> None:
    """ESCET's edge orders: model, reverse-model, sorted, reverse-sorted, random[:SEED] or event names."""
    if value is None or value in _EDGE_ORDERS:
        return
    if value.startswith("random:"):
        if not value[7:].isdigit():
            raise InputError(f"{flag}: random:SEED needs a non-negative integer seed, got {value[7:]!r}")
        return
    if not all(p.strip() for p in value.split(",")):
        raise InputError(f"{flag}: {value!r} is not an edge order (model, reverse-model, sorted, reverse-sorted, "
                         "random[:SEED] or event names separated by commas)")


def escet_options(args: argparse.Namespace) -> dict[str, Any]:
    """Validate the ESCET-named ``synth`` options and apply the ones with an effect to ``args`` (in place).
    Returns what the JSON reports of them (``escet`` key, only the options given)."""
    names = ("forward_reach", "fixed_point_order", "exploration_strategy", "edge_granularity",
             "backward_edge_order", "forward_edge_order", "edge_order_duplicate_events", "state_req_invs",
             "bdd_simplify", "sup_name", "sup_namespace", "stats")
    given = {k: getattr(args, k) for k in names if getattr(args, k, None) is not None}
    if not given:
        return {}
    if not args.model and set(given) - {"exploration_strategy", "fixed_point_order", "forward_reach", "stats"}:
        raise InputError("--" + sorted(set(given) - {"exploration_strategy", "fixed_point_order", "forward_reach",
                                                     "stats"})[0].replace("_", "-") + " applies to CIF models only")
    if args.forward_reach is not None and args.forward_reach.lower() not in _ON:
        raise InputError(f"--forward-reach: {args.forward_reach!r} is not on or off")
    args.fixpoint_order = escet_fixpoint_order(args.fixed_point_order, args.forward_reach, args.fixpoint_order)
    if args.exploration_strategy is not None:
        args.strategy = ESCET_STRATEGIES[args.exploration_strategy]
    _escet_edge_order("--backward-edge-order", args.backward_edge_order)
    _escet_edge_order("--forward-edge-order", args.forward_edge_order)
    simplify = _escet_list("--bdd-simplify", args.bdd_simplify, ESCET_SIMPLIFY) if args.bdd_simplify else []
    stats = _escet_list("--stats", args.stats, ESCET_STATS)
    if args.sup_name is not None:
        from symsup.cif.writer import check_sup_name
        check_sup_name(args.sup_name)
    if args.sup_namespace is not None:
        from symsup.cif.writer import check_namespace
        check_namespace(args.sup_namespace)
    out = {k: v for k, v in given.items() if k not in ("bdd_simplify", "stats")}
    if args.bdd_simplify is not None:
        out["bdd_simplify"] = simplify
    if stats:
        out["stats"] = stats
    return out


def escet_statistics(sup: Any, kinds: list[str], seconds: float) -> dict[str, Any]:
    """ESCET's ``--stats`` kinds that symsup can report (docs/cif.md): controlled-system states, the peak of
    used BDD nodes, CUDD's operation-cache counters, timing and the peak resident memory."""
    out: dict[str, Any] = {}
    if "ctrl-sys-states" in kinds:
        out["ctrl-sys-states"] = int(sup.controlled_states)
    if "bdd-perf-max-nodes" in kinds and sup.method == "symbolic":
        out["bdd-perf-max-nodes"] = int(sup.stats.get("peak_nodes", 0))
    if "bdd-perf-cache" in kinds and sup.method == "symbolic":
        stat = getattr(getattr(sup, "backend", None), "_statistics", None)
        info = stat() if stat is not None else {}
        if "cache_lookups" in info:
            out["bdd-perf-cache"] = {"lookups": int(info["cache_lookups"]), "hits": int(info["cache_hits"]),
                                     "insertions": int(info.get("cache_insertions", 0))}
    if "timing" in kinds:
        out["timing"] = {"total_seconds": round(seconds, 6), **{k: round(v, 6) for k, v in
                                                              sup.stats.get("phase_seconds", {}).items()}}
    if "max-memory" in kinds:
        import resource
        out["max-memory"] = int(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss) * 1024
    return out


def check_edge_orders(args: argparse.Namespace, model: Any) -> None:
    """Custom ESCET edge orders name events of the model (each once unless duplicates are allowed)."""
    for flag in ("backward_edge_order", "forward_edge_order"):
        value = getattr(args, flag, None)
        if value is None or value in _EDGE_ORDERS or value.startswith("random:") or not args.model:
            continue
        names = [p.strip() for p in value.split(",")]
        known = {n for n, _ in model.efa.events}
        for n in names:
            if n not in known:
                raise InputError(f"--{flag.replace('_', '-')}: unknown event {n!r}", args.model)
        if len(set(names)) != len(names) and args.edge_order_duplicate_events != "allowed":
            raise InputError(f"--{flag.replace('_', '-')}: an event is named twice (see "
                             "--edge-order-duplicate-events)", args.model)

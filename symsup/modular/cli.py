"""The command-line entry of modular synthesis: ``symsup synth --plant … --spec … --method modular``.

``run`` reads the ``.gen`` files as ``symsup synth`` does, runs :func:`symsup.modular.synthesize_modular` and
prints its summary as JSON (the keys of :meth:`ModularResult.summary`) or as text.
"""
from __future__ import annotations

import json
from collections.abc import Sequence

from symsup.modular.synthesis import synthesize_modular


def run(plant_paths: Sequence[str], spec_paths: Sequence[str], method: str = "symbolic",
        scheduler: str | None = None, as_json: bool = False, workers: int | None = None,
        output_dir: str | None = None, time_limit: float | None = None,
        groups: Sequence[Sequence[str]] | None = None, multilevel: bool = False) -> int:
    """Synthesize the local supervisors of the problem in the files (modules: ``groups`` of specification
    names, default one per specification; ``multilevel``: the nodes of the multilevel tree instead), check
    them, print the summary; with ``output_dir`` also write each S_j there as a ``.gen`` file.  Returns 0 (errors raise
    :class:`symsup.errors.InputError`, exit status 2, or :class:`~symsup.errors.BudgetExceeded`, 3)."""
    from symsup.io.gen import read_problem
    problem = read_problem(plant_paths, spec_paths)
    if multilevel:
        from symsup.modular.multilevel import synthesize_multilevel
        result = synthesize_multilevel(problem, method=method, scheduler=scheduler, workers=workers,
                                       time_limit=time_limit)
    else:
        result = synthesize_modular(problem, method=method, scheduler=scheduler, workers=workers,
                                    time_limit=time_limit, groups=groups)
    summary = result.summary()
    if output_dir is not None:
        summary["output"] = [str(p) for p in result.write_gen_files(output_dir)]
    if as_json:
        print(json.dumps(summary))
        return 0
    for m in summary["modules"]:
        print(f"module {m['name']}: specifications {', '.join(m['specs'])}; local plant "
              f"{', '.join(m['plants'])}; {m['controlled_states']} states, {m['seconds']:.3f} s")
    verdict = "nonconflicting" if summary["nonconflicting"] else \
        f"conflicting: witness {' '.join(summary['witness']) or 'ε'}"
    print(f"{len(summary['modules'])} modules, {verdict}")
    print(f"controlled states {summary['controlled_states']}, transitions {summary['controlled_transitions']}; "
          f"module seconds {summary['module_seconds']:.3f}, wall {summary['seconds']:.3f} s")
    return 0

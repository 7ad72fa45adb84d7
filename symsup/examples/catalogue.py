"""Example models written as files, for the command line (``symsup example NAME DIR``).

Each example is a set of files a user can pass to ``symsup synth``, ``explain`` and ``dot`` as they are:

* ``small-factory``: Wonham's Small Factory, plants ``M1.gen M2.gen``, specifications ``BUF.gen BR.gen``
  (supC: 12 states, 24 transitions);
* ``manipulation4``: the seed's four-agent example (``plant_*.gen``, ``spec_*.gen``, ``manipulation4.cif``)
  with two minimal behaviours A: ``A_task.gen`` (the nominal task, admitted) and ``A_retry.gen`` (a third
  relocation of agent 4 after two failures, not admitted);
* ``dining-philosophers``: three philosophers ``P0.gen P1.gen P2.gen`` and their forks ``F0.gen F1.gen F2.gen``.
"""
from __future__ import annotations

from importlib import resources
from pathlib import Path
from collections.abc import Callable

from symsup.errors import InputError
from symsup.io.atomic import write_text_atomic
from symsup.io.gen import format_gen
from symsup.model.automaton import Automaton

GRASP = [f"{a}_{i}" for i in (1, 2, 3) for a in ("approach", "contact_made")]
TASK = GRASP + ["force_closure", "rotate", "reoriented"]
"""The seed's nominal task: agents 1–3 grasp, force closure, rotate until reoriented."""
RETRY = GRASP + ["approach_4", "contact_made_4"] + ["relocate_4", "misaligned_4", "realign_4",
                                                    "contact_made_4"] * 2 + ["relocate_4", "relocated_4"]
"""Agent 4 relocates, fails (``misaligned_4``) twice, and tries a third time."""


def sequence(name: str, word: list[str], flags: dict[str, bool]) -> Automaton:
    """The automaton of the single string ``word`` and its prefixes (the last state marked)."""
    return Automaton.build(name, {w: flags[w] for w in word},
                           [(f"s{i}", w, f"s{i + 1}") for i, w in enumerate(word)], "s0", [f"s{len(word)}"])


def _gen_files(automata: list[Automaton]) -> dict[str, str]:
    return {f"{a.name}.gen": format_gen(a) for a in automata}


def _small_factory() -> dict[str, str]:
    from symsup.examples.textbook import small_factory
    p = small_factory()
    return _gen_files(list(p.plants) + list(p.specs))


def _manipulation4() -> dict[str, str]:
    from symsup.examples.bundled import load_manipulation4
    data = resources.files("symsup.examples").joinpath("data")
    files = {f.name: f.read_text() for f in sorted(data.joinpath("manipulation4").iterdir(), key=lambda f: f.name)
             if f.name.endswith(".gen")}
    files["manipulation4.cif"] = data.joinpath("manipulation4.cif").read_text()
    flags = {e.name: e.controllable for e in load_manipulation4().events}
    files.update(_gen_files([sequence("A_task", TASK, flags), sequence("A_retry", RETRY, flags)]))
    return files


def _dining_philosophers() -> dict[str, str]:
    from symsup.examples.textbook import dining_philosophers
    return _gen_files(list(dining_philosophers(3).plants))


EXAMPLES: dict[str, tuple[str, Callable[[], dict[str, str]]]] = {
    "small-factory": ("Wonham's Small Factory: M1.gen M2.gen (plants), BUF.gen BR.gen (specifications)",
                      _small_factory),
    "manipulation4": ("the seed's four-agent example: plant_*.gen, spec_*.gen, manipulation4.cif, "
                      "A_task.gen, A_retry.gen", _manipulation4),
    "dining-philosophers": ("three dining philosophers: P0.gen P1.gen P2.gen, forks F0.gen F1.gen F2.gen",
                            _dining_philosophers),
}


def example_files(name: str) -> dict[str, str]:
    """The files of example ``name``: file name → text."""
    if name not in EXAMPLES:
        raise InputError(f"unknown example {name!r} (examples: {', '.join(EXAMPLES)})")
    return EXAMPLES[name][1]()


def write_example(name: str, directory: str | Path) -> list[Path]:
    """Write example ``name`` into ``directory`` (created if missing; files of the same name are replaced)
    and return the paths written."""
    files = example_files(name)
    out = Path(directory)
    if out.exists() and not out.is_dir():
        raise InputError(f"{directory}: not a directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{directory}: cannot create: {exc.strerror}") from None
    paths = [out / f for f in files]
    for path, text in zip(paths, files.values()):
        write_text_atomic(path, text)
    return paths

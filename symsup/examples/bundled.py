"""The seed's four-agent example bundled as data: one ``.gen`` file per component in
``symsup/examples/data/manipulation4/`` (``plant_*.gen``, ``spec_*.gen``), the demo's input.

The files are generated from :func:`symsup.examples.manipulation.manipulation_problem` by
``python -m symsup.examples.bundled`` and a test checks that they still agree.
"""
from __future__ import annotations

from importlib import resources
from pathlib import Path

from symsup.io.gen import parse_gen, write_gen
from symsup.model.problem import Problem

PACKAGE_DIR = "manipulation4"


def _files(prefix: str) -> list:
    root = resources.files("symsup.examples").joinpath("data", PACKAGE_DIR)
    return sorted((f for f in root.iterdir() if f.name.startswith(prefix) and f.name.endswith(".gen")),
                  key=lambda f: f.name)


def load_manipulation4() -> Problem:
    """The bundled four-agent plant and specifications."""
    plants = [parse_gen(f.read_text(), f.name) for f in _files("plant_")]
    flags = {e.name: e.controllable for a in plants for e in a.events}
    specs = [parse_gen(f.read_text(), f.name, flags) for f in _files("spec_")]
    return Problem(plants, specs)


def load_manipulation(agents: int = 4, lift_hold: bool = False) -> Problem:
    """The seed's manipulation problem for ``agents`` agents: the bundled files for four, else built by
    :func:`symsup.examples.manipulation.manipulation_problem`; with ``lift_hold`` also the simulated scenario's
    specification (v) LIFT_HOLD (:func:`symsup.examples.manipulation.lift_hold_spec`)."""
    from symsup.examples.manipulation import lift_hold_spec, manipulation_problem

    seed = load_manipulation4() if agents == 4 else manipulation_problem(agents)
    return Problem(seed.plants, list(seed.specs) + [lift_hold_spec(agents)]) if lift_hold else seed


def write_bundle(directory: Path) -> None:
    """(Re)generate the bundled files from the Python model."""
    from symsup.examples.manipulation import manipulation_problem
    problem = manipulation_problem(4)
    directory.mkdir(parents=True, exist_ok=True)
    for kind, comps in (("plant", problem.plants), ("spec", problem.specs)):
        for k, a in enumerate(comps):
            write_gen(a, directory / f"{kind}_{k:02d}_{a.name}.gen")


if __name__ == "__main__":
    write_bundle(Path(__file__).parent / "data" / PACKAGE_DIR)

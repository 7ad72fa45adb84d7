"""The mutation-testing tools (scripts/mutants_projects.py, scripts/mutants_report.py): the two runs'
configurations, the generated pyproject of the jaxsim run, the equivalents file and its staleness check."""
from __future__ import annotations

import sys
import tomllib
from pathlib import Path

SCRIPTS = Path(__file__).resolve().parents[2] / "scripts"
sys.path.insert(0, str(SCRIPTS))

import mutants_projects  # noqa: E402
import mutants_report  # noqa: E402


def test_two_runs_split_the_modules_and_the_jaxsim_run_overrides_only_its_keys():
    symsup, jaxsim = mutants_projects.projects()
    assert (symsup.name, jaxsim.name) == ("symsup", "jaxsim")
    assert all(m.startswith("symsup/") for m in symsup.config["only_mutate"])
    assert all(m.startswith("jaxsim/") for m in jaxsim.config["only_mutate"])
    assert not any(t.startswith("tests/jaxsim") for t in symsup.config["pytest_add_cli_args_test_selection"])
    assert symsup.config.get("process_isolation", "fork") == "fork"
    assert jaxsim.config["process_isolation"] == "forkserver"
    assert jaxsim.config["timeout_multiplier"] == symsup.config["timeout_multiplier"]  # inherited
    assert symsup.mutants != jaxsim.mutants


def test_generated_pyproject_holds_the_merged_table_and_the_rest_unchanged():
    _, jaxsim = mutants_projects.projects()
    text = mutants_projects._pyproject_with(jaxsim.config)
    data = tomllib.loads(text)
    assert data["tool"]["mutmut"] == jaxsim.config
    original = tomllib.loads((SCRIPTS.parent / "pyproject.toml").read_text())
    assert data["project"] == original["project"] and data["tool"]["pytest"] == original["tool"]["pytest"]
    assert mutants_projects._toml(['a"b', "c\\d"]) == '["a\\"b", "c\\\\d"]'
    assert (mutants_projects._toml(3.0), mutants_projects._toml(True)) == ("3.0", "true")


def test_equivalents_parse_and_a_renumbered_name_is_stale(tmp_path, monkeypatch):
    entries = mutants_report.equivalent()
    assert entries and all(line and reason for line, reason in entries.values())
    f = tmp_path / "eq.txt"
    f.write_text("# a comment | with | bars\n\nm.x__mutmut_1 | y = a | b | a bitwise or, kept whole\n")
    assert mutants_report.equivalent(f) == {"m.x__mutmut_1": ("y = a | b", "a bitwise or, kept whole")}
    diff = "--- a.py\n+++ a.py\n@@\n-    x = 1\n+    x = 2\n"
    monkeypatch.setattr(mutants_report, "_diff", lambda p, name: diff)
    assert mutants_report._still_that_mutant(None, "m", "x = 2")
    assert not mutants_report._still_that_mutant(None, "m", "x = 3")
    assert not mutants_report._still_that_mutant(None, "m", "a.py")  # the file header is not a mutated line

"""The seed's four-agent example: a nominal task A that supC admits and a relocation retry it cannot."""
from __future__ import annotations

import pytest
from explain_helpers import sequence

from symsup.examples.manipulation import manipulation_problem
from symsup.explain import Explainer
from symsup.explicit import synthesize as explicit_synthesize
from symsup.symbolic import synthesize as symbolic_synthesize

GRASP = [f"{a}_{i}" for i in (1, 2, 3) for a in ("approach", "contact_made")]
TASK = GRASP + ["force_closure", "rotate", "reoriented"]
RETRY = GRASP + ["approach_4", "contact_made_4"] + ["relocate_4", "misaligned_4", "realign_4",
                                                    "contact_made_4"] * 2 + ["relocate_4", "relocated_4"]


@pytest.fixture(scope="module")
def problem():
    return manipulation_problem(4)


def _answers(problem, sup):
    flags = {e.name: e.controllable for e in problem.events}
    ex = Explainer(problem, sup)
    return (ex.check_minimal([sequence("A_task", TASK, flags)]),
            ex.check_minimal([sequence("A_retry", RETRY, flags)]),
            ex.why_disabled("Contact.Contact.Contact.Contact.4.Loose.Idle.ok.ok.ok.2.0.Open", "relocate_4"))


def _check(answers):
    task, retry, why = answers
    assert task.admitted
    assert not retry.admitted and retry.counterexample == tuple(RETRY[:-1]) and retry.reason_kind == "disabled"
    assert retry.explanation.violation == {"event": "misaligned_4", "specifications": ["RELOC_4"]}
    assert why.kind == "violation" and why.trace.events == ("relocate_4",)
    assert dict(why.trace.states[1])["RELOC_4"] == "2*"


def test_symbolic(problem):
    _check(_answers(problem, symbolic_synthesize(problem)))


@pytest.mark.slow
def test_explicit_agrees(problem):
    a = _answers(problem, explicit_synthesize(problem))
    _check(a)
    assert a == _answers(problem, symbolic_synthesize(problem))


def test_three_agents_engines_agree():
    p = manipulation_problem(3)
    flags = {e.name: e.controllable for e in p.events}
    word = [f"{a}_{i}" for i in (1, 2) for a in ("approach", "contact_made")] + ["approach_3", "contact_made_3"] \
        + ["relocate_3", "misaligned_3", "realign_3", "contact_made_3"] * 3
    res = [Explainer(p, s).check_minimal([sequence("A", word, flags)])
           for s in (explicit_synthesize(p), symbolic_synthesize(p))]
    assert res[0] == res[1] and res[0].counterexample == tuple(word[:15])

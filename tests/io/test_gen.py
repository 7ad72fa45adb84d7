"""The .gen reader and writer: libFAUDES' token and XML formats, round trips with faudes, clean errors."""
from __future__ import annotations

import numpy as np
import pytest

from symsup import InputError
from symsup.examples.random_models import random_automaton
from symsup.explicit import equivalent
from symsup.io.gen import format_gen, parse_gen, read_gen, write_gen
from symsup.model.automaton import Automaton, Event

TOKEN = """% a comment
<Generator> "M1"
<Alphabet>
a +C+ "b" c +O+
</Alphabet>
<States>
idle "busy" s3#7 9
<Consecutive> 10 12 </Consecutive>
</States>
<TransRel>
idle a busy   % trailing comment
busy b idle
"busy" c 9
</TransRel>
<InitStates> idle </InitStates>
<MarkedStates> idle 11 </MarkedStates>
</Generator>
"""

XML = """<?xml version="1.0" encoding="ISO-8859-1" standalone="no"?>
<Generator name="M1" ftype="System">
<Alphabet>
<Event name="a"><Controllable/></Event>
<Event name="b"/>
</Alphabet>
<StateSet>
<State id="1" name="idle"><Initial/><Marked/></State>
<State id="2" name="busy"/>
<State id="5"/>
</StateSet>
<TransitionRelation>
<Transition x1="1" event="a" x2="2"/>
<Transition x1="2" event="b" x2="5"/>
</TransitionRelation>
</Generator>
"""


def test_token_format_features():
    a = parse_gen(TOKEN, "m.gen")
    assert a.name == "M1"
    assert a.event_names == ("a", "b", "c") and a.controllable == {"a"}
    assert a.states == ("idle", "busy", "s3", "9", "10", "11", "12")
    assert a.initial == 0 and {a.states[q] for q in a.marked} == {"idle", "11"}
    assert a.delta("c", "busy") == "9" and a.delta("b", "busy") == "idle"


def test_xml_format():
    a = parse_gen(XML, "m.gen")
    assert a.name == "M1" and a.controllable == {"a"} and a.states == ("idle", "busy", "5")
    assert a.delta("b", "busy") == "5" and a.marked == {0}


def test_plain_generator_takes_controllability_from_plants():
    text = '<Generator name="E"> <Alphabet> a b </Alphabet> <States> x </States> <TransRel> x a x </TransRel>' \
           ' <InitStates> x </InitStates> <MarkedStates/> </Generator>'
    assert parse_gen(text).controllable == frozenset()
    assert parse_gen(text, controllability={"a": True, "b": False}).controllable == {"a"}


@pytest.mark.parametrize("text, where, message", [
    ("<Generator>\n<Alphabet> a </Alphabet>\n<States> x </States>\n<TransRel>\nx a y\n</TransRel>\n"
     "<InitStates> x </InitStates></Generator>", ":5:", "undeclared state 'y'"),
    ("<Generator>\n<Alphabet> a </Alphabet>\n<States> x y </States>\n<TransRel>\nx a y\nx a x\n</TransRel>\n"
     "<InitStates> x </InitStates></Generator>", ":6:", "nondeterministic"),
    ("<Generator>\n<Alphabet> a </Alphabet>\n<States> x </States>\n<TransRel>\nx b x\n</TransRel>\n"
     "<InitStates> x </InitStates></Generator>", ":5:", "undeclared event 'b'"),
    ("<Generator>\n<Alphabet> a </Alphabet>\n<States> x </States>\n</Generator>", "bad.gen", "no initial state"),
    ("<Generator>\n<Alphabet> a \n", ":3:", "unexpected end of file"),
    ("<?xml version='1.0'?>\n<Generator>\n<Alphabet>\n</Generator>", ":4:", "malformed XML"),
])
def test_errors_name_file_and_line(text, where, message):
    with pytest.raises(InputError) as info:
        parse_gen(text, "bad.gen")
    assert message in str(info.value) and where in str(info.value) and str(info.value).startswith("bad.gen")


def test_missing_file_is_input_error(tmp_path):
    with pytest.raises(InputError, match="cannot read") as info:
        read_gen(tmp_path / "nope.gen")
    assert info.value.file == str(tmp_path / "nope.gen")


def test_read_errors_name_the_file_and_latin1_is_read(tmp_path):
    bad = tmp_path / "bad.gen"
    bad.write_text("<Generator>\n<Alphabet> a </Alphabet>\n<States> x </States>\n</Generator>")
    with pytest.raises(InputError, match="no initial state") as info:
        read_gen(bad)
    assert info.value.file == str(bad) and str(info.value).startswith(str(bad))
    latin = tmp_path / "latin.gen"
    latin.write_bytes('<Generator> "G\xe9" <Alphabet> a </Alphabet> <States> x </States> <TransRel> x a x '
                      '</TransRel> <InitStates> x </InitStates> <MarkedStates> </MarkedStates> </Generator>'
                      .encode("latin-1"))
    assert read_gen(latin).name == "G\xe9"


def _random(seed: int):
    rng = np.random.default_rng(seed)
    events = [Event(f"e{k}", bool(rng.random() < 0.5)) for k in range(int(rng.integers(1, 6)))]
    return random_automaton(rng, f"A{seed}", events, int(rng.integers(1, 9)), 0.5, 0.4)


@pytest.mark.parametrize("seed", range(25))
def test_round_trip_through_our_writer(seed, tmp_path):
    a = _random(seed)
    write_gen(a, tmp_path / "a.gen")
    b = read_gen(tmp_path / "a.gen")
    assert b.states == a.states and b.events == a.events and b.marked == a.marked
    assert equivalent(a, b) and set(a.transitions) == set(b.transitions)


@pytest.mark.parametrize("seed", range(25))
def test_round_trip_with_libfaudes_both_formats(seed, tmp_path):
    import faudes  # a declared test dependency
    from symsup.io.faudes_bridge import to_faudes
    a = _random(seed)
    # faudes → our reader, token and XML formats
    g = to_faudes(a)
    g.Write(str(tmp_path / "w.gen"))
    g.XWrite(str(tmp_path / "x.gen"))
    for f in ("w.gen", "x.gen"):
        b = read_gen(tmp_path / f)
        assert b.controllable == a.controllable and equivalent(a, b)
    # our writer → faudes reader
    write_gen(a, tmp_path / "ours.gen")
    h = faudes.System(str(tmp_path / "ours.gen"))
    assert h.Size() == a.num_states and h.TransRelSize() == a.num_transitions
    assert {h.EventName(e) for e in h.ControllableEvents()} == a.controllable
    assert equivalent(a, read_gen_from_faudes(h, tmp_path))


def read_gen_from_faudes(g, tmp_path):
    g.Write(str(tmp_path / "again.gen"))
    return read_gen(tmp_path / "again.gen")


def test_writer_output_is_stable_text():
    a = parse_gen(TOKEN)
    text = format_gen(a)
    assert text.startswith('<Generator name="M1" ftype="System">') and '"a" +C+' in text
    assert parse_gen(text).states == a.states


def test_writer_text_exactly():
    """libFAUDES' token layout, line by line; a state name that is not a symbol is written as its index."""
    a = Automaton.build("A", {"go": True, "u": False}, [("x y", "go", "z"), ("z", "u", "x y")], "x y", ["z"],
                        states=["x y", "z"])
    assert format_gen(a).split("\n") == [
        '<Generator name="A" ftype="System">', "", "<Alphabet>", '"go" +C+', '"u"', "</Alphabet>", "",
        "<States>", "1", '"z"', "</States>", "", "<TransRel>", '1 "go" "z"', '"z" "u" 1', "</TransRel>", "",
        "<InitStates>", "1", "</InitStates>", "", "<MarkedStates>", '"z"', "</MarkedStates>", "", "</Generator>", ""]
    with pytest.raises(InputError, match="event name 'a b' cannot be written to a .gen file"):
        format_gen(Automaton.build("B", {"a b": True}, [], "0", ["0"]))


XML_PLAIN = """<?xml version="1.0" encoding="ISO-8859-1"?>
<Generator{name}{ftype}>
<Alphabet>
<Event name="a"/>
<Event name="b"/>
</Alphabet>
<StateSet>
<State id="1" name="s\u00e9"><Initial/><Marked/></State>
<State id="2"/>
</StateSet>
<TransitionRelation>
<Transition x1="1" event="a" x2="2"/>
<Transition x1="2" event="b" x2="1"/>
</TransitionRelation>
</Generator>
"""


def test_xml_name_and_controllability():
    """A plain XML Generator takes its name (default "Generator") and, having no flags, controllability from
    the caller; a System declares its own (no <Controllable/>: uncontrollable, whatever the caller says). The
    text is read as already decoded, whatever encoding its declaration names."""
    plain = parse_gen(XML_PLAIN.format(name="", ftype=""), "p.gen", {"a": True})
    assert plain.name == "Generator" and plain.controllable == {"a"}
    assert plain.states[plain.initial] == "s\u00e9" and len(plain.states) == 2 and plain.num_transitions == 2
    named = parse_gen(XML_PLAIN.format(name=' name="G1"', ftype=' ftype="System"'), "s.gen", {"a": True})
    assert named.name == "G1" and named.controllable == set()
    assert parse_gen(XML_PLAIN.format(name="", ftype=""), "p.gen").controllable == set()
    undeclared = XML_PLAIN.format(name="", ftype="").split("\n", 1)[1]  # XML by its sections, no declaration
    assert parse_gen(undeclared, "p.gen", {"a": True}).controllable == {"a"}


@pytest.mark.parametrize("edit, message, line", [
    (('<State id="2"/>', '<State name="y"/>'), "<State> without id=", 9),
    (('<State id="2"/>', '<State id="two"/>'), "bad state id 'two'", 9),
    (('x2="1"/>', 'x2="7"/>'), "transition on undeclared state id 7", 13),
    (('<Event name="b"/>', "<Event/>"), "<Event> without name=", 5),
    (('<Transition x1="1" event="a"', '<Transition event="a"'), "<Transition> without x1=", 12),
    (('x1="2" event="b" x2="1"/>', 'x1="2" event="b"/>'), "<Transition> without x2=", 13),
    (('x1="2" event="b" x2="1"/>', 'x1="2" x2="1"/>'), "<Transition> without event=", 13),
    (("<Initial/>", ""), "no initial state", None),
    (('<State id="2"/>', '<State id="1"/>'), "state index 1 declared twice", 9),
])
def test_xml_errors_name_file_and_line(edit, message, line):
    text = XML_PLAIN.format(name="", ftype="").replace(*edit)
    with pytest.raises(InputError) as info:
        parse_gen(text, "bad.gen")
    assert (info.value.message, info.value.file, info.value.line) == (message, "bad.gen", line)
    assert str(info.value).startswith(f"bad.gen:{line}" if line else "bad.gen")


def test_xml_states_section_and_truncation():
    """libFAUDES also writes the state section as <States>; a document cut short is malformed at its end
    (line and column)."""
    text = XML_PLAIN.format(name="", ftype="").replace("StateSet>", "States>")
    assert len(parse_gen(text, "s.gen").states) == 2
    cut = XML_PLAIN.format(name="", ftype="").rsplit("</Generator>", 1)[0]
    with pytest.raises(InputError) as info:
        parse_gen(cut, "cut.gen")
    assert info.value.message.startswith("malformed XML") and (info.value.line, info.value.column) == (15, 1)
    with pytest.raises(InputError) as info:
        parse_gen(text.replace('<Event name="a"/>', '<Event name="a"/ >'), "m.gen")
    assert (info.value.line, info.value.column) == (4, 17)


def test_read_gen_passes_controllability(tmp_path):
    path = tmp_path / "plain.gen"
    path.write_text(XML_PLAIN.format(name="", ftype=""), encoding="latin-1")
    assert read_gen(path, {"b": True}).controllable == {"b"}


TOKEN_PLAIN = """<Generator name="G7" ftype="System">
<Alphabet>
"a" +C+
</Alphabet>
<States>
"x#1" "a#b#2" 3
</States>
<TransRel>
"x" "a" "a#b"
2 "a" 3
</TransRel>
<InitStates> "x" </InitStates>
<MarkedStates> 3 </MarkedStates>
</Generator>
"""


def test_token_format_attributes_and_state_indices():
    """The name and kind come from <Generator>'s attributes; states are "name#index" (split at the last #),
    bare indices name unnamed states; a transition may refer to either."""
    a = parse_gen(TOKEN_PLAIN, "t.gen")
    assert a.name == "G7" and a.controllable == {"a"}
    assert a.states == ("x", "a#b", "3") and set(a.transitions) == {(0, 0, 1), (1, 0, 2)}
    assert a.states[a.initial] == "x" and [a.states[q] for q in a.marked] == ["3"]


@pytest.mark.parametrize("edit, message, line", [
    (('"x" "a" "a#b"', '"x" "a" "a#b <'), "unexpected character '\"'", 9),
    (('2 "a" 3', '2 "a" 7'), "undeclared state index 7", 10),
    (('"a#b#2"', '"#2"'), "bad state token '#2'", 6),
    (('"a#b#2"', '"ab#"'), "bad state token 'ab#'", 6),
    (('<Generator name="G7" ftype="System">', '<Alphabet>'), "expected <Generator>, found 'Alphabet'", 1),
    (('<Generator name="G7" ftype="System">', '"G7"'), "expected <Generator>, found 'G7'", 1),
    (('<Generator name="G7" ftype="System">', '<Foo>'), "expected <Generator>, found 'Foo'", 1),
])
def test_token_errors_name_file_and_line(edit, message, line):
    with pytest.raises(InputError) as info:
        parse_gen(TOKEN_PLAIN.replace(*edit), "bad.gen")
    assert (info.value.message, info.value.file, info.value.line) == (message, "bad.gen", line)


def test_unexpected_end_of_file_names_the_last_line():
    with pytest.raises(InputError) as info:
        parse_gen("<Generator>\n<Alphabet> a \n\n", "cut.gen")
    assert (info.value.message, info.value.file, info.value.line) == ("unexpected end of file", "cut.gen", 4)


def test_xml_flags_and_foreign_elements():
    """A plain Generator with <Controllable/> flags takes them (not the caller's controllability); elements in
    places the format does not give them (an <Info> block holding events, states, flags and a nested
    <Generator>) are ignored."""
    flagged = XML_PLAIN.format(name="", ftype="").replace('<Event name="a"/>',
                                                          '<Event name="a"><Controllable/></Event>')
    assert parse_gen(flagged, "f.gen", {"b": True}).controllable == {"a"}
    foreign = XML_PLAIN.format(name=' name="G"', ftype="").replace(
        "<Alphabet>", '<Info><Generator name="inner"/><Event name="z"/><State id="9"/><Initial/><Marked/>'
        '<Controllable/></Info>\n<Alphabet>', 1)
    a, b = parse_gen(foreign, "x.gen"), parse_gen(XML_PLAIN.format(name=' name="G"', ftype=""), "x.gen")
    assert (a.name, a.events, a.states, a.initial, a.marked, a.transitions) == (
        b.name, b.events, b.states, b.initial, b.marked, b.transitions)


def test_token_format_defaults_ranges_and_section_errors():
    """A <Generator> without attributes is named "Generator" (or by the word after it) and, without flags, is
    plain: the caller's controllability applies; with ftype="System" only the +C+ flags do.
    <Consecutive> a b </Consecutive> declares unnamed states a..b."""
    body = ("<Alphabet> a b +C+ </Alphabet>\n<States> <Consecutive> 1 3 </Consecutive> </States>\n"
            "<TransRel> 1 a 2 2 b 3 </TransRel>\n<InitStates> 1 </InitStates>\n<MarkedStates> 3 </MarkedStates>\n"
            "</Generator>\n")
    unflagged = body.replace(" +C+", "")
    plain = parse_gen("<Generator>\n" + unflagged, "p.gen", {"a": True})
    assert plain.name == "Generator" and plain.controllable == {"a"} and plain.states == ("1", "2", "3")
    assert parse_gen("<Generator> G9\n" + unflagged, "p.gen").name == "G9"
    assert parse_gen('<Generator ftype="System">\n' + unflagged, "s.gen", {"a": True}).controllable == set()
    assert parse_gen('<Generator ftype="System">\n' + body, "s.gen", {"a": True}).controllable == {"b"}
    cases = [("<States> <Consecutive> 1 3 </Consecutive> </States>", "<States> 1 2 3 </Alphabet>",
              "expected </States>, found </Alphabet>", 3),
             ("<Consecutive> 1 3 </Consecutive>", "<Consecutive> 1 x </Consecutive>",
              "malformed <Consecutive> range", 3),
             ("<Consecutive> 1 3 </Consecutive>", "<Consecutive> x 3 </Consecutive>",
              "malformed <Consecutive> range", 3),
             ("<Consecutive> 1 3 </Consecutive>", "<Consecutive> 1 3 4", "malformed <Consecutive> range", 3),
             ("<Consecutive> 1 3 </Consecutive>", "<Foo> 1 2 3", "unexpected <Foo> in <States>", 3),
             ("<Consecutive> 1 3 </Consecutive>", "<Foo/> 1 2 3", "unexpected <Foo> in <States>", 3),
             ("<Consecutive> 1 3 </Consecutive>", "1 2 3 </Consecutive>", "expected </States>, found </Consecutive>",
              3),
             ("<Alphabet> a b +C+ </Alphabet>", "<Alphabet> a b +C+ a </Alphabet>", "event 'a' declared twice", 2)]
    for old, new, message, line in cases:
        with pytest.raises(InputError) as info:
            parse_gen(("<Generator>\n" + body).replace(old, new), "bad.gen")
        assert info.value.file == "bad.gen" and info.value.line == line, (new, info.value)
        assert info.value.message == message
    # a range keeps its indices: states 5..7, and a transition by index
    ranged = parse_gen("<Generator>\n<Alphabet> a </Alphabet>\n<States> <Consecutive> 5 7 </Consecutive> </States>\n"
                       "<TransRel> 5 a 7 </TransRel>\n<InitStates> 5 </InitStates>\n</Generator>", "r.gen")
    assert ranged.states == ("5", "6", "7") and ranged.transitions == ((0, 0, 2),)
    with pytest.raises(InputError, match="unexpected end of file"):
        parse_gen("<Generator>", "e.gen")


def test_token_format_flags_and_remaining_errors():
    """+c+ declares an event uncontrollable (so the file is typed and the caller's map is ignored); flags inside
    a transition row are skipped; the remaining errors name their cause, file and line."""
    base = ("<Generator>\n<Alphabet> a +c+ b </Alphabet>\n<States> x y </States>\n<TransRel> x a y +X+ </TransRel>\n"
            "<InitStates> x </InitStates>\n</Generator>")
    a = parse_gen(base, "f.gen", {"a": True, "b": True})
    assert a.controllable == set() and a.transitions == ((0, 0, 1),)
    for old, new, message, line in [
            ("</Generator>", "</Alphabet>", "expected </Generator>, found </Alphabet>", 6),
            ("<InitStates>", '"stray" <InitStates>', "unexpected token 'stray'", 5),
            ("<Alphabet> a +c+ b", "<Alphabet> +C+ a b", "flag +C+ before any event", 2),
            ("<States> x y </States>", "<States> x y\nx </States>", "state 'x' declared twice", 4)]:
        with pytest.raises(InputError) as info:
            parse_gen(base.replace(old, new), "bad.gen")
        assert (info.value.message, info.value.file, info.value.line) == (message, "bad.gen", line), new


TOKEN_BASE = ("<Generator>\n<Alphabet> a b </Alphabet>\n<States> x y </States>\n<TransRel>\nx a y\ny b x\n</TransRel>\n"
              "<InitStates> x </InitStates>\n<MarkedStates> y </MarkedStates>\n</Generator>\n")


@pytest.mark.parametrize("old, new, message, line", [
    ("y b x\n", "y b\n", "incomplete transition (expected source, event, target)", 6),
    ("<InitStates> x </InitStates>", "<InitStates> x\ny </InitStates>",
     "more than one initial state (only deterministic automata are supported)", 9),
    ("</Generator>\n", "</Generator>\n\n<Generator>\n", "unexpected content after </Generator>: 'Generator'", 12),
    ("</Generator>\n", "</Generator>\nstray\n", "unexpected content after </Generator>: 'stray'", 11),
    ("<States> x y </States>", "<States> x y 2 <Consecutive> 1 3 </Consecutive> </States>",
     "state index 2 declared twice", 3),
    ("<States> x y </States>",
     "<States> x y\n\n<Consecutive> 3 4 </Consecutive> <Consecutive>\n2 3 </Consecutive> </States>",
     "state index 2 declared twice", 6),
])
def test_token_structure_errors_name_cause_file_and_line(old, new, message, line):
    """The structural errors of the token format, each with its exact cause, the file and the line of the token
    at fault (for a <Consecutive> range: the line of its first bound)."""
    with pytest.raises(InputError) as info:
        parse_gen(TOKEN_BASE.replace(old, new), "bad.gen")
    assert (info.value.message, info.value.file, info.value.line) == (message, "bad.gen", line)


def test_default_file_name_in_errors():
    with pytest.raises(InputError) as info:
        parse_gen("<Alphabet>")
    assert info.value.file == "<string>" and str(info.value).startswith("<string>:1:")


def test_token_format_skips_attribute_sections_and_flags():
    """Sections of other generator types (nested, with empty tags and words) are skipped, balanced, wherever
    they stand; flags in <States>/<InitStates>/<MarkedStates> are skipped; a repeated identical transition is one
    transition (its line number is not mistaken for a target)."""
    plain = parse_gen(TOKEN_BASE, "p.gen")
    skipped = TOKEN_BASE.replace(
        "<States>", "<StateAttributes> <Attr> x <Flag/> </Attr> <Attr> 1 </Attr> </StateAttributes>\n<States>").replace(
        "</Generator>", "<Global> <Info> y </Info> </Global>\n</Generator>").replace(
        "<InitStates> x", "<InitStates> x +I+").replace("<MarkedStates> y", "<MarkedStates> +M+ y").replace(
        "<States> x y", "<States> +S+ x y +S+")
    a = parse_gen(skipped, "s.gen")
    assert (a.events, a.states, a.initial, a.marked, a.transitions) == (
        plain.events, plain.states, plain.initial, plain.marked, plain.transitions)
    # twelve lines of identical transitions: the duplicate on a line > the target's index is still a duplicate
    repeated = TOKEN_BASE.replace("y b x\n", "y b x\n" + "\n" * 10 + "y b x\n")
    assert parse_gen(repeated, "r.gen").transitions == plain.transitions


def test_xml_detected_by_declaration_or_by_its_sections():
    """A document is XML when it starts (after white space) with an XML declaration, or when it holds a
    <StateSet> or <TransitionRelation> section; otherwise it is the token format."""
    a = parse_gen(XML, "m.gen")
    for text in ["\n  " + XML, XML.split("\n", 1)[1]]:
        b = parse_gen(text, "m.gen")
        assert (b.events, b.states, b.initial, b.marked, b.transitions) == (
            a.events, a.states, a.initial, a.marked, a.transitions)
    no_sections = ' \n<?xml version="1.0"?>\n<Generator name="G"><Alphabet/></Generator>'
    with pytest.raises(InputError) as info:
        parse_gen(no_sections, "x.gen")
    assert info.value.message == "no initial state"
    # the lines skipped before the declaration still count: errors name the line of the file
    for text, line in [("\n\n" + XML.replace('id="5"', 'id="five"'), 12),
                       ("\n\n" + XML.replace('<Event name="b"/>', "<Event/>"), 7),
                       ("\n\n" + XML.replace('x2="5"/>', 'x2="6"/>'), 16),
                       ("\n\n" + XML.replace("</Alphabet>", "</Alphabe>"), 8),
                       (XML.split("\n", 1)[1].replace('id="5"', 'id="five"'), 9)]:  # no declaration: as written
        with pytest.raises(InputError) as info:
            parse_gen(text, "x.gen")
        assert (info.value.file, info.value.line) == ("x.gen", line), (info.value, text)


def test_xml_root_must_be_a_generator():
    with pytest.raises(InputError) as info:
        parse_gen(XML.replace("<Generator", "<System").replace("</Generator>", "</System>"), "r.gen")
    assert (info.value.message, info.value.file, info.value.line) == ("expected <Generator>, found <System>",
                                                                       "r.gen", 2)

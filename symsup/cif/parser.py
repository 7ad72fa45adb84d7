"""The CIF parser: lark's LALR parser over ``cif.lark`` (ESCET's grammar, rule for rule), syntax errors as
:class:`InputError` with file, line and column."""
from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import lark

from symsup.errors import InputError

GRAMMAR = Path(__file__).with_name("cif.lark")


@lru_cache(maxsize=1)
def _parser() -> lark.Lark:
    return lark.Lark(GRAMMAR.read_text(), start="specification", parser="lalr", keep_all_tokens=True,
                     propagate_positions=True, maybe_placeholders=False, lexer="basic", cache=True)


def parse_tree(text: str, file: str | None = None) -> lark.Tree:
    """The full parse tree of a CIF specification; raises InputError on a lexical or syntax error."""
    bad = next((i for i, ch in enumerate(text) if ord(ch) > 127), None)
    if bad is not None:
        line = text.count("\n", 0, bad) + 1
        col = bad - (text.rfind("\n", 0, bad) + 1) + 1
        raise InputError(f"syntax error: non-ASCII character {text[bad]!r}", file, line, col)
    try:
        return _parser().parse(text)
    except lark.exceptions.UnexpectedToken as exc:
        tok = exc.token
        what = "end of file" if tok.type == "$END" else repr(str(tok))
        raise InputError(f"syntax error: unexpected {what}", file, exc.line if exc.line > 0 else None,
                         exc.column if exc.column > 0 else None) from None
    except lark.exceptions.UnexpectedCharacters as exc:
        assert exc.pos_in_stream is not None  # the lexer's position of the character
        raise InputError(f"syntax error: unexpected character {text[exc.pos_in_stream]!r}", file, exc.line,
                         exc.column) from None
    except lark.exceptions.UnexpectedEOF:
        raise InputError("syntax error: unexpected end of file", file,
                         text.count("\n") + 1, None) from None

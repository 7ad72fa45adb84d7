"""From lark parse trees to :mod:`symsup.cif.ast`: keeps the supported subset, rejects the rest as
``unsupported: <construct>`` at the construct's position. Annotations and I/O declarations are ignored (as
ESCET's data-based synthesis does)."""
from __future__ import annotations

from typing import Any

from lark import Token, Tree

from symsup.cif import ast
from symsup.cif.parser import parse_tree
from symsup.errors import InputError

_IGNORED = {"annos", "opt_annos", "opt_double_annos"}
_SEPARATORS = {",", ";"}
_FUNCTIONS = {"min", "max", "abs"}


def parse_specification(text: str, file: str) -> ast.Specification:
    """Parse and build one CIF file (imports are not followed here)."""
    return _Builder(file, text).specification(parse_tree(text, file))


class _Builder:
    def __init__(self, file: str, text: str) -> None:
        self.file = file
        self.text = text

    # -- helpers ------------------------------------------------------------------------------------------------
    def pos(self, node: Any) -> ast.Pos:
        if isinstance(node, Token):
            return ast.Pos(self.file, node.line, node.column)
        if isinstance(node, Tree):
            if not node.meta.empty:
                return ast.Pos(self.file, node.meta.line, node.meta.column)
            for c in node.children:
                p = self.pos(c)
                if p.line is not None:
                    return p
        return ast.Pos(self.file, None, None)

    def unsupported(self, what: str, node: Any) -> InputError:
        p = self.pos(node)
        return InputError(f"unsupported: {what}", p.file, p.line, p.column)

    @staticmethod
    def kids(t: Tree) -> list:
        return [c for c in t.children if not (isinstance(c, Tree) and c.data in _IGNORED)]

    @staticmethod
    def flat(t: Tree) -> list:
        """Items of a left-recursive list rule, separators dropped."""
        out: list = []
        stack = [t]
        while stack:
            node = stack.pop()
            for c in reversed(node.children):
                if isinstance(c, Tree) and c.data == t.data:
                    stack.append(c)
            for c in node.children:
                if isinstance(c, Tree) and c.data == t.data:
                    continue
                if isinstance(c, Token) and str(c) in _SEPARATORS:
                    continue
                out.append(c)
        # the stack walk above visits outer nodes first; items of inner nodes come first in the source
        return sorted(out, key=lambda n: (_start(n),))

    @staticmethod
    def ident(t: Any) -> str:
        tok = t.children[0] if isinstance(t, Tree) else t
        return str(tok).lstrip("$")

    # -- specification and groups -------------------------------------------------------------------------------
    def specification(self, t: Tree) -> ast.Specification:
        body = next(c for c in t.children if isinstance(c, Tree) and c.data == "group_body")
        annos = next((c for c in t.children if isinstance(c, Tree) and c.data == "opt_double_annos"), None)
        start = annos.meta.end_pos if annos is not None and not annos.meta.empty else 0
        return ast.Specification(self.file, self.text, self.group_body(body, top=True), start)

    def group_body(self, t: Tree, top: bool = False) -> tuple:
        decls: list = []
        namespace = None
        for gd in self.flat(t.children[0]):
            k = self.kids(gd)
            if isinstance(k[0], Token) and str(k[0]) == "namespace":
                if not top:
                    raise self.unsupported("namespace declaration inside a group", k[0])
                if namespace is not None or decls:
                    raise InputError("a namespace declaration must come first in its file, and only once",
                                     self.file, k[0].line, k[0].column)
                namespace = (str(k[1]), self.pos(k[0]))
                continue
            decls.extend(self.group_decl(gd))
        if namespace is not None:  # ``namespace a.b;``: the same as groups a and b around the rest of the file
            out = tuple(decls)
            for part in reversed(namespace[0].split(".")):
                out = (ast.Group(part.lstrip("$"), out, namespace[1]),)
            return out
        return tuple(decls)

    def group_decl(self, t: Tree) -> list:
        k = self.kids(t)
        head = k[0]
        if isinstance(head, Tree) and head.data == "decl":
            return self.decl(head)
        h = str(head) if isinstance(head, Token) else None
        if h == "import":
            out = []
            for st in self.flat(k[1]):
                tok = st.children[0]
                out.append(ast.Import(_unquote(str(tok)), self.pos(tok), tok.start_pos, tok.end_pos))
            return out
        if h == "func":
            return [self.function(k)]
        if isinstance(head, Tree) and head.data == "identifier" and len(k) > 1 and str(k[1]) == ":" \
                and isinstance(k[2], Tree) and k[2].data == "name":
            args = self.flat_exprs(k[3])
            return [ast.Instantiation(self.ident(head), self.name(k[2]), args, self.pos(head))]
        if h == "group":
            if str(k[1]) == "def":
                group_params = self.comp_def_parms(k[3])
                return [ast.Group(self.ident(k[2]), self.group_body(k[5]), self.pos(head), group_params)]
            return [ast.Group(self.ident(k[1]), self.group_body(k[3]), self.pos(head))]
        # automata: [opt_sup_kind] "automaton" [def] name [params] ":" body "end" | sup_kind [def] ...
        kind = None
        i = 0
        if isinstance(k[0], Tree) and k[0].data in ("opt_sup_kind", "sup_kind"):
            sk = k[0] if k[0].data == "sup_kind" else (k[0].children[0] if k[0].children else None)
            kind = str(sk.children[0]) if sk is not None else None
            i = 1
        if i < len(k) and isinstance(k[i], Token) and str(k[i]) == "automaton":
            i += 1
        if kind is None:
            raise self.unsupported("automaton without a supervisory kind (plant or requirement)", t)
        params = None
        if isinstance(k[i], Token) and str(k[i]) == "def":
            params = self.comp_def_parms(k[i + 2])
            name_t, body = k[i + 1], k[i + 4]
        else:
            name_t, body = k[i], k[i + 2]
        decls, locs = self.automaton_body(body)
        return [ast.Automaton(self.ident(name_t), kind, decls, locs, self.pos(t), params)]

    # -- internal functions -------------------------------------------------------------------------------------
    def function(self, k: list) -> ast.FuncDecl:
        """``func T f(params): locals statements end``; external functions are unsupported."""
        rets = tuple(self.type(x) for x in self.flat(k[1]) if isinstance(x, Tree) and x.data == "type") \
            if k[1].data == "types" else (self.type(k[1]),)
        params: list = []
        if len(k[3].children) > 2:
            for pd in self.flat(k[3].children[1]):
                pk = self.kids(pd)
                ty = self.type(pk[0])
                params += [(ty, self.ident(i)) for i in self.flat(pk[1])]
        body = k[5]
        if isinstance(body.children[0], Tree) and body.children[0].data == "string_token":
            raise self.unsupported("external function", body.children[0])
        local_vars: list = []
        stack = [body.children[0]]
        decls: list = []
        while stack:  # func_var_decls is left recursive: (func_var_decls, [annos], type, func_var_decl, ";")
            node = stack.pop()
            if not node.children:
                continue
            stack.append(node.children[0])
            rest = [c for c in self.kids(node)[1:] if isinstance(c, Tree)]
            decls.append((rest[0], rest[1]))
        for ty_t, vd in reversed(decls):
            ty = self.type(ty_t)
            items = self.flat(vd)
            j = 0
            while j < len(items):
                if j + 1 < len(items) and isinstance(items[j + 1], Token) and str(items[j + 1]) == "=":
                    local_vars.append((ty, self.ident(items[j]), self.expr(items[j + 2])))
                    j += 3
                else:
                    local_vars.append((ty, self.ident(items[j]), None))
                    j += 1
        return ast.FuncDecl(self.ident(k[2]), rets, tuple(params), tuple(local_vars),
                            self.statements(body.children[1]), self.pos(k[0]))

    def statements(self, t: Tree) -> tuple:
        return tuple(self.statement(st) for st in self.flat(t))

    def statement(self, t: Tree) -> Any:
        k = t.children
        p = self.pos(t)
        head = k[0]
        if isinstance(head, Tree):  # addressables := expressions
            targets = []
            for a in self.flat(head):
                if len(a.children) != 1 or not isinstance(a.children[0], Tree) or a.children[0].data != "name":
                    raise self.unsupported("partial or tuple assignment in a function", a)
                targets.append(ast.NameRef(self.name(a.children[0]), self.pos(a)))
            return ast.FAssign(tuple(targets), self.flat_exprs(k[2]), p)
        h = str(head)
        if h in ("break", "continue"):
            return ast.FJump(h, p)
        if h == "return":
            return ast.FReturn(self.flat_exprs(k[1]), p)
        if h == "while":
            return ast.FWhile(self.flat_exprs(k[1]), self.statements(k[3]), p)
        branches = [(self.flat_exprs(k[1]), self.statements(k[3]))]
        elifs: list = []
        node = k[4]
        while node.children:  # opt_elif_func_stats: (opt_elif_func_stats, "elif", expressions, ":", statements)
            elifs.append((self.flat_exprs(node.children[2]), self.statements(node.children[4])))
            node = node.children[0]
        branches += reversed(elifs)
        otherwise = self.statements(k[5].children[1]) if k[5].children else ()
        return ast.FIf(tuple(branches), otherwise, p)

    def comp_def_parms(self, t: Tree) -> tuple:
        if len(t.children) == 2:
            return ()
        params: list[ast.Param] = []
        for d in self.flat(t.children[1]):
            k = self.kids(d)
            head = k[0]
            if isinstance(head, Token) and str(head) == "location":
                params += [ast.Param("location", self.ident(i), pos=self.pos(i)) for i in self.flat(k[1])]
            elif isinstance(head, Token) and str(head) == "alg":
                ty = self.type(k[1])
                params += [ast.Param("alg", self.ident(i), type=ty, pos=self.pos(i)) for i in self.flat(k[2])]
            elif isinstance(head, Tree) and head.data == "name":
                params += [ast.Param("component", self.ident(i), type_name=self.name(head), pos=self.pos(i))
                           for i in self.flat(k[1])]
            else:
                ctrl = self.controllability(head)
                rest = [c for c in k if isinstance(c, Tree) and c.data in ("event_type", "event_param_ids")]
                # a channel parameter (with its data type) and the flags !, ?, ~ (what the body may do with
                # the event) are accepted; the argument's own declaration decides how it is used
                for ep in self.flat(rest[-1]):
                    params.append(ast.Param("event", self.ident(ep.children[0]), controllable=ctrl,
                                            pos=self.pos(ep)))
        return tuple(params)

    def controllability(self, t: Any) -> bool | None:
        if isinstance(t, Tree) and t.data == "opt_controllability":
            if not t.children:
                return None
            t = t.children[0]
        if isinstance(t, Tree) and t.data == "controllability":
            return str(t.children[0]) == "controllable"
        return None

    # -- declarations -------------------------------------------------------------------------------------------
    def decl(self, t: Tree) -> list:
        k = self.kids(t)
        head = k[0]
        h = str(head) if isinstance(head, Token) else None
        if h == "type":
            return [ast.TypeDecl(self.ident(td[0]), self.type(td[1]), self.pos(td[0]))
                    for td in _pairs(self.flat(k[1]), 3)]
        if h == "enum":
            lits = tuple(str(a.children[-1]).lstrip("$") for a in self.flat(k[3]))
            return [ast.EnumDecl(self.ident(k[1]), lits, self.pos(head))]
        if h == "const":
            ty = self.type(k[1])
            return [ast.ConstDecl(self.ident(d[0]), ty, self.expr(d[2]), self.pos(d[0]))
                    for d in _pairs(self.flat(k[2]), 3)]
        if h == "alg":
            ty = self.type(k[1])
            items = self.flat(k[2])
            out, j = [], 0
            while j < len(items):
                if j + 1 < len(items) and isinstance(items[j + 1], Token) and str(items[j + 1]) == "=":
                    out.append(ast.AlgDecl(self.ident(items[j]), ty, self.expr(items[j + 2]), self.pos(items[j])))
                    j += 3
                else:  # defined by equations (resolve.py checks that they exist)
                    out.append(ast.AlgDecl(self.ident(items[j]), ty, None, self.pos(items[j])))
                    j += 1
            return out
        if h == "input":
            ty = self.type(k[1])
            return [ast.InputDecl(self.ident(i), ty, self.pos(i)) for i in self.flat(k[2])]
        if h == "equation":
            return self.equations(k[1])
        if h == "cont":
            raise self.unsupported("continuous variable", head)
        if h in ("initial", "marked"):
            return [ast.Predicates(h, self.flat_exprs(k[1]), self.pos(head))]
        if isinstance(head, Tree) and head.data == "invariant_decls":
            return list(self.invariant_decls(head))
        if isinstance(head, Tree) and head.data == "io_decl":
            return []
        # events
        ctrl = self.controllability(head)
        ev_type = next((c for c in k if isinstance(c, Tree) and c.data == "event_type"), None)
        ids = next(c for c in k if isinstance(c, Tree) and c.data == "identifiers")
        if ctrl is None:
            raise self.unsupported("event without controllability (declare it controllable or uncontrollable)",
                                   t)
        data = None
        if ev_type is not None and isinstance(ev_type.children[0], Tree):
            data = self.type(ev_type.children[0])
        return [ast.EventDecl(self.ident(i), ctrl, self.pos(i), ev_type is not None, data) for i in self.flat(ids)]

    def invariant_decls(self, t: Tree) -> list:
        k = self.kids(t)
        first = k[0]
        sk = first if first.data == "sup_kind" else (first.children[0] if first.children else None)
        if sk is None:
            raise self.unsupported("invariant without a supervisory kind (plant or requirement)", t)
        kind = str(sk.children[0])
        invs = next(c for c in k if isinstance(c, Tree) and c.data == "invariants")
        out = []
        for inv in self.flat(invs):
            ik = inv.children
            if len(ik) >= 2 and isinstance(ik[1], Token) and str(ik[1]) == ":":
                ik = ik[2:]  # named invariant: the name is not used
            p = self.pos(inv)
            if len(ik) == 1:
                out.append(ast.Invariant(kind, self.expr(ik[0]), (), p))
            elif str(ik[1]) == "needs":
                events: tuple[ast.NameRef, ...]
                if ik[0].data == "name":
                    events = (ast.NameRef(self.name(ik[0]), self.pos(ik[0])),)
                else:
                    events = tuple(self.name_ref(e) for e in self.flat_exprs_raw(ik[0].children[1]))
                out.append(ast.Invariant(kind, self.expr(ik[2]), events, p))
            else:  # disables
                if ik[2].data == "name":
                    events = (ast.NameRef(self.name(ik[2]), self.pos(ik[2])),)
                else:
                    events = tuple(ast.NameRef(self.name(n), self.pos(n)) for n in self.flat(ik[2].children[1]))
                e = self.expr(ik[0])
                out.append(ast.Invariant(kind, ast.Unary("not", e, e.pos), events, p))
        return out

    def name_ref(self, t: Tree) -> ast.NameRef:
        e = self.expr(t)
        if not isinstance(e, ast.NameRef):
            raise self.unsupported("event set with non-name elements", t)
        return e

    # -- automata -----------------------------------------------------------------------------------------------
    def automaton_body(self, t: Tree) -> tuple[tuple, tuple]:
        decls: list = []
        for ad in self.flat(t.children[0]):
            k = self.kids(ad)
            head = k[0]
            if isinstance(head, Tree) and head.data == "decl":
                decls.extend(self.decl(head))
                continue
            h = str(head)
            if h in ("alphabet", "monitor"):
                evs = None if len(k) == 2 else tuple(ast.NameRef(self.name(n), self.pos(n)) for n in self.flat(k[1]))
                if h == "alphabet" and evs is None:
                    evs = ()
                decls.append(ast.EventSet(h, evs, self.pos(head)))
            else:  # disc
                ty = self.type(k[1])
                for dd in self.flat(k[2]):
                    dk = dd.children
                    name, p = self.ident(dk[0]), self.pos(dk[0])
                    init: tuple[ast.Expr, ...] | None
                    if len(dk) == 1:
                        init = None
                    elif str(dk[1]) == "=":
                        init = (self.expr(dk[2]),)
                    elif str(dk[2]) == "any":
                        init = ()
                    else:
                        init = self.flat_exprs(dk[3])
                    decls.append(ast.DiscDecl(name, ty, init, p))
        locs = tuple(self.location(loc) for loc in self.flat(t.children[1]))
        return tuple(decls), locs

    def location(self, t: Tree) -> ast.Location:
        k = self.kids(t)
        name = self.ident(k[1]) if len(k) > 1 and isinstance(k[1], Tree) and k[1].data == "identifier" else None
        initial = marked = None
        invs: list = []
        edges: list = []
        eqs: list = []
        elems = k[-1]
        if isinstance(elems, Tree) and elems.data == "location_elements":
            for el in self.flat(elems):
                ek = self.kids(el)
                head = ek[0]
                h = str(head) if isinstance(head, Token) else None
                if h in ("initial", "marked"):
                    preds = () if len(ek) == 2 else self.flat_exprs(ek[1])
                    if h == "initial":
                        initial = (initial or ()) + preds
                    else:
                        marked = (marked or ()) + preds
                elif isinstance(head, Tree) and head.data == "invariant_decls":
                    invs.extend(self.invariant_decls(head))
                elif h == "edge":
                    edges.append(self.edge(ek))
                elif h == "urgent":
                    raise self.unsupported("urgent location", head)
                else:
                    eqs.extend(self.equations(ek[1]))
        return ast.Location(name, initial, marked, tuple(invs), tuple(edges), self.pos(t), tuple(eqs))

    def equations(self, t: Tree) -> list:
        """``x = e`` equations (of algebraic variables); ``x' = e`` defines a derivative: unsupported."""
        out = []
        for eq in self.flat(t):
            ek = eq.children
            if str(ek[1]) == "'":
                raise self.unsupported("derivative equation (continuous variable)", eq)
            out.append(ast.Equation(self.ident(ek[0]), self.expr(ek[2]), self.pos(ek[0])))
        return out

    def edge(self, ek: list) -> ast.Edge:
        core = ek[1]
        target = self.ident(ek[3]) if len(ek) == 5 else None
        ck = core.children
        if isinstance(ck[0], Token):
            raise self.unsupported("edge without events (tau)" if str(ck[0]) != "now" else "urgent edge", core)
        events, comms, sent = [], [], []
        for ev in self.flat(ck[0]):
            ec = ev.children
            if isinstance(ec[0], Token) and str(ec[0]) == "tau":
                raise self.unsupported("tau event", ec[0])
            events.append(ast.NameRef(self.name(ec[0]), self.pos(ec[0])))
            comms.append(str(ec[1]) if len(ec) > 1 else None)
            sent.append(self.expr(ec[2]) if len(ec) > 2 else None)
        guards = () if not ck[1].children else self.flat_exprs(ck[1].children[1])
        if ck[2].children:
            raise self.unsupported("urgent edge (now)", ck[2])
        updates: list = []
        if ck[3].children:
            for u in self.flat(ck[3].children[1]):
                uk = u.children
                if isinstance(uk[0], Token):
                    raise self.unsupported("conditional update (if update)", uk[0])
                addr = uk[0]
                if len(addr.children) != 1 or not isinstance(addr.children[0], Tree) \
                        or addr.children[0].data != "name":
                    raise self.unsupported("multi-assignment or partial variable assignment", addr)
                n = addr.children[0]
                updates.append(ast.Assign(ast.NameRef(self.name(n), self.pos(n)), self.expr(uk[2]), self.pos(u)))
        if not any(comms):
            comms, sent = [], []
        return ast.Edge(tuple(events), guards, tuple(updates), target, self.pos(ek[0]), tuple(comms), tuple(sent))

    # -- types --------------------------------------------------------------------------------------------------
    def type(self, t: Tree) -> ast.TypeSyn:
        k = t.children
        head = k[0]
        p = self.pos(t)
        if isinstance(head, Tree) and head.data == "name":
            return ast.NamedTypeSyn(self.name(head), p)
        h = str(head)
        if h == "bool":
            return ast.BoolTypeSyn(p)
        if h == "int":
            if len(k) == 1:
                return ast.IntTypeSyn(None, None, p)
            return ast.IntTypeSyn(self.expr(k[2]), self.expr(k[4]), p)
        if h == "list" and len(k) == 5:
            return ast.ListTypeSyn(self.expr(k[2]), self.type(k[4]), p)
        names = {"real": "real type", "string": "string type", "list": "list type", "set": "set type",
                 "dict": "dictionary type", "tuple": "tuple type", "func": "function type",
                 "dist": "distribution type"}
        raise self.unsupported(names.get(h, f"type {h}"), t)

    # -- names and expressions ----------------------------------------------------------------------------------
    def name(self, t: Tree) -> str:
        tok = t.children[0]
        if isinstance(tok, Tree):
            tok = tok.children[0]
        s = str(tok)
        return ".".join(part.lstrip("$") for part in s.split(".")) if not s.startswith(("^", ".")) \
            else s[0] + ".".join(part.lstrip("$") for part in s[1:].split("."))

    def flat_exprs_raw(self, t: Tree) -> list:
        return self.flat(t) if t.data == "expressions" else [c for c in t.children if isinstance(c, Tree)
                                                             and c.data == "expressions"]

    def flat_exprs(self, t: Tree) -> tuple:
        if t.data == "comp_inst_args":
            return () if len(t.children) == 2 else self.flat_exprs(t.children[1])
        return tuple(self.expr(e) for e in self.flat(t))

    def expr(self, t: Any) -> ast.Expr:
        while True:
            if isinstance(t, Tree) and t.data in ("expression", "or_expression", "and_expression",
                                                   "compare_expression", "add_expression", "mul_expression") \
                    and len(t.children) == 1:
                t = t.children[0]
                continue
            break
        d = t.data
        k = t.children
        p = self.pos(t)
        if d in ("expression", "or_expression", "and_expression", "compare_expression", "add_expression",
                 "mul_expression"):
            op = str(k[1])
            if op in ("sub", "/"):
                raise self.unsupported("real division" if op == "/" else "subset operator", k[1])
            return ast.Binary(op, self.expr(k[0]), self.expr(k[2]), self.pos(k[1]))
        if d == "unary_expression":
            if len(k) == 1:
                return self.expr(k[0])
            if str(k[0]) == "sample":
                raise self.unsupported("sample (stochastics)", k[0])
            return ast.Unary(str(k[0]), self.expr(k[1]), p)
        if d == "func_expression":
            if len(k) == 1:
                return self.expr(k[0])
            if isinstance(k[0], Tree) and k[0].data == "std_lib_function":
                fn = str(k[0].children[0])
                if fn not in _FUNCTIONS:
                    raise self.unsupported(f"standard library function {fn}", k[0])
                args = () if len(k) == 3 else self.flat_exprs(k[2])
                return ast.Call(fn, args, p)
            if str(k[1]) == "(":
                args = () if len(k) == 3 else self.flat_exprs(k[2])
                return ast.FuncCall(self.expr(k[0]), args, self.pos(k[1]))
            if len(k) == 4:
                return ast.Index(self.expr(k[0]), self.expr(k[2]), self.pos(k[1]))
            raise self.unsupported("list slice", k[1])
        if d == "expression_factor":
            head = k[0]
            if isinstance(head, Tree):
                if head.data == "name":
                    if len(k) == 2:
                        raise self.unsupported("derivative", k[1])
                    return ast.NameRef(self.name(head), p)
                if head.data == "non_empty_set_expression":
                    return ast.SetLit(self.flat_exprs(head.children[1]), p)
                if head.data == "string_token":
                    raise self.unsupported("string", head)
                raise self.unsupported(head.data, head)
            h = str(head)
            if h in ("true", "false"):
                return ast.BoolLit(h == "true", p)
            if head.type == "NUMBERTK":
                return ast.IntLit(int(h), p)
            if head.type == "REALTK":
                raise self.unsupported("real number", head)
            if h == "(":
                if len(k) == 3:
                    return self.expr(k[1])
                raise self.unsupported("tuple", head)
            if h == "[":
                return ast.ListLit(() if len(k) == 2 else self.flat_exprs(k[1]), p)
            if h == "if":
                branches = [(self.flat_exprs(k[1]), self.expr(k[3]))]
                elifs = k[4]
                parts = [c for c in self.flat(elifs) if isinstance(c, Tree)] if elifs.children else []
                for j in range(0, len(parts), 2):
                    branches.append((self.flat_exprs(parts[j]), self.expr(parts[j + 1])))
                return ast.IfExpr(tuple(branches), self.expr(k[6]), p)
            if h == "switch":
                body = k[3].children
                cases: list = []
                otherwise = None
                if isinstance(body[0], Tree):
                    parts = [c for c in self.flat(body[0]) if isinstance(c, Tree)]
                    cases = [(self.expr(parts[j]), self.expr(parts[j + 1])) for j in range(0, len(parts), 2)]
                    if len(body) == 3:
                        otherwise = self.expr(body[2])
                else:
                    otherwise = self.expr(body[1])
                return ast.Switch(self.expr(k[1]), tuple(cases), otherwise, p)
            if h == "?":
                return ast.Received(p)
            what = {"time": "time", "{": "set or dictionary literal", "<": "cast",
                    "self": "self"}.get(h, h)
            raise self.unsupported(what, head)
        raise self.unsupported(d.replace("_", " "), t)


def _start(n: Any) -> int:
    if isinstance(n, Token):
        assert n.start_pos is not None  # the lexer positions every token
        return n.start_pos
    if not n.meta.empty:
        return n.meta.start_pos
    return min((_start(c) for c in n.children), default=0)


def _pairs(items: list, size: int) -> list:
    return [items[j:j + size] for j in range(0, len(items), size)]


def _unquote(s: str) -> str:
    body = s[1:-1]
    out, j = [], 0
    while j < len(body):
        if body[j] == "\\" and j + 1 < len(body):
            out.append({"n": "\n", "t": "\t"}.get(body[j + 1], body[j + 1]))
            j += 2
        else:
            out.append(body[j])
            j += 1
    return "".join(out)

"""Parsing .grammar files with lark (LALR) into the syntax tree of ``ast``."""

from __future__ import annotations

import difflib
import functools
from pathlib import Path

from lark import Lark, Token, Transformer, v_args
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from reefcli.grammar import ast
from reefcli.grammar.errors import GrammarError, located

_TURTLE = {"+", "-", "&", "^", "\\", "/"}
MAX_NESTING = 100  # levels of the syntax tree: "1+1+...+1" of thousands of terms is no shape
MAX_SOURCE = 256 * 1024  # characters of a grammar file
MAX_EXPRESSION = 1000  # characters of one expression in a species file


def _check_nesting(path: str, source: str, tree) -> None:
    """Refuse a syntax tree deeper than MAX_NESTING before anything recurses over it (the
    tree is walked with a stack of its own)."""
    from lark import Tree

    stack = [(tree, 1)]
    while stack:
        node, depth = stack.pop()
        if depth > MAX_NESTING:
            meta = node.meta
            raise located(path, source, getattr(meta, "line", 1), getattr(meta, "column", 1),
                          f"nested more than {MAX_NESTING} levels deep (operators and "
                          f"brackets); split it into parameters")
        stack += [(c, depth + 1) for c in node.children if isinstance(c, Tree)]


@functools.cache
def _lark() -> Lark:
    text = (Path(__file__).with_name("reef.lark")).read_text(encoding="utf-8")
    return Lark(text, parser="lalr", propagate_positions=True, maybe_placeholders=True,
                start=["start", "expr"])


def _pos(meta_or_token) -> ast.Pos:
    return ast.Pos(getattr(meta_or_token, "line", 0) or 0,
                   getattr(meta_or_token, "column", 0) or 0)


def _binary(op: str):
    def build(self, meta, children):
        return ast.BinOp(op, children[0], children[1], _pos(meta))

    return build


@v_args(meta=True)
class _Build(Transformer):
    def number(self, meta, children):
        return ast.Num(float(children[0]), _pos(meta))

    def string(self, meta, children):
        return ast.Str(str(children[0])[1:-1], _pos(meta))

    def var(self, meta, children):
        return ast.Var(str(children[0]), _pos(meta))

    def func(self, meta, children):
        name, *args = children
        return ast.Func(str(name), tuple(a for a in args if a is not None), _pos(meta))

    def list_(self, meta, children):
        return ast.List(tuple(c for c in children if c is not None), _pos(meta))

    def arg(self, meta, children):
        name, value = children
        return ast.Arg(str(name) if name is not None else None, value)

    add, sub, mul, div, mod, pow = (_binary(o) for o in ("+", "-", "*", "/", "%", "**"))
    lt, le, gt, ge, eq, ne = (_binary(o) for o in ("<", "<=", ">", ">=", "==", "!="))
    and_, or_ = _binary("and"), _binary("or")

    def neg(self, meta, children):
        return ast.Unary("neg", children[0], _pos(meta))

    def not_(self, meta, children):
        return ast.Unary("not", children[0], _pos(meta))

    def symbol(self, meta, children):
        return children[0]

    def arguments(self, meta, children):
        return tuple(a for a in children if a is not None)

    def call(self, meta, children):
        label, symbol, args = children
        name = str(symbol)
        return ast.Call(name, args or (), str(label)[:-1] if label is not None else None,
                        _pos(symbol if isinstance(symbol, Token) else meta))

    def word(self, meta, children):
        return tuple(children)

    def branch(self, meta, children):
        return ast.Branch(children[0], _pos(meta))

    def repeat(self, meta, children):
        var, count, word = children
        return ast.Repeat(str(var), count, word, _pos(meta))

    def weight(self, meta, children):
        return children[0]

    def alternative(self, meta, children):
        return ast.Alternative(children[0], children[1])

    def formals(self, meta, children):
        return tuple(str(c) for c in children)

    def rule(self, meta, children):
        name, formals, condition, *alternatives = children
        return ast.Rule(str(name), formals or (), condition, tuple(alternatives), _pos(meta))

    def param(self, meta, children):
        return ast.Param(str(children[0]), children[1], _pos(meta))

    def axiom(self, meta, children):
        return ("axiom", children[0], _pos(meta))

    def budget_item(self, meta, children):
        return (str(children[0]), children[1], _pos(meta))

    def budget(self, meta, children):
        return ("budget", children)

    def header(self, meta, children):
        return ("header", str(children[0]), _pos(meta))

    def start(self, meta, children):
        return children


def _syntax_error(path: str, source: str, exc: UnexpectedInput) -> GrammarError:
    if isinstance(exc, UnexpectedEOF):
        lines = source.splitlines() or [""]
        return located(path, source, len(lines), len(lines[-1]) + 1,
                       "unexpected end of file (a statement must end with ';')")
    if isinstance(exc, UnexpectedCharacters):
        char = source[exc.pos_in_stream] if exc.pos_in_stream < len(source) else "?"
        return located(path, source, exc.line, exc.column, f"unexpected character {char!r}")
    assert isinstance(exc, UnexpectedToken)
    token = exc.token
    shown = "end of file" if token.type == "$END" else repr(str(token))
    expected = sorted(_readable(t) for t in exc.expected)
    hint = f"; expected {', '.join(expected[:8])}" if expected else ""
    return located(path, source, token.line, token.column, f"unexpected {shown}{hint}")


def _readable(terminal: str) -> str:
    names = {"SEMICOLON": "';'", "LPAR": "'('", "RPAR": "')'", "COMMA": "','",
             "NAME": "a name", "NUMBER": "a number", "LSQB": "'['", "RSQB": "']'",
             "EQUAL": "'='", "LBRACE": "'{'", "RBRACE": "'}'", "__ANON_0": "'->'",
             "AMPERSAND": "'&'", "BACKSLASH": "'\\'", "CIRCUMFLEX": "'^'", "MINUS": "'-'",
             "PLUS": "'+'", "SLASH": "'/'", "STRING": "a string", "LABEL": "a label",
             "VBAR": "'|'", "AT": "'@'", "COLON": "':'"}
    return names.get(terminal, terminal.lower())


def parse(source: str, path: str = "<grammar>") -> ast.Program:
    """Parse grammar text; syntax errors become GrammarError with path:line:column."""
    if len(source) > MAX_SOURCE:
        raise GrammarError(f"{path}: {len(source):,} characters; a grammar file has at most "
                           f"{MAX_SOURCE:,}")
    try:
        tree = _lark().parse(source, start="start")
    except UnexpectedInput as exc:
        raise _syntax_error(path, source, exc) from None
    _check_nesting(path, source, tree)
    items = _Build().transform(tree)
    (_, name, _hpos), *statements = items
    program = ast.Program(name=name, path=path, source=source)
    axioms = 0
    for st in statements:
        if isinstance(st, ast.Param):
            if any(p.name == st.name for p in program.params):
                raise located(path, source, st.pos.line, st.pos.column,
                              f"parameter {st.name!r} is defined twice")
            program.params.append(st)
        elif isinstance(st, ast.Rule):
            program.rules.setdefault(st.name, []).append(st)
        elif st[0] == "axiom":
            axioms += 1
            if axioms > 1:
                raise located(path, source, st[2].line, st[2].column, "a second axiom")
            program.axiom = st[1]
        elif st[0] == "budget":
            for key, value, pos in st[1]:
                program.budget[key] = value
                program.budget_pos[key] = pos
    if axioms == 0:
        raise GrammarError(f"{path}: no axiom (add a line such as 'axiom Body;')")
    return program


def parse_expression(source: str, path: str) -> ast.Expr:
    """One expression (a species file may give a shape parameter as one, e.g. a draw)."""
    if len(source) > MAX_EXPRESSION:
        raise GrammarError(f"{path}: an expression of {len(source):,} characters; expected at "
                           f"most {MAX_EXPRESSION:,}")
    try:
        tree = _lark().parse(source, start="expr")
    except UnexpectedInput as exc:
        raise _syntax_error(path, source, exc) from None
    _check_nesting(path, source, tree)
    return _Build().transform(tree)


def suggest(name: str, known) -> str:
    close = difflib.get_close_matches(name, list(known), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def is_turtle(symbol: str) -> bool:
    return symbol in _TURTLE

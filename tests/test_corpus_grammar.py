"""The corpus, grammars: mutated grammar files and generated expressions load and expand,
or fail with a GrammarError at their file, line and column; never another exception, and
never unbounded time or memory (tests/corpus)."""

from __future__ import annotations

import numpy as np
import pytest
from corpus.support import FILES, examples
from hypothesis import given
from hypothesis import strategies as st

from reefcli.data import data_dir
from reefcli.errors import ReefError

pytestmark = pytest.mark.filterwarnings("ignore:Generating overly large repr")
GRAMMARS = sorted(p.stem for p in data_dir("grammars").glob("*.grammar"))
TEXT = {n: (data_dir("grammars") / f"{n}.grammar").read_text() for n in GRAMMARS}
INDIVIDUAL = {"radius": 0.3, "vigor": 0.7, "age": 4, "seed": 11}


def build(path, display=None) -> None:
    """Load, expand and interpret one individual, as decode does."""
    from reefcli.grammar.expand import load_grammar
    from reefcli.grammar.turtle import Turtle

    grammar = load_grammar(path, display)
    rng = np.random.default_rng(5)
    word = grammar.expand(grammar.scope(INDIVIDUAL, rng=rng))
    Turtle(rng, grammar.program.path, grammar.program.source).run(word)


TOKENS = ["(", ")", "[", "]", "{", "}", ";", ",", "=", "->", "|", ":", "**", "*", "/", "-",
          "9**9**9", "1e308", "1/0", "-1", "0", "1e6", "radius", "nope", "repeat k in 1e9 ",
          "segments = 100000", "rings = 0", "integer(0, 1e9)", "\n", "#", "'", '"', "@", "\0",
          "budget { elements = 1e12; }", "rule X -> X X;", "axiom X;", "F(1, 1, 1)"]


@st.composite
def mutated_grammar(draw) -> tuple[str, str]:
    name = draw(st.sampled_from(GRAMMARS))
    text = TEXT[name]
    for _ in range(draw(st.integers(1, 3))):
        at = draw(st.integers(0, len(text)))
        how = draw(st.sampled_from(["insert", "delete", "replace number", "duplicate"]))
        if how == "insert":
            text = text[:at] + draw(st.sampled_from(TOKENS)) + text[at:]
        elif how == "delete":
            text = text[:at] + text[at + draw(st.integers(1, 40)):]
        elif how == "replace number":
            import re

            numbers = list(re.finditer(r"\d+(\.\d+)?", text))
            if numbers:
                m = draw(st.sampled_from(numbers))
                text = text[:m.start()] + draw(st.sampled_from(
                    ["0", "-3", "1e9", "100000", "2.5", "1e-9", "9**9**9", "(1/0)"])) + \
                    text[m.end():]
        else:
            end = min(len(text), at + draw(st.integers(1, 200)))
            text = text[:end] + text[at:end] + text[end:]
    return name, text


@examples(ci=40, full=1000)
@given(mutated_grammar())
def test_mutated_grammar_files(tmp_path_factory, case):
    name, text = case
    path = tmp_path_factory.mktemp("g") / f"{name}.grammar"
    path.write_text(text, encoding="utf-8")
    try:
        build(path)
    except ReefError as exc:
        assert str(path) in str(exc), str(exc)


def _expressions():
    leaves = st.one_of(st.sampled_from(["radius", "vigor", "age", "seed", "pi", "true", "nope",
                                        "1e308", "0", "-0", "1e-308", "9", "'text'"]),
                       st.floats(allow_nan=False, allow_infinity=False).map(repr),
                       st.integers(-10**6, 10**6).map(str))

    def extend(inner):
        ops = st.sampled_from(["+", "-", "*", "/", "%", "**", "<", "==", "and", "or"])
        funcs = st.sampled_from(["uniform", "normal", "chance", "integer", "sin", "sqrt",
                                 "exp", "log", "floor", "min", "clamp", "lerp", "nope"])
        return st.one_of(
            st.tuples(inner, ops, inner).map(lambda t: f"({t[0]} {t[1]} {t[2]})"),
            st.tuples(funcs, st.lists(inner, max_size=4)).map(
                lambda t: f"{t[0]}({', '.join(t[1])})"),
            inner.map(lambda e: f"-{e}"), inner.map(lambda e: f"not {e}"),
            st.lists(inner, max_size=3).map(lambda xs: f"[{', '.join(xs)}]"))

    return st.recursive(leaves, extend, max_leaves=12)


@examples(ci=80, full=2000)
@given(_expressions(), st.sampled_from(["stems", "stem_length", "angle", "orders"]))
def test_generated_shape_expressions(tmp_path_factory, expression, field):
    """An expression in a species file's shape section: its errors name the species file and
    the field; its value, whatever it is, is checked before it builds anything."""
    import yaml

    from reefcli.decode.build import decode_one
    from reefcli.decode.shape import resolve_shape
    from reefcli.grammar.expand import load_grammar
    from reefcli.species.load import load_species

    doc = yaml.safe_load((data_dir("species") / "acropora_cervicornis.yaml").read_text())
    doc["shape"][field] = f"= {expression}"
    path = tmp_path_factory.mktemp("sp") / "acropora_cervicornis.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    try:
        shape = resolve_shape(load_species(path), path,
                              {"branching": load_grammar(data_dir("grammars") /
                                                         "branching.grammar")})
        decode_one(shape, {"id": 3, "radius": 0.4, "vigor": 0.9, "age": 5}, seed=2)
    except ReefError as exc:
        assert str(path) in str(exc), str(exc)


REGRESSIONS = sorted((FILES / "grammars").glob("*.grammar"))


@pytest.mark.parametrize("path", REGRESSIONS, ids=lambda p: p.name)
def test_regression_grammars(tmp_path, path):
    """tests/corpus/files/grammars/<grammar>--<case>.grammar: its first line says what the
    message must contain."""
    expect = path.read_text().splitlines()[0].removeprefix("# expect:").strip()
    target = tmp_path / f"{path.name.split('--')[0]}.grammar"
    target.write_text(path.read_text())
    with pytest.raises(ReefError) as err:
        build(target)
    assert str(target) in str(err.value) and expect in str(err.value), str(err.value)

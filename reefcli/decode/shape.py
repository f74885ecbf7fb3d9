"""A species' ``shape`` section: which grammar builds it and the values of that grammar's
parameters. A value may be a number, a list, a string, or an expression of the grammar
language in a string prefixed with '=' (e.g. ``arms: "= integer(12, 19)"``), drawn per
individual from its own generator."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from reefcli.errors import ReefError
from reefcli.grammar.expand import Grammar, load_grammar
from reefcli.grammar.expressions import Compiler
from reefcli.grammar.parser import parse_expression, suggest
from reefcli.species.schema import Species


@dataclass
class Shape:
    species: Species
    grammar: Grammar
    values: dict  # param -> constant or compiled expression (callable on the scope)
    source: str = ""  # the species file, for messages

    def overrides(self, scope: dict) -> dict:
        return {k: (v(scope) if callable(v) else v) for k, v in self.values.items()}


class FieldCompiler(Compiler):
    """Compiles a species file's '= expression': its errors name the file, its line and the
    field, with the column inside the expression (not a line of the grammar it feeds)."""

    def __init__(self, program, where: str, text: str):
        super().__init__(program)
        self.where, self.text = where, text

    def error(self, pos, message: str):
        return ReefError(f"{self.where}: {message} (in '={self.text}', at column "
                         f"{pos.column})")


def _field_lines(source: Path) -> dict[str, int]:
    """The line of each key of the file's ``shape`` section (for messages)."""
    import yaml

    from reefcli.io.yamlfile import _node_at, load_yaml_mapping

    try:
        _data, root = load_yaml_mapping(source)
    except ReefError:
        return {}
    node, found = _node_at(root, ("shape",))
    if not found or not isinstance(node, yaml.MappingNode):
        return {}
    return {key.value: key.start_mark.line + 1 for key, _value in node.value}


def _check_constant(where: str, value, default) -> None:
    """A constant takes the kind of value its grammar parameter's default is: text or a list
    where the default is one, else a finite number within the expressions' range."""
    from reefcli.grammar import ast
    from reefcli.grammar.expressions import LARGEST

    if isinstance(default, ast.Str):
        if not isinstance(value, str):
            raise ReefError(f"{where}: expected text (got {value!r})")
    elif isinstance(default, ast.List):
        if not isinstance(value, list) or not all(
                isinstance(v, int | float) and not isinstance(v, bool) for v in value):
            raise ReefError(f"{where}: expected a list of numbers (got {value!r:.60})")
    elif isinstance(value, bool) or not isinstance(value, int | float):
        raise ReefError(f"{where}: expected a number or an '= expression' "
                        f"(got {value!r:.60})")
    elif not abs(value) <= LARGEST:
        raise ReefError(f"{where}: expected a number within +-{LARGEST:g} (got {value!r})")


def grammar_files(folder: Path) -> dict[str, Path]:
    return {p.stem: p for p in sorted(folder.glob("*.grammar"))}


def resolve_shape(species: Species, source: Path, grammars: dict[str, Grammar]) -> Shape:
    section = dict(species.shape)
    where = f"{source}: shape"
    name = section.pop("grammar", None)
    if name is None:
        raise ReefError(f"{where}.grammar: required (one of {', '.join(sorted(grammars))})")
    if not isinstance(name, str):
        raise ReefError(f"{where}.grammar: expected a grammar name, one of "
                        f"{', '.join(sorted(grammars))} (got {name!r:.60})")
    if name not in grammars:
        raise ReefError(f"{where}.grammar: unknown grammar {name!r}{suggest(name, grammars)}; "
                        f"known: {', '.join(sorted(grammars))}")
    grammar = grammars[name]
    known = grammar.param_names()
    values = {}
    lines = _field_lines(source) if source.is_file() else {}
    defaults = {p.name: p.default for p in grammar.program.params}
    for key, value in section.items():
        line = f"{source}:{lines[key]}" if key in lines else str(source)
        if key not in known:
            raise ReefError(f"{where}.{key}: not a parameter of grammar {name!r}"
                            f"{suggest(key, known)}; its parameters: {', '.join(known)}")
        if isinstance(value, str) and value.startswith("="):
            expr = parse_expression(value[1:], f"{line}: shape.{key}")
            values[key] = FieldCompiler(grammar.program, f"{line}: shape.{key}",
                                        value[1:]).compile(expr)
        else:
            _check_constant(f"{line}: shape.{key}", value, defaults[key])
            values[key] = value
    return Shape(species, grammar, values, str(source))


def load_grammars(folder: Path) -> dict[str, Grammar]:

    return {name: load_grammar(path) for name, path in grammar_files(folder).items()}

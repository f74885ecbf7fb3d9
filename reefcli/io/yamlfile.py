"""YAML input files validated by pydantic models, with errors that name the file and line.

Files are data: parsed with ``yaml.safe_load`` semantics (SafeLoader), never executed.
"""

from __future__ import annotations

import difflib
import re
import typing
from pathlib import Path
from typing import Any, TypeVar

import yaml
from pydantic import BaseModel, ValidationError

from reefcli.errors import ReefError

M = TypeVar("M", bound=BaseModel)


def _node_at(root: yaml.Node | None, loc: tuple) -> tuple[yaml.Node | None, bool]:
    """The deepest YAML node along ``loc``; the flag says whether the full path was found."""
    node = root
    for part in loc:
        if isinstance(node, yaml.MappingNode):
            for key, value in node.value:
                if key.value == str(part):
                    node = value
                    break
            else:
                return node, False
        elif isinstance(node, yaml.SequenceNode) and isinstance(part, int):
            if part >= len(node.value):
                return node, False
            node = node.value[part]
        else:
            return node, False
    return node, True


def _key_node(root: yaml.Node | None, loc: tuple) -> yaml.Node | None:
    """The node of the mapping key at the end of ``loc`` (for unknown keys)."""
    parent, found = _node_at(root, loc[:-1])
    if found and isinstance(parent, yaml.MappingNode):
        for key, _value in parent.value:
            if key.value == str(loc[-1]):
                return key
    return None


def _model_at(model: type[BaseModel], loc: tuple) -> type[BaseModel] | None:
    """The pydantic model class that owns the fields at ``loc`` (dicts and lists skipped)."""
    current: Any = model
    for part in loc:
        if not (isinstance(current, type) and issubclass(current, BaseModel)):
            return None
        field = current.model_fields.get(str(part))
        if field is None:
            return None
        current = _unwrap(field.annotation)
    return current if isinstance(current, type) and issubclass(current, BaseModel) else None


def _unwrap(annotation: Any) -> Any:
    """The model inside Optional[...] / Annotated[...] / list[...]; else the annotation itself."""
    for arg in (typing.get_args(annotation) or ()):
        if isinstance(arg, type) and issubclass(arg, BaseModel):
            return arg
    return annotation


_CONSTRAINT_WORDS = {
    "greater_than": ("must be >", "gt"),
    "greater_than_equal": ("must be >=", "ge"),
    "less_than": ("must be <", "lt"),
    "less_than_equal": ("must be <=", "le"),
}


def describe_error(err: dict, model: type[BaseModel]) -> str:
    """One pydantic error as 'field: what is wrong (got X)'."""
    kind = err["type"]
    loc = tuple(err["loc"])
    got = err.get("input")
    ctx = err.get("ctx") or {}
    if kind in _CONSTRAINT_WORDS:
        words, key = _CONSTRAINT_WORDS[kind]
        text = f"{words} {ctx.get(key):g} (got {got!r})"
    elif kind == "extra_forbidden":
        owner = _model_at(model, loc[:-1])
        allowed = sorted(owner.model_fields) if owner else []
        close = difflib.get_close_matches(str(loc[-1]), allowed, n=1)
        text = (f"unknown key; did you mean {close[0]!r}?" if close
                else f"unknown key (expected one of {', '.join(allowed)})")
    elif kind == "missing":
        text = "required field is missing"
    elif kind in ("float_parsing", "float_type"):
        text = f"expected a number (got {got!r})"
    elif kind in ("int_parsing", "int_type", "int_from_float"):
        text = f"expected a whole number (got {got!r})"
    elif kind == "finite_number":
        text = f"expected a finite number (got {got!r})"
    elif kind == "bool_type":
        text = f"expected true or false (got {got!r})"
    elif kind in ("string_type",):
        text = f"expected text (got {got!r})"
    elif kind in ("dict_type", "model_type", "model_attributes_type"):
        text = f"expected a mapping of keys (got {got!r})"
    elif kind == "literal_error":
        text = f"expected {ctx.get('expected')} (got {got!r})"
    elif kind == "value_error":
        text = str(ctx.get("error", err["msg"]))
    else:
        text = f"{err['msg'][:1].lower()}{err['msg'][1:]} (got {got!r})"
    field = ".".join(str(p) for p in loc) or "(top level)"
    return f"{field}: {text}"


class _SafeLoader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
    """The safe loader (libyaml's where PyYAML has it), reading ``1e-3`` as a number as YAML
    1.2 does (1.1 wants ``1.0e-3`` and would hand the model the text)."""


_SafeLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."))

MAX_DIGITS = 30  # an integer longer than this is no setting (and Python refuses 4300 digits)


MAX_BYTES = 4 * 2**20  # a species or site file is a page of settings, not data
MAX_DEPTH = 32  # nesting of mappings and lists
MAX_NODES = 100_000  # values once every alias is expanded


def read_regular_text(path: Path, max_bytes: int = MAX_BYTES) -> str:
    """A regular file's text: a directory, device or FIFO is named as such, and a file over
    ``max_bytes`` is refused before it is read."""
    from reefcli.io.files import regular_file

    regular_file(path, max_bytes)
    try:
        return path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ReefError(f"{path}: cannot read ({exc})") from None


def check_tree(path: Path, root: yaml.Node | None) -> None:
    """Before anything is built from the node tree: its nesting depth, its size with every
    alias expanded (an alias bomb is a few lines that expand to billions), and keys given
    twice in one mapping (YAML would keep the last silently)."""
    if root is None:
        return
    expanded: dict[int, int] = {}
    stack = [(root, 1, False)]
    while stack:
        node, depth, done = stack.pop()
        if depth > MAX_DEPTH:
            raise ReefError(f"{path}:{node.start_mark.line + 1}: nested more than "
                            f"{MAX_DEPTH} levels deep")
        children = ([v for kv in node.value for v in kv] if isinstance(node, yaml.MappingNode)
                    else node.value if isinstance(node, yaml.SequenceNode) else [])
        if done:
            total = 1 + sum(expanded[id(c)] for c in children)
            if total > MAX_NODES:
                raise ReefError(f"{path}:{node.start_mark.line + 1}: expands to more than "
                                f"{MAX_NODES:,} values (each alias counts what it repeats)")
            expanded[id(node)] = total
            continue
        if id(node) in expanded:
            continue
        if (isinstance(node, yaml.ScalarNode) and node.tag == "tag:yaml.org,2002:int"
                and len(node.value) > MAX_DIGITS):
            raise ReefError(f"{path}:{node.start_mark.line + 1}: a number of "
                            f"{len(node.value):,} digits; expected at most {MAX_DIGITS}")
        if isinstance(node, yaml.MappingNode):
            seen: dict[str, int] = {}
            for key, _value in node.value:
                if isinstance(key, yaml.ScalarNode):
                    if key.value in seen:
                        raise ReefError(f"{path}:{key.start_mark.line + 1}: {key.value}: "
                                        f"given twice (first at line {seen[key.value]})")
                    seen[key.value] = key.start_mark.line + 1
        stack.append((node, depth, True))
        stack += [(c, depth + 1, False) for c in children if id(c) not in expanded]


def _count_events(path: Path, text: str) -> None:
    """A first pass over the parser's events alone (libyaml, no Python per value), so a
    file of millions of values is refused in a fraction of a second, not after a minute of
    building nodes."""
    events = _SafeLoader(text)
    try:
        count = 0
        while events.check_event():
            event = events.get_event()
            count += 1
            if count > 2 * MAX_NODES:
                raise ReefError(f"{path}:{event.start_mark.line + 1}: more than "
                                f"{MAX_NODES:,} values; a species or site file holds "
                                f"settings, not data")
    finally:
        events.dispose()


def load_yaml_mapping(path: Path) -> tuple[dict, yaml.Node | None]:
    """Parse a YAML file into a mapping and its node tree (for line numbers)."""
    text = read_regular_text(Path(path))
    # One parse (libyaml's where PyYAML has it): the node tree, then the data built from it
    # by the safe constructor, so line numbers and values come from the same reading.
    loader = _SafeLoader(text)
    try:
        _count_events(path, text)
        root = loader.get_single_node()
        check_tree(path, root)
        data = loader.construct_document(root) if root is not None else None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark
        where = f":{mark.line + 1}:{mark.column + 1}" if mark else ""
        raise ReefError(f"{path}{where}: invalid YAML: {exc.problem}") from None
    except yaml.YAMLError as exc:
        raise ReefError(f"{path}: invalid YAML: {exc}") from None
    finally:
        loader.dispose()
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ReefError(f"{path}:1: expected a mapping of keys at the top level, "
                        f"got {type(data).__name__}")
    return data, root


def validate_mapping(path: Path, data: dict, root: yaml.Node | None, model: type[M],
                     context: dict | None = None) -> M:
    try:
        return model.model_validate(data, context=context)
    except ValidationError as exc:
        # A typo shows as an unknown key plus a missing one: name the typo.
        errors = sorted(exc.errors(include_url=False),
                        key=lambda e: e["type"] != "extra_forbidden")
        first = errors[0]
        loc = tuple(first["loc"])
        node = _key_node(root, loc) if first["type"] == "extra_forbidden" else None
        if node is None:
            node, _found = _node_at(root, loc)
        line = f":{node.start_mark.line + 1}" if node is not None else ""
        more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
        raise ReefError(f"{path}{line}: {describe_error(first, model)}{more}") from None


def load_model(path: str | Path, model: type[M], context: dict | None = None) -> M:
    """Read ``path`` and validate it as ``model``; any problem is a ReefError with file:line."""
    path = Path(path)
    data, root = load_yaml_mapping(path)
    return validate_mapping(path, data, root, model, context)

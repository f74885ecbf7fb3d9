"""The tables docgen writes into the docs pages: schema field tables from the pydantic
models of species and site files, and tables of the bundled species and sites."""

from __future__ import annotations

import inspect
import json
import re
import types
import typing
from typing import Any


def paragraphs(text: str | None) -> str:
    """A docstring as Markdown paragraphs (lines within a paragraph joined)."""
    if not text:
        return ""
    paras = re.split(r"\n\s*\n", inspect.cleandoc(text))
    return "\n\n".join(" ".join(line.strip() for line in p.splitlines()) for p in paras)


def cell(text: str) -> str:
    """Text for a Markdown table cell."""
    return text.replace("|", "\\|").replace("\n", " ")


# -- schema field tables --------------------------------------------------------------------


def _type_name(ann: Any) -> str:
    from pydantic import BaseModel

    origin = typing.get_origin(ann)
    if origin is typing.Literal:
        return " or ".join(f'`"{v}"`' for v in typing.get_args(ann))
    if origin in (typing.Union, types.UnionType):
        return " or ".join(_type_name(a) for a in typing.get_args(ann))
    if origin is dict or ann is dict:
        return "mapping"
    if isinstance(ann, type) and issubclass(ann, BaseModel):
        return "section"
    return {float: "number", int: "integer", str: "text", bool: "boolean",
            type(None): "null"}.get(ann, str(ann))


def _constraints(field) -> str:
    words = []
    for meta in field.metadata:
        for attr, sign in (("gt", ">"), ("ge", "≥"), ("lt", "<"), ("le", "≤")):
            value = getattr(meta, attr, None)
            if value is not None:
                words.append(f"{sign} {value:g}")
    return ", ".join(words)


def _default(field) -> str:
    from pydantic import BaseModel
    from pydantic_core import PydanticUndefined

    if field.default_factory is not None:
        made = field.default_factory()
        if isinstance(made, BaseModel):
            return "(section defaults)"
        return f"`{json.dumps(made)}`"
    if field.default is PydanticUndefined:
        return "**required**"
    if isinstance(field.default, BaseModel):
        return "(section defaults)"
    return f"`{json.dumps(field.default)}`"


def _section_note(field, name: str) -> str:
    from pydantic import BaseModel

    ann = field.annotation
    if isinstance(ann, type) and issubclass(ann, BaseModel):
        return f"A section: the `{name}.*` keys below."
    return ""


def fields_table(model, prefix: str = "") -> str:
    """A Markdown table of a pydantic model's fields: name, type, default, limits, meaning."""
    lines = ["| Key | Type | Default | Limits | Meaning |", "| --- | --- | --- | --- | --- |"]
    for name, field in model.model_fields.items():
        lines.append(f"| `{prefix}{name}` | {cell(_type_name(field.annotation))} | "
                     f"{cell(_default(field))} | {cell(_constraints(field))} | "
                     f"{cell(field.description or _section_note(field, name))} |")
    return "\n".join(lines)


def _section_tables(model, prefix: str = "") -> str:
    """The top-level fields of ``model``, then one table per nested section (and theirs)."""
    from pydantic import BaseModel

    out = [fields_table(model, prefix)] if not prefix else []
    for name, field in model.model_fields.items():
        ann = field.annotation
        if isinstance(ann, type) and issubclass(ann, BaseModel):
            doc = paragraphs(ann.__doc__)
            out += [f"Section `{prefix}{name}`" + (f": {doc}" if doc else ":"),
                    fields_table(ann, prefix=f"{prefix}{name}.")]
            inner = _section_tables(ann, f"{prefix}{name}.")
            if inner:
                out.append(inner)
    return "\n\n".join(out)


def species_fields() -> str:
    from reefcli.species.schema import Species

    return _section_tables(Species)


def site_fields() -> str:
    from reefcli.site import Site

    return _section_tables(Site)


# -- bundled data tables --------------------------------------------------------------------


def bundled_species() -> str:
    from reefcli.species.load import load_species_dir

    lines = ["| id | Species | Common name | Phylum, class | Layer | Depth m (min–max) "
             "| Preferred m | Shape grammar |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for _path, sp in load_species_dir():
        e = sp.ecology
        taxon = sp.phylum + (f", {sp.taxon_class}" if sp.taxon_class else "")
        lines.append(f"| `{sp.id}` | *{cell(sp.name)}* | {cell(sp.common_name)} | "
                     f"{cell(taxon)} | {e.layer} | {e.depth_min_m:g}–{e.depth_max_m:g} | "
                     f"{e.depth_preferred_m:g} | {cell(str(sp.shape.get('grammar', '')))} |")
    return "\n".join(lines)


def _flat(data: dict, prefix: str = "") -> dict[str, Any]:
    out = {}
    for key, value in data.items():
        if isinstance(value, dict):
            out.update(_flat(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out


def bundled_sites() -> str:
    from reefcli.data import bundled_site, bundled_site_names
    from reefcli.io.yamlfile import load_model
    from reefcli.site import Site

    shown = ("waves.height_m", "waves.period_s", "waves.direction_deg",
             "water.attenuation_per_m")
    defaults = _flat(Site().model_dump(mode="json"))
    lines = ["| `--site` | name | " + " | ".join(f"`{k}`" for k in shown)
             + " | other keys unlike the defaults |",
             "| --- | --- | " + " | ".join("---" for _ in shown) + " | --- |"]
    for stem in bundled_site_names():
        values = _flat(load_model(bundled_site(stem), Site).model_dump(mode="json"))
        other = [f"`{k}: {json.dumps(v)}`" for k, v in values.items()
                 if k not in shown and k != "name" and v != defaults[k]]
        lines.append(f"| `{stem}` | {cell(values['name'])} | "
                     + " | ".join(f"{values[k]:g}" for k in shown)
                     + f" | {', '.join(other) or '—'} |")
    return "\n".join(lines)

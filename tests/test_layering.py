"""Imports go one way through the layers that docs/architecture.md draws.

Every module of the package is read (its syntax tree: imports inside functions count too) and
each import of another part of reefcli is checked against LAYERS: a part may import its own
modules, any part of a lower layer, and a part of its own layer only where that layer allows
it. So a stage never imports another stage, the pipeline or the CLI, and nothing below the
stages imports one.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "reefcli"

# Lowest first: (layer, its parts, whether its parts may import each other).
LAYERS = [
    ("foundation", {"errors", "rng", "strict", "data", "io", "report", "colors", "plots",
                    "version"}, True),
    ("models", {"species", "site", "schemas", "terrain", "ecology"}, True),
    ("services", {"formats", "geometry", "grammar", "gl"}, True),
    ("stages", {"simulate", "decode", "bake", "render", "package", "dynamics"}, False),
    ("pipeline", {"pipeline", "builder", "preview"}, True),
    ("interface", {"cli", "__main__", "__init__"}, True),  # __init__: the Python API
]
RANK = {part: rank for rank, (_name, parts, _side) in enumerate(LAYERS) for part in parts}
SIDEWAYS = {rank for rank, (_name, _parts, side) in enumerate(LAYERS) if side}


def _part(module: str) -> str:
    """reefcli.decode.run -> decode; reefcli -> __init__."""
    pieces = module.split(".")
    return pieces[1] if len(pieces) > 1 else "__init__"


def _imports(path: Path, package: str) -> list[tuple[int, str]]:
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
            if node.module == package:  # from reefcli import geometry
                names = [f"{package}.{a.name}" if a.name in RANK else package
                         for a in node.names]
            out += [(node.lineno, n) for n in names[:1] if n.startswith(package)]
        elif isinstance(node, ast.Import):
            out += [(node.lineno, a.name) for a in node.names if a.name.startswith(package)]
    return out


def violations(root: Path, package: str = "reefcli") -> list[str]:
    """Every import under ``root`` (the package folder) that goes against LAYERS."""
    found = []
    for path in sorted(root.rglob("*.py")):
        rel = path.relative_to(root.parent).with_suffix("")
        mine = _part(".".join(rel.parts))
        if mine not in RANK:
            found.append(f"{path}: {mine!r} is in no layer of tests/test_layering.py")
            continue
        for line, target in _imports(path, package):
            theirs = _part(target)
            if theirs == mine:
                continue
            if theirs not in RANK:
                found.append(f"{path}:{line}: imports {target}, which is in no layer")
            elif RANK[theirs] > RANK[mine] or (RANK[theirs] == RANK[mine]
                                                and RANK[mine] not in SIDEWAYS):
                found.append(f"{path}:{line}: {mine} ({LAYERS[RANK[mine]][0]}) imports "
                             f"{target} ({LAYERS[RANK[theirs]][0]})")
    return found


def test_imports_follow_the_layers():
    assert violations(PACKAGE) == []


@pytest.mark.parametrize("planted, culprit", [
    ("from reefcli.bake.run import BakeArgs\n", "decode (stages) imports reefcli.bake.run"),
    ("def f():\n    from reefcli.cli.app import app\n", "decode (stages) imports reefcli.cli"),
    ("import reefcli.pipeline\n", "decode (stages) imports reefcli.pipeline"),
])
def test_a_planted_violation_is_found(tmp_path, planted, culprit):
    import shutil

    root = tmp_path / "reefcli"
    shutil.copytree(PACKAGE, root, ignore=shutil.ignore_patterns("__pycache__", "_data"))
    (root / "decode" / "planted.py").write_text(planted, encoding="utf-8")
    found = violations(root)
    assert len(found) == 1 and culprit in found[0] and "planted.py" in found[0], found


def test_a_lower_layer_importing_a_stage_is_found(tmp_path):
    root = tmp_path / "reefcli"
    (root / "formats").mkdir(parents=True)
    (root / "formats" / "bad.py").write_text("from reefcli.render.scene import ReefData\n")
    assert violations(root) == [f"{root / 'formats' / 'bad.py'}:1: formats (services) imports "
                                f"reefcli.render.scene (stages)"]

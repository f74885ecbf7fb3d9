"""Determinism beyond one process: the same reef whatever the process's hash seed, its worker
count or its thread count, and no global random state anywhere in the package.

The run test builds a small reef up to bake twice, in two subprocesses that differ in
everything that should not matter (PYTHONHASHSEED, --jobs, numba's thread count), and
compares the files byte for byte. The scan reads every module of reefcli with ``ast`` (so a
comment or a docstring that mentions ``np.random.seed`` does not count) and names each use
of a global random stream by file and line.
"""

from __future__ import annotations

import ast
import hashlib
import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
PACKAGE = REPO / "reefcli"
SPECIES = ("annella_mollis", "diadema_setosum", "halimeda_opuntia", "xenia_umbellata")

# numpy.random: what builds an explicit generator (with a seed) rather than using the
# module's hidden global one.
EXPLICIT = {"default_rng", "Generator", "SeedSequence", "BitGenerator", "PCG64", "PCG64DXSM",
            "Philox", "SFC64", "MT19937"}
# Of those, the ones that draw their seed from the OS when called with none.
NEEDS_SEED = {"default_rng", "SeedSequence", "PCG64", "PCG64DXSM", "Philox", "SFC64",
              "MT19937"}


# -- the scan ------------------------------------------------------------------------------
class _Scan(ast.NodeVisitor):
    """Global random state in one module: stdlib ``random``, numpy.random's module-level
    functions (``np.random.seed``, ``rand``, ``choice``, ...; also inside numba kernels,
    where they draw from numba's per-thread global state), and a generator made without a
    seed."""

    def __init__(self, where: str):
        self.where = where
        self.aliases: dict[str, str] = {}  # local name -> dotted module or object it names
        self.found: list[str] = []

    def _flag(self, node: ast.AST, what: str) -> None:
        self.found.append(f"{self.where}:{node.lineno}: {what}")

    def visit_Import(self, node: ast.Import) -> None:
        for alias in node.names:
            if alias.name == "random" or alias.name.startswith("random."):
                self._flag(node, f"import {alias.name} (the stdlib's global random state)")
            if alias.asname:
                self.aliases[alias.asname] = alias.name
            else:
                top = alias.name.split(".")[0]
                self.aliases[top] = top
        self.generic_visit(node)

    def visit_ImportFrom(self, node: ast.ImportFrom) -> None:
        module = node.module or ""
        for alias in node.names:
            full = f"{module}.{alias.name}"
            if node.level == 0 and module == "random":
                self._flag(node, f"from random import {alias.name} (the stdlib's global "
                                 f"random state)")
            elif node.level == 0 and module == "numpy.random" and alias.name not in EXPLICIT:
                self._flag(node, f"from numpy.random import {alias.name} (global state)")
            self.aliases[alias.asname or alias.name] = full
        self.generic_visit(node)

    def _dotted(self, node: ast.AST) -> str | None:
        parts = []
        while isinstance(node, ast.Attribute):
            parts.append(node.attr)
            node = node.value
        if not isinstance(node, ast.Name) or node.id not in self.aliases:
            return None
        return ".".join([self.aliases[node.id], *reversed(parts)])

    def visit_Attribute(self, node: ast.Attribute) -> None:
        name = self._dotted(node)
        if name and name.startswith("numpy.random.") and name.count(".") == 2 \
                and name.rsplit(".", 1)[1] not in EXPLICIT:
            self._flag(node, f"{name} (numpy's global random state)")
            return  # np.random.seed(...) once, not again for its inner np.random
        self.generic_visit(node)

    def visit_Call(self, node: ast.Call) -> None:
        name = self._dotted(node.func)
        if name and name.startswith("numpy.random.") \
                and name.rsplit(".", 1)[1] in NEEDS_SEED and _unseeded(node):
            self._flag(node, f"{name}() without a seed (a fresh seed from the OS each run)")
        self.generic_visit(node)


def _unseeded(call: ast.Call) -> bool:
    args = [*call.args, *(k.value for k in call.keywords if k.arg in ("seed", "entropy"))]
    return not args or (isinstance(args[0], ast.Constant) and args[0].value is None)


def scan_source(source: str, where: str = "<source>") -> list[str]:
    scan = _Scan(where)
    scan.visit(ast.parse(source, filename=where))
    return scan.found


def test_the_scan_finds_each_kind_of_global_random_state_and_ignores_text():
    """The detector itself: every pattern it must catch is caught, at its line; the same
    words in comments, docstrings and strings, and seeded generators, are not."""
    source = '''\
"""np.random.seed(1) and random.random() in a docstring do not count."""
import numpy as np
import numpy.random as npr
import random
from random import shuffle
from numpy.random import rand, default_rng
from numpy import random as nr
# np.random.seed(0) in a comment does not count
text = "np.random.rand(3)"
np.random.seed(4)
x = np.random.rand(3) + npr.normal() + nr.choice([1, 2])
g = np.random.default_rng()
h = default_rng(None)
ok = np.random.default_rng(7).random() + np.random.default_rng(seed=1).normal()
ss = np.random.SeedSequence(3, spawn_key=(1,))
t: np.random.Generator = np.random.Generator(np.random.PCG64(ss))
'''
    found = [line.split(": ", 1)[0] for line in scan_source(source, "m.py")]
    assert found == ["m.py:4", "m.py:5", "m.py:6", "m.py:10", "m.py:11", "m.py:11",
                     "m.py:11", "m.py:12", "m.py:13"]


def test_no_global_random_state_in_the_package():
    """Every random draw in reefcli comes from an explicitly seeded Generator
    (reefcli/rng.py): no module uses stdlib random, numpy.random's global functions or an
    unseeded generator."""
    offenders = []
    for path in sorted(PACKAGE.rglob("*.py")):
        offenders += scan_source(path.read_text(encoding="utf-8"),
                                 str(path.relative_to(REPO)))
    assert offenders == [], "global random state:\n" + "\n".join(offenders)


# -- two processes, one reef ---------------------------------------------------------------
def _build(inputs: Path, work: Path, hash_seed: str, jobs: int, threads: int):
    env = {**os.environ, "PYTHONHASHSEED": hash_seed, "NUMBA_NUM_THREADS": str(threads)}
    return subprocess.Popen(
        [sys.executable, "-m", "reefcli", "build", "--species", str(inputs),
         "--region", "184,40,200,56", "--count", "40", "--steps", "2", "--until", "bake",
         "--jobs", str(jobs), "--out", str(work), "-q"],
        env=env, cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def _outputs(work: Path) -> dict[str, str]:
    """sha256 of what simulate, decode and bake wrote (not the manifest: times, paths)."""
    names = ["population.npz", "population.csv", "environment.exr", "decode.npz",
             "reef.usda"]
    files = [work / n for n in names] + sorted((work / "layers").glob("*.usdc")) + sorted(
        p for p in (work / "bake").rglob("*") if p.is_file())
    return {p.relative_to(work).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in files}


def test_hash_seed_jobs_and_threads_do_not_change_the_reef(tmp_path):
    """The same arguments under PYTHONHASHSEED 0, one worker and one numba thread, and under
    PYTHONHASHSEED 12345, two workers and two threads, write the same bytes: population,
    decode and bake archives, every layer and the root layer. (Set iteration order, worker
    scheduling and thread splits cannot reach the outputs.)"""
    import shutil

    from reefcli.data import data_dir

    species = tmp_path / "species"
    species.mkdir()
    for sid in SPECIES:
        shutil.copy(data_dir("species") / f"{sid}.yaml", species)
    runs = {"0": _build(species, tmp_path / "a", "0", 1, 1),
            "12345": _build(species, tmp_path / "b", "12345", 2, 2)}
    for seed, proc in runs.items():
        out, _ = proc.communicate(timeout=300)
        assert proc.returncode == 0, f"PYTHONHASHSEED={seed}: {out}"
    a, b = _outputs(tmp_path / "a"), _outputs(tmp_path / "b")
    assert {"population.npz", "decode.npz", "layers/decode.usdc", "bake/batches.npz"} <= set(a)
    assert a == b, sorted(k for k in a if a[k] != b.get(k))


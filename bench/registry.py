"""The benchmark cases by name.

``CASES`` maps a case's name to its function ``(quick: bool) -> dict`` (the figures of one
run, ready for JSON), in the order bench/run.py runs them. A case module registers its cases
with the ``@case`` decorator; ``load()`` imports every case module of ``MODULES`` in order,
so the registry's order is theirs and, within a module, the order of definition.

The modules import by bare name: bench/ is on ``sys.path`` when bench/run.py or
bench/cases.py runs as a script.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable

Case = Callable[[bool], dict]
CASES: dict[str, Case] = {}
MODULES = ("cases_build", "cases_model", "cases_geometry", "cases_gpu", "cases_preview",
           "cases_dynamics", "cases_tiled", "cases_look")


def case(fn: Case) -> Case:
    """Register ``fn`` under its own name."""
    if fn.__name__ in CASES:
        raise ValueError(f"benchmark case {fn.__name__!r} is registered twice")
    CASES[fn.__name__] = fn
    return fn


def load() -> dict[str, Case]:
    """Every registered case (the case modules import nothing heavy until a case runs)."""
    for name in MODULES:
        importlib.import_module(name)
    return CASES

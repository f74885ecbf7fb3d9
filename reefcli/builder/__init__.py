"""`reefcli build`: the whole pipeline in one command, incremental (reefcli/builder/run.py).

From Python::

    import reefcli

    result = reefcli.build(out="reef", steps=20, count=2000)
    result.data["stages"]["simulate"]["ran"]      # True the first time, False the next

``reefcli.build(**settings)`` takes the fields of ``BuildArgs`` and returns the build's
``Result`` (``data``: the summary ``reefcli build --json`` prints).
"""

from __future__ import annotations

from reefcli.builder.run import BuildArgs


def build(report=None, **settings):
    """Build a reef (``BuildArgs`` fields as keywords); quiet unless ``report`` is given."""
    from pathlib import Path

    from reefcli.builder.progress import BuildReporter
    from reefcli.builder.run import run
    from reefcli.formats.lock import workspace_lock

    for name in ("out", "depth", "species", "grammars", "package", "usdz", "initial"):
        if settings.get(name) is not None:
            settings[name] = Path(settings[name])
    args = BuildArgs(**settings)
    with workspace_lock(args.out):
        return run(args, report or BuildReporter(quiet=True))


__all__ = ["BuildArgs", "build"]

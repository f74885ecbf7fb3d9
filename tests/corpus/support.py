"""Running one corpus case and checking what it must show."""

from __future__ import annotations

import hashlib
import os
import re
from pathlib import Path

from hypothesis import HealthCheck, settings

FULL = os.environ.get("REEFCLI_FUZZ_ALL") == "1"
HERE = Path(__file__).resolve().parent
FILES = HERE / "files"


def examples(ci: int, full: int):
    """hypothesis settings: ``ci`` examples, the same ones every run (CI's fixed sample), or
    ``full`` random ones under ``make fuzz``."""
    return settings(max_examples=full if FULL else ci, derandomize=not FULL, deadline=None,
                    database=None, suppress_health_check=list(HealthCheck))


def invoke(args: list) -> tuple[int, str]:
    """reefcli in-process: the exit code and everything it printed."""
    from typer.testing import CliRunner

    from reefcli.cli.app import app

    result = CliRunner().invoke(app, [str(a) for a in args])
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise result.exception  # an exception past the guard is a bug: show it whole
    return result.exit_code, result.output


def assert_clean(code: int, output: str, names: list[str], allow_ok: bool = False) -> None:
    """Exit 2 (or 0 when ``allow_ok``) and, on 2, one error line naming one of ``names``
    (a file, an option) and no traceback or internal error."""
    assert "Traceback" not in output, output
    assert "internal error" not in output, output
    if code == 0 and allow_ok:
        return
    assert code == 2, f"exit {code}: {output}"
    errors = [line for line in output.splitlines() if line.startswith(("error:", "Error:"))]
    assert errors, output
    text = output.replace("\n", " ")
    text = re.sub(r"[│╭╮╰╯─]", " ", text)  # typer's boxed usage errors
    text = re.sub(r"\s+", " ", text)
    assert any(str(n) in text for n in names), f"none of {names} in: {output}"


def assert_reef_error(exc: Exception, names: list[str]) -> None:
    """An in-process check's failure is a ReefError naming the file (or a name given)."""
    from reefcli.errors import ReefError

    assert isinstance(exc, ReefError), f"{type(exc).__name__}: {exc}"
    assert any(str(n) in str(exc) for n in names), f"none of {names} in: {exc}"


def digest(folder: Path) -> dict[str, str]:
    """Every file under ``folder`` by relative path -> sha256: the lock file aside, and
    cache/, which a reader fills on first use (the renderer's geometry, keyed by content)."""
    out = {}
    for path in sorted(folder.rglob("*")):
        rel = path.relative_to(folder)
        if path.is_file() and path.name != ".reefcli.lock" and rel.parts[0] != "cache":
            out[str(path.relative_to(folder))] = hashlib.sha256(path.read_bytes()).hexdigest()
    return out

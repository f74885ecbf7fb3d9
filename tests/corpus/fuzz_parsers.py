"""Coverage-guided fuzzing of reefcli's parsers with atheris (``make fuzz``).

    python tests/corpus/fuzz_parsers.py TARGET [libFuzzer flags, e.g. -max_total_time=60]

TARGET is one of species, site, grammar, expression, csv, manifest, views, exr. Each input
must be accepted or refused with a ReefError; any other exception is a finding, and atheris
stops with the input that raised it (saved as crash-<hash> in the current folder).
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import atheris

# Only reefcli's own code is instrumented (numpy, pydantic and the rest would take minutes).
with atheris.instrument_imports(include=["reefcli"]):
    from reefcli.errors import ReefError
    from reefcli.formats.manifest import Workspace
    from reefcli.formats.views import read_views
    from reefcli.grammar.expand import Grammar
    from reefcli.grammar.parser import parse, parse_expression
    from reefcli.io.exr import read_exr
    from reefcli.io.yamlfile import load_model
    from reefcli.simulate.initial import read_initial
    from reefcli.site import Site
    from reefcli.species.schema import Species

FOLDER = Path(tempfile.mkdtemp(prefix="reefcli-fuzz-"))
SEEDS = Path(__file__).resolve().parents[2]  # the checkout: its bundled files seed each run
SEED_FILES = {"species": "species/*.yaml", "site": "sites/*.yaml",
              "grammar": "grammars/*.grammar", "csv": "examples/*/*.csv",
              "manifest": "demo/reef/manifest.json", "views": "demo/reef/views.json"}


def _write(name: str, data: bytes) -> Path:
    path = FOLDER / name
    path.write_bytes(data)
    return path


def species(data: bytes) -> None:
    load_model(_write("x.yaml", data), Species)


def site(data: bytes) -> None:
    load_model(_write("site.yaml", data), Site)


def grammar(data: bytes) -> None:
    text = data.decode("utf-8", "replace")
    Grammar(parse(text, "fuzz.grammar"))


def expression(data: bytes) -> None:
    parse_expression(data.decode("utf-8", "replace"), "fuzz: shape.x")


def csv(data: bytes) -> None:
    read_initial(_write("initial.csv", data), ["porites_lobata", "acropora_cervicornis"])


def manifest(data: bytes) -> None:
    folder = FOLDER / "ws"
    folder.mkdir(exist_ok=True)
    (folder / "manifest.json").write_bytes(data)
    Workspace(folder).manifest()


def views(data: bytes) -> None:
    folder = FOLDER / "views"
    folder.mkdir(exist_ok=True)
    (folder / "views.json").write_bytes(data)
    read_views(folder)


def exr(data: bytes) -> None:
    read_exr(_write("depth.exr", data))


TARGETS = {f.__name__: f for f in (species, site, grammar, expression, csv, manifest, views,
                                   exr)}


def main() -> None:
    if len(sys.argv) < 2 or sys.argv[1] not in TARGETS:
        sys.exit(f"usage: {sys.argv[0]} {{{','.join(TARGETS)}}} [libFuzzer flags]")
    name = sys.argv.pop(1)
    target = TARGETS[name]
    corpus = Path.cwd() / name  # libFuzzer keeps what it finds in the first folder given
    corpus.mkdir(exist_ok=True)
    for seed in sorted(SEEDS.glob(SEED_FILES.get(name, "-"))):
        if not (corpus / seed.name).exists():
            (corpus / seed.name).write_bytes(seed.read_bytes())
    sys.argv.append(str(corpus))

    def one(data: bytes) -> None:
        try:
            target(data)
        except ReefError:
            pass

    atheris.Setup(sys.argv, one)
    atheris.Fuzz()


if __name__ == "__main__":
    main()

"""The corpus, initial-population CSVs and command-line arguments: exit 0, or exit 2 naming
the file and line or the option, with nothing written (tests/corpus)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from corpus.strategies import EXTREMES
from corpus.support import assert_clean, examples, invoke
from hypothesis import given
from hypothesis import strategies as st

from reefcli.io.exr import write_exr

SPECIES = ["porites_lobata", "acropora_cervicornis", "heteractis_magnifica"]


@pytest.fixture(scope="module")
def tiny(tmp_path_factory) -> Path:
    """A 16 m square slope, 0.5 to 20 m deep, at 1 m pixels."""
    folder = tmp_path_factory.mktemp("tiny")
    depth = np.repeat(np.linspace(0.5, 20, 16, dtype=np.float32)[:, None], 16, axis=1)
    write_exr(folder / "depth.exr", {"depth": depth}, {"reef:pixelSize": 1.0})
    return folder / "depth.exr"


cells = st.one_of(st.sampled_from([str(v) for v in EXTREMES if not isinstance(v, list | dict)]
                                  + ["", " ", "1,5", '"3"', "nan", "-0", "1e5", "8", "2.5"]),
                  st.floats().map(repr), st.integers(-2**70, 2**70).map(str),
                  st.text(max_size=6))
species = st.sampled_from([*SPECIES, "", "unknown_sp", "../x", "PORITES_LOBATA"])
headers = st.sampled_from(["x,y,species", "x,y,species,radius", "x,y,species,radius,age",
                           "species,y,x,age", "x,y", "x,y,species,colour", "x,x,species",
                           "", "\ufeffx,y,species"])


@st.composite
def csvs(draw) -> str:
    header = draw(headers)
    width = max(1, len(header.split(",")))
    rows = []
    for _ in range(draw(st.integers(0, 4))):
        row = [draw(cells) for _ in range(width + draw(st.sampled_from([0, 0, 0, -1, 1])))]
        if "species" in header.split(",") and len(row) > header.split(",").index("species"):
            row[header.split(",").index("species")] = draw(species)
        rows.append(",".join(row))
    return "\n".join([header, *rows]) + draw(st.sampled_from(["\n", "", "\n\n", "\r\n"]))


@examples(ci=30, full=600)
@given(csvs())
def test_initial_csvs(tmp_path_factory, tiny, text):
    folder = tmp_path_factory.mktemp("csv")
    path = folder / "initial.csv"
    path.write_text(text, encoding="utf-8")
    out = folder / "ws"
    code, output = invoke(["simulate", tiny, "--out", out, "--initial", path, "--steps", "1",
                           "-q"])
    assert_clean(code, output, [str(path)], allow_ok=True)
    if code:
        assert not out.exists() or not any(p.name != ".reefcli.lock" for p in out.iterdir())


CSV_CASES = {
    "age 2^31": ("x,y,species,radius,age\n8,8,porites_lobata,0.1,2147483648\n", ":2: age"),
    "age 5000 digits": ("x,y,species,age\n8,8,porites_lobata," + "9" * 5000 + "\n", ":2: age"),
    "radius inf": ("x,y,species,radius\n8,8,porites_lobata,inf\n", ":2: radius"),
    "radius 1e300": ("x,y,species,radius\n8,8,porites_lobata,1e300\n", ":2: radius"),
    "x nan": ("x,y,species\nnan,8,porites_lobata\n", ":2: x"),
    "x 1e300": ("x,y,species\n1e300,8,porites_lobata\n", ":2: x"),
    "off the map": ("x,y,species\n800,8,porites_lobata\n", "outside the depth map"),
    "unknown species": ("x,y,species\n8,8,nobody\n", ":2: species"),
    "path as species": ("x,y,species\n8,8,../../etc/passwd\n", ":2: species"),
    "missing column": ("x,species\n8,porites_lobata\n", ":1: missing column"),
    "extra field": ("x,y,species\n8,8,porites_lobata,1\n", ":2: expected 3 fields"),
    "only a header": ("x,y,species\n", "no individuals"),
    "empty": ("", "empty file"),
    "not UTF-8": (b"x,y,species\n8,8,\xff\n", "cannot read"),
}


@pytest.mark.parametrize("case", sorted(CSV_CASES))
def test_initial_csv_cases(tmp_path, tiny, case):
    text, message = CSV_CASES[case]
    path = tmp_path / "initial.csv"
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    code, output = invoke(["simulate", tiny, "--out", tmp_path / "ws", "--initial", path,
                           "--steps", "1", "-q"])
    assert_clean(code, output, [str(path)])
    assert message in output


def test_initial_not_a_regular_file(tmp_path, tiny):
    import os

    os.mkfifo(tmp_path / "fifo.csv")
    code, output = invoke(["simulate", tiny, "--out", tmp_path / "ws", "--initial",
                           tmp_path / "fifo.csv", "-q"])
    assert_clean(code, output, ["--initial"])
    assert "is a FIFO; expected a regular file" in output


# -- command-line arguments -------------------------------------------------------------------
def _arg_cases(tiny: Path, ws: Path) -> list[tuple[list, str]]:
    """(arguments, the option or file the message must name)."""
    sim = ["simulate", tiny, "--out", ws.parent / "new", "--steps", "1", "--count", "10"]
    cases = []
    for value in ["-1", "1e3", "abc", "", "9" * 40, "nan", str(2**63)]:
        cases.append(([*sim, "--seed", value], "--seed"))
        cases.append(([*sim[:-2], "--count", value], "--count"))
        cases.append((["simulate", tiny, "--out", ws.parent / "new", "--steps", value],
                      "--steps"))
    for value in ["1e30", "1e-30", "-1", "0", "nan", "inf", "x"]:
        cases.append(([*sim, "--pixel-size", value], "--pixel-size"))
    for value in ["1,2,3", "a,b,c,d", "5,5,1,1", "nan,0,1,1", "0,0,inf,1", "1e300,0,2e300,1",
                  "", "0,0,0,0", "900,900,1000,1000"]:
        cases.append(([*sim, "--region", value], "--region"))
    cases += [
        ([*sim, "--channel", "nope"], "no channel 'nope'"),
        ([*sim, "--site", "/dev/null"], "--site"),
        ([*sim, "--site", ws], "--site"),
        ([*sim, "--site", "nosuchsite"], "--site"),
        ([*sim, "--species", tiny], "--species"),
        ([*sim, "--max-individuals", "0"], "--max-individuals"),
        ([*sim[:-2], "--count", "50000000"], "--count"),
        (["simulate", ws, "--out", ws.parent / "x"], "depth"),
        (["simulate", "/dev/zero", "--out", ws.parent / "x"], "/dev/zero"),
        (["simulate", tiny, "--out", tiny / "ws"], "is a file, not a folder"),
        (["simulate", tiny, "--out", tiny], "--out"),
        (["terrain", "--out", ws.parent / "t.exr", "--size", "16384"], "--size"),
        (["terrain", "--out", ws.parent / "t.exr", "--size", "8"], "--size"),
        (["terrain", "--out", ws.parent / "t.exr", "--seed", str(2**64)], "--seed"),
        (["terrain", "--out", tiny / "t.exr", "--size", "32"], "is a file, not a folder"),
        (["terrain", "--out", ws.parent / "t.exr", "--pixel-size", "1e9"], "--pixel-size"),
        (["terrain", "--out", ws.parent / "t.exr", "--preset", "moon"], "--preset"),
        (["decode", ws.parent / "nowhere"], "nowhere"),
        (["decode", tiny], str(tiny)),
        (["decode", ws, "--jobs", "-1"], "--jobs"),
        (["decode", ws, "--variants", "0"], "--variants"),
        (["decode", ws, "--variants", "abc"], "--variants"),
        (["decode", ws, "--species", "nobody"], "--species"),
        (["bake", ws, "--species", "nobody"], "--species"),
        (["info", ws.parent / "nowhere"], "nowhere"),
        (["render", ws, "--out", ws.parent / "x.png", "--size", "0x0"], "--size"),
        (["render", ws, "--out", ws.parent / "x.png", "--size", "16384x16384"], "--size"),
        (["render", ws, "--out", ws.parent / "x.png", "--size", "axb"], "--size"),
        (["render", ws, "--out", ws.parent / "x.png", "--size", "-5x5"], "--size"),
        (["render", ws, "--out", ws.parent / "x.png", "--view", "nosuchview"], "--view"),
        (["render", ws, "--out", ws.parent / "x.png", "--time", "-1"], "--time"),
        (["render", ws, "--out", ws.parent / "x.png", "--time", "inf"], "--time"),
        (["render", ws, "--out", ws.parent / "x.png", "--frames", "0"], "--frames"),
        (["render", ws, "--out", ws.parent / "x.png", "--fps", "0"], "--fps"),
        (["render", ws, "--out", ws.parent / "x.bmp"], "--out"),
        (["render", ws, "--out", tiny / "x.png"], "is a file, not a folder"),
        (["package", ws, "--out", tiny], "--out"),
        (["package", ws, "--out", tiny / "pkg"], "is a file, not a folder"),
        (["package", ws, "--usdz", ws], "--usdz"),
        (["animate", ws, "--frames", "0"], "--frames"),
        (["animate", ws, "--fps", "-3"], "--fps"),
        (["animate", ws, "--region", "1,1,0,0"], "--region"),
        (["animate", ws, "--frames", "100000000"], "--frames"),
        (["validate", ws.parent / "nothing.usda"], "nothing.usda"),
        (["validate", tiny], str(tiny)),
        (["schema", "nonsense"], "nonsense"),
        (["sheet", ws, "--out", ws.parent / "s.png", "--species", "nobody"], "--species"),
        (["build", "--out", tiny], "--out"),
        (["build", "--out", ws.parent / "b", "--seed", "-4"], "--seed"),
        (["build", tiny, "--out", ws.parent / "b", "--count", "-1"], "--count"),
    ]
    return cases


def test_command_line_arguments(tmp_path, tiny, small_baked_reef):
    """Every case: exit 2 naming the option (or the file), and the workspace unchanged."""
    from corpus.support import digest

    ws = small_baked_reef
    before = digest(ws)
    cases = _arg_cases(tiny, ws)
    failures = []
    for args, name in cases:
        code, output = invoke(args)
        try:
            assert_clean(code, output, [name])
        except AssertionError as exc:
            failures.append(f"{' '.join(map(str, args))}: {exc}")
    assert not failures, "\n".join(failures)
    assert digest(ws) == before
    assert len(cases) >= 85

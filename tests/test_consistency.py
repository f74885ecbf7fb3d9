"""A workspace whose files are not the ones manifest.json recorded (a run killed before it
recorded itself, a swapped or truncated file) is refused by every command that reads them,
with the file, the stage and the command to rerun; info reports it and exits 0; a build
repairs it (issue 16, consistency: reefcli/formats/consistency.py)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.conftest import copy_workspace, run_cli

MISMATCH = "does not match what manifest.json recorded for stage"
BUILD = ("build", "--region", "184,40,200,56", "--count", "40", "--steps", "0", "--until",
         "bake", "--jobs", "1", "-q")


@pytest.fixture(scope="module")
def baked(tmp_path_factory) -> Path:
    """A small reef made by the build up to bake (so a build can run on it again)."""
    work = tmp_path_factory.mktemp("consistent") / "reef"
    run_cli(*BUILD, "--out", work)
    return work


def _invoke(runner, command: list[str], ws: Path, tmp_path: Path):
    from reefcli.cli.app import app

    args = [command[0], str(ws), *command[1:]]
    return runner.invoke(app, [str(tmp_path / a) if a in ("pkg", "out.png") else a
                               for a in args])


def _refused(result, path: Path, stage: str, problem: str | None = None) -> None:
    """Exit 2, one line: the file in full, the stage, why (when given) and what to rerun."""
    assert result.exit_code == 2, result.output
    assert "internal error" not in result.output
    assert len(result.output.strip().splitlines()) == 1, result.output
    expected = f"{path}: {MISMATCH} {stage}" + (f" ({problem})" if problem else "")
    assert expected in result.output, result.output
    assert f"re-run `reefcli {stage}`" in result.output


def _same_size_other_content(path: Path) -> None:
    """One byte changed in the middle: what only the hash can tell."""
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0xFF
    path.write_bytes(bytes(data))


def _truncate(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    return len(data) // 2, len(data)


def _shuffled_population(path: Path) -> None:
    """A valid population.npz of the same individuals, moved: another simulate's file."""
    from reefcli.formats.population import read_population, write_population

    pop, ids, z = read_population(path)
    pop.x[:] = pop.x[::-1].copy()
    write_population(path, pop, ids, z)


# -- what the stages record --------------------------------------------------------------------
def test_every_stage_records_its_files_but_inputs_and_plots(baked):
    stages = json.loads((baked / "manifest.json").read_text())["stages"]
    assert {"population.npz", "environment.exr", "layers/simulate.usdc"} <= set(
        stages["simulate"]["hashes"])
    assert set(stages["decode"]["hashes"]) == {"decode.npz", "layers/decode.usdc"}
    assert {"bake/instances.npz", "layers/bake.usdc"} <= set(stages["bake"]["hashes"])
    for entry in stages.values():
        for rel, record in entry["hashes"].items():
            assert not rel.startswith(("inputs/", "plots/"))
            assert record["bytes"] == (baked / rel).stat().st_size


def test_the_hash_cache_sees_an_edit_in_place(tmp_path):
    from reefcli.io.hashing import sha256_bytes, sha256_cached

    path = tmp_path / "f.bin"
    path.write_bytes(b"a" * 100)
    assert sha256_cached(path) == sha256_bytes(b"a" * 100)
    with open(path, "r+b") as fh:  # same inode, same size
        fh.write(b"b")
    assert sha256_cached(path) == sha256_bytes(b"b" + b"a" * 99)


# -- population.npz ----------------------------------------------------------------------------
@pytest.mark.parametrize("command", [["decode", "--variants", "2"], ["bake", "--jobs", "1"]],
                         ids=lambda c: c[0])
def test_a_replaced_population_is_named_by_decode_and_bake(decoded_reef, tmp_path, runner,
                                                           command):
    ws = copy_workspace(decoded_reef, tmp_path / "ws")
    _shuffled_population(ws / "population.npz")
    manifest = (ws / "manifest.json").read_bytes()
    decoded = (ws / "decode.npz").read_bytes()
    result = _invoke(runner, command, ws, tmp_path)
    _refused(result, ws / "population.npz", "simulate", "same size, other content")
    assert (ws / "manifest.json").read_bytes() == manifest  # nothing recorded
    assert (ws / "decode.npz").read_bytes() == decoded  # nor written
    assert not (ws / "bake").exists()


class _Killed(Exception):
    pass


def test_a_simulate_killed_before_it_recorded_itself_is_named(decoded_reef, tmp_path, runner,
                                                              monkeypatch):
    """The regression: a simulate killed over a decoded workspace after writing its files
    left a new population (another count) under the old entries, and bake crashed with an
    IndexError."""
    from reefcli.formats.manifest import Workspace
    from reefcli.pipeline import Reef, run_until
    from reefcli.report import Reporter

    ws = copy_workspace(decoded_reef, tmp_path / "ws")
    depth = simulated_depth(decoded_reef)

    def killed(self, stage, entry):
        raise _Killed(stage)

    monkeypatch.setattr(Workspace, "record", killed)
    with pytest.raises(_Killed):
        run_until(Reef(work=ws, depth=depth, site="fringing", steps=1, count=300, seed=9),
                  "simulate", Reporter(quiet=True))
    monkeypatch.undo()
    for command in (["decode", "--variants", "2"], ["bake", "--jobs", "1"]):
        result = _invoke(runner, command, ws, tmp_path)
        _refused(result, ws / "layers" / "simulate.usdc", "simulate")
        assert "population.npz" in result.output  # named among the others


def simulated_depth(decoded_reef: Path) -> Path:
    """The depth map simulate read (its manifest records the absolute path)."""
    entry = json.loads((decoded_reef / "manifest.json").read_text())["stages"]["simulate"]
    return Path(entry["inputs"]["depth"]["path"])


# -- decode.npz and the layers -----------------------------------------------------------------
@pytest.mark.parametrize("command", [["bake", "--jobs", "1"],
                                     ["render", "--size", "32x18", "-o", "out.png"],
                                     ["package", "--out", "pkg"]], ids=lambda c: c[0])
def test_a_changed_decode_npz_is_named(baked, tmp_path, runner, command):
    ws = copy_workspace(baked, tmp_path / "ws")
    _same_size_other_content(ws / "decode.npz")
    result = _invoke(runner, command, ws, tmp_path)
    _refused(result, ws / "decode.npz", "decode", "same size, other content")
    assert not (tmp_path / "pkg").exists() and not (tmp_path / "out.png").exists()


@pytest.mark.parametrize("stage", ["simulate", "decode", "bake"])
@pytest.mark.parametrize("command", [["render", "--size", "32x18", "-o", "out.png"],
                                     ["package", "--out", "pkg"]], ids=lambda c: c[0])
def test_a_truncated_layer_is_refused(baked, tmp_path, runner, command, stage):
    """Neither command reads the stage layers, but the workspace they would describe is
    not the one on disk (a truncated layers/bake.usdc used to be packaged with exit 0)."""
    ws = copy_workspace(baked, tmp_path / "ws")
    layer = ws / "layers" / f"{stage}.usdc"
    now, recorded = _truncate(layer)
    result = _invoke(runner, command, ws, tmp_path)
    _refused(result, layer, stage, f"{now:,} bytes, recorded {recorded:,}")
    assert not (tmp_path / "pkg").exists() and not (tmp_path / "out.png").exists()


def test_a_missing_file_is_named(baked, tmp_path, runner):
    ws = copy_workspace(baked, tmp_path / "ws")
    (ws / "bake" / "batches.npz").unlink()
    result = _invoke(runner, ["package", "--out", "pkg"], ws, tmp_path)
    _refused(result, ws / "bake" / "batches.npz", "bake", "missing")


def test_a_carried_layer_is_checked_but_not_by_the_stage_that_rewrites_it(baked, tmp_path):
    """A package carries layers/animate.usdc, so it is checked; animate itself loads the reef
    without it, or a damaged layer would stop the one command that writes it again."""
    from reefcli.errors import ReefError
    from reefcli.formats.baked import load_baked
    from reefcli.formats.manifest import Workspace

    ws = copy_workspace(baked, tmp_path / "ws")
    (ws / "layers" / "animate.usdc").write_bytes(b"#usda 1.0\n" * 10)
    Workspace(ws).record("animate", {"outputs": {"layer": "layers/animate.usdc"}})
    assert "animate" in load_baked(ws).carried
    _truncate(ws / "layers" / "animate.usdc")
    with pytest.raises(ReefError, match=r"layers/animate\.usdc: does not match .* stage "
                                        r"animate \(50 bytes, recorded 100\).*`reefcli "
                                        r"animate`"):
        load_baked(ws)
    assert load_baked(ws, carry=False).carried == {}


def test_an_inputs_copy_may_be_edited(baked, tmp_path):
    """inputs/species/ is meant to be edited (decode and bake track it themselves)."""
    from reefcli.formats.manifest import Workspace

    ws = copy_workspace(baked, tmp_path / "ws")
    species = next((ws / "inputs" / "species").glob("*.yaml"))
    species.write_text(species.read_text() + "\n# a note\n")
    assert Workspace(ws).require("simulate")["seed"] == 0


# -- info and the build ------------------------------------------------------------------------
def test_info_reports_a_mismatch_per_stage_and_exits_0(baked, tmp_path, runner):
    from reefcli.cli.app import app

    assert json.loads(runner.invoke(app, ["info", str(baked), "--json"]).stdout)[
        "mismatches"] == {}
    ws = copy_workspace(baked, tmp_path / "ws")
    _shuffled_population(ws / "population.npz")
    now, recorded = _truncate(ws / "layers" / "bake.usdc")
    result = runner.invoke(app, ["info", str(ws)])
    assert result.exit_code == 0, result.output
    text = " ".join(result.output.split())  # rich wraps long lines
    assert ("stale: population.npz (same size, other content) does not match the manifest; "
            "re-run `reefcli simulate`") in text
    assert (f"stale: layers/bake.usdc ({now:,} bytes, recorded {recorded:,}) does not match "
            f"the manifest; re-run `reefcli bake`") in text
    assert "stale" not in text.split("- decode:")[1].split("- bake:")[0]
    result = runner.invoke(app, ["info", str(ws), "--json"])
    assert result.exit_code == 0
    assert json.loads(result.stdout)["mismatches"] == {
        "simulate": [{"path": "population.npz", "problem": "same size, other content",
                      "rerun": "reefcli simulate"}],
        "bake": [{"path": "layers/bake.usdc",
                  "problem": f"{now:,} bytes, recorded {recorded:,}", "rerun": "reefcli bake"}]}


def test_the_build_reruns_a_stage_whose_files_do_not_match(baked, tmp_path, runner):
    """A build killed after simulate wrote its files: the next build repairs the workspace
    (rather than stopping at decode with "re-run `reefcli simulate`")."""
    from reefcli.cli.app import app

    ws = copy_workspace(baked, tmp_path / "ws")
    _shuffled_population(ws / "population.npz")
    result = runner.invoke(app, [*BUILD, "--out", str(ws)])
    assert result.exit_code == 0, result.output
    info = json.loads(runner.invoke(app, ["info", str(ws), "--json"]).stdout)
    assert info["mismatches"] == {}
    assert (ws / "population.npz").read_bytes() == (baked / "population.npz").read_bytes()

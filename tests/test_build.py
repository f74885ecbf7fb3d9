"""`reefcli build`: one command through every stage, rerunning exactly what an edit changed,
with the same package bytes as a clean build.

The reef of these tests: four bundled species placed from an initial CSV on a gentle slope,
no growth steps, so an edit to one species' ecology changes that species' individuals alone.
"""

from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import run_cli, slope_inputs

SPECIES = ("porites_lobata", "montipora_capitata", "xenia_umbellata", "diadema_setosum")


def digests(folder: Path) -> dict[str, str]:
    return {p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert old in text, (path, old)
    path.write_text(text.replace(old, new, 1))


@pytest.fixture(scope="module")
def inputs(tmp_path_factory) -> Path:
    from reefcli.data import data_dir

    gen = np.random.default_rng(5)
    rows = ["x,y,species,age"] + [
        f"{gen.uniform(2, 22):.3f},{gen.uniform(2, 22):.3f},{SPECIES[i % 4]},5"
        for i in range(40)]
    root = slope_inputs(tmp_path_factory.mktemp("inputs"), SPECIES, rows, (3.0, 9.0))
    shutil.copytree(data_dir("grammars"), root / "grammars")
    return root


def build(inputs: Path, work: Path, *extra: str) -> dict:
    result = run_cli("build", inputs / "depth.exr", "--species", inputs / "species",
                     "--grammars", inputs / "grammars", "--initial", inputs / "initial.csv",
                     "--steps", "0", "--out", work, "--json", "-q", *extra)
    return json.loads(result.stdout)


def ran(data: dict) -> dict:
    """stage -> the species it recomputed (decode, bake), True (ran) or False (kept)."""
    return {name: (sorted(s["species"]) if s["ran"] and "species" in s else s["ran"])
            for name, s in data["stages"].items()}


@pytest.fixture(scope="module")
def base(inputs, tmp_path_factory, gl_ctx) -> tuple[Path, dict]:
    work = tmp_path_factory.mktemp("base") / "reef"
    return work, build(inputs, work, "--jobs", "2")


def fresh(tmp_path: Path, inputs: Path, base) -> tuple[Path, Path]:
    """Copies of the inputs and of the built workspace to edit."""
    mine = tmp_path / "inputs"
    shutil.copytree(inputs, mine)
    work = tmp_path / "reef"
    shutil.copytree(base[0], work)
    return mine, work


def test_a_first_build_runs_everything_and_validates(base):
    work, data = base
    assert ran(data) == {"simulate": True, "decode": sorted(SPECIES), "bake": sorted(SPECIES),
                         "thumbnails": True, "package": True}
    assert sorted(p.name for p in (work / "thumbnails").glob("*.png")) == [
        "clownfish.png", "floating.png", "seabed-1.png", "seabed-2.png"]
    assert (work / "package" / "reef.usda").is_file()
    assert sum(data["individuals"].values()) == 40
    assert data["triangles"]["potential"] > data["triangles"]["base"] > 0
    manifest = json.loads((work / "manifest.json").read_text())
    assert manifest["stages"]["package"]["validation"]["validators"] > 0


def test_nothing_changed_does_nothing_in_under_a_second(base, tmp_path, inputs):
    mine, work = fresh(tmp_path, inputs, base)
    before = digests(work)
    manifest = json.loads((work / "manifest.json").read_text())
    data = build(mine, work)
    assert data["nothing_changed"] and not any(ran(data).values())
    assert data["seconds"] < 1.0
    after = digests(work)
    # Only the build's cache of file hashes and the build's recorded settings (their paths)
    # may change: the copy moved every path.
    assert {k for k in after if after[k] != before.get(k)} <= {".build-hashes.json",
                                                               "manifest.json"}
    now = json.loads((work / "manifest.json").read_text())
    assert now["build"]["species"] == str((mine / "species").resolve())
    assert {k: v for k, v in now.items() if k != "build"} == \
        {k: v for k, v in manifest.items() if k != "build"}
    again = digests(work)
    build(mine, work)
    assert digests(work)["manifest.json"] == again["manifest.json"]  # unchanged: not written


def test_a_skin_edit_rebakes_that_species_alone(base, tmp_path, inputs):
    mine, work = fresh(tmp_path, inputs, base)
    edit(mine / "species" / "porites_lobata.yaml", "resolution: 1024", "resolution: 512")
    assert ran(build(mine, work)) == {"simulate": False, "decode": False,
                                      "bake": ["porites_lobata"], "thumbnails": True,
                                      "package": True}


def test_a_shape_edit_redecodes_that_species_alone(base, tmp_path, inputs):
    mine, work = fresh(tmp_path, inputs, base)
    edit(mine / "species" / "porites_lobata.yaml", "height: 0.6", "height: 0.5")
    assert ran(build(mine, work)) == {"simulate": False, "decode": ["porites_lobata"],
                                      "bake": [], "thumbnails": True, "package": True}


def test_a_grammar_edit_redecodes_the_species_that_use_it(base, tmp_path, inputs):
    mine, work = fresh(tmp_path, inputs, base)
    edit(mine / "grammars" / "massive.grammar", "param lobe_size = 0.42;",
         "param lobe_size = 0.5;")
    assert ran(build(mine, work)) == {"simulate": False, "decode": ["porites_lobata"],
                                      "bake": [], "thumbnails": True, "package": True}


def test_an_ecology_edit_resimulates_and_redoes_the_species_it_moved(base, tmp_path, inputs):
    mine, work = fresh(tmp_path, inputs, base)
    # Without --radius in the CSV every individual starts at its recruit radius: only the
    # sea urchins change.
    edit(mine / "species" / "diadema_setosum.yaml", "recruit_radius_m: 0.005",
         "recruit_radius_m: 0.006")
    assert ran(build(mine, work)) == {"simulate": True, "decode": ["diadema_setosum"],
                                      "bake": [], "thumbnails": True, "package": True}


def test_a_shader_edit_redoes_the_thumbnails_alone(base, tmp_path, inputs, monkeypatch):
    import reefcli.data
    import reefcli.gl.programs

    mine, work = fresh(tmp_path, inputs, base)
    shaders = tmp_path / "shaders"
    shutil.copytree(reefcli.data.data_dir("shaders"), shaders)
    with open(shaders / "post.glsl", "a") as fh:
        fh.write("\n// an edit\n")
    real = reefcli.data.data_dir
    patched = lambda kind: shaders if kind == "shaders" else real(kind)  # noqa: E731
    monkeypatch.setattr(reefcli.data, "data_dir", patched)
    monkeypatch.setattr(reefcli.gl.programs, "data_dir", patched)
    assert ran(build(mine, work)) == {"simulate": False, "decode": False, "bake": False,
                                      "thumbnails": True, "package": False}


def test_force_reruns_everything(base, tmp_path, inputs):
    mine, work = fresh(tmp_path, inputs, base)
    assert ran(build(mine, work, "--force")) == {
        "simulate": True, "decode": sorted(SPECIES), "bake": sorted(SPECIES),
        "thumbnails": True, "package": True}


def test_an_incremental_build_gives_the_bytes_of_a_clean_one(base, tmp_path, inputs):
    mine, work = fresh(tmp_path, inputs, base)
    edit(mine / "species" / "porites_lobata.yaml", "height: 0.6", "height: 0.5")
    edit(mine / "species" / "xenia_umbellata.yaml", "resolution: 256", "resolution: 128")
    edit(mine / "species" / "diadema_setosum.yaml", "recruit_radius_m: 0.005",
         "recruit_radius_m: 0.006")
    build(mine, work)
    clean = tmp_path / "clean"
    build(mine, clean, "--jobs", "1", "--no-views")
    assert digests(work / "package") == digests(clean / "package")


def test_jobs_do_not_change_the_package(base, tmp_path, inputs):
    single = tmp_path / "single"
    build(inputs, single, "--jobs", "1", "--no-views")
    assert digests(single / "package") == digests(base[0] / "package")


def test_an_oversized_run_stops_before_simulating(tmp_path, inputs):
    """A start over the limit is refused before the pilot run allocates it; a run whose
    pilot grows past it is refused with the estimate, before the simulation."""
    from types import SimpleNamespace

    from typer.testing import CliRunner

    from reefcli.cli.app import app
    from reefcli.errors import ReefError
    from reefcli.simulate.capacity import Estimate, check_capacity

    work = tmp_path / "reef"
    result = CliRunner().invoke(app, ["build", str(inputs / "depth.exr"), "--species",
                                      str(inputs / "species"), "--out", str(work),
                                      "--count", "400", "--max-individuals", "50", "-q"])
    assert result.exit_code == 2
    assert result.output.startswith("error: --count: 400 individuals to start from would ")
    assert "the limit is 50 (--max-individuals)" in result.output
    assert not (work / "population.npz").exists()
    grown = Estimate(final=900, peak=1200, wet_area_m2=576.0, pilot_area_m2=576.0, windows=4,
                     memory_bytes=2**30)
    dm = SimpleNamespace(depth=np.zeros((48, 48)), pixel_size=0.5)
    with pytest.raises(ReefError) as err:
        check_capacity(grown, 500, dm)
    message = str(err.value)
    assert message.startswith("this run would grow to about 1,200 individuals")
    assert "the limit is 500 (--max-individuals)" in message and "--region" in message


def test_build_with_no_arguments_builds_the_bundled_reef(tmp_path, monkeypatch, gl_ctx):
    monkeypatch.chdir(tmp_path)
    data = json.loads(run_cli("build", "--json", "-q").stdout)
    work = tmp_path / "reef"
    assert data["workspace"] == "reef" and all(s["ran"] for s in data["stages"].values())
    # 128,000 spread, grown 100 years: colonies, and the metre-wide patches of turf and crust
    # between them (84,500 with the bundled species)
    assert sum(data["individuals"].values()) > 75_000
    assert (work / "package" / "reef.usda").is_file()
    assert len(list((work / "thumbnails").glob("*.png"))) == 4
    manifest = json.loads((work / "manifest.json").read_text())
    assert manifest["stages"]["package"]["validation"]["validators"] > 0
    assert manifest["stages"]["terrain"]["parameters"] == {
        "preset": "fringing", "size": 1024, "pixel_size_m": 0.25}

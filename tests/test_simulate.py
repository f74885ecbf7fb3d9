"""The simulate stage end to end: workspace, USD stage, determinism and the model's ecology."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from reefcli.cli.app import app
from reefcli.simulate.model import Simulation
from reefcli.terrain import generate
from tests.conftest import REPO, fringing, write_depth

STEPS = 40


@pytest.fixture(scope="session")
def reef_exr(tmp_path_factory):
    """The bundled fringing preset at a test-friendly size: 384 m across at 1.5 m pixels."""
    path = tmp_path_factory.mktemp("terrain") / "depth.exr"
    return write_depth(path, np.nan_to_num(generate("fringing", 256, 1.5, 11), nan=0.0), 1.5)


@pytest.fixture(scope="session")
def workspace(reef_exr, tmp_path_factory):
    from typer.testing import CliRunner

    out = tmp_path_factory.mktemp("ws") / "reef"
    result = CliRunner().invoke(app, ["simulate", str(reef_exr), "--site", "fringing",
                                      "--steps", str(STEPS), "--count", "6000", "--seed", "5",
                                      "--out", str(out), "--plot", "--json"])
    assert result.exit_code == 0, result.output
    return out, json.loads(result.stdout)


def read_population(ws):
    with open(ws / "population.csv", newline="") as fh:
        return list(csv.DictReader(fh))


def test_csv_columns_exactly(workspace):
    ws, _summary = workspace
    header = (ws / "population.csv").read_text().splitlines()[0]
    assert header == "id,species,x,y,z,radius,vigor,age,growth"
    rows = read_population(ws)
    assert len(rows) > 100
    z = np.array([float(r["z"]) for r in rows])
    assert np.all(z < 0)  # on the seabed, below the surface
    ids = [int(r["id"]) for r in rows]
    assert ids == sorted(set(ids))


def test_json_summary_matches_outputs(workspace):
    ws, summary = workspace
    rows = read_population(ws)
    assert summary["individuals"] == len(rows)
    counts = {}
    for r in rows:
        counts[r["species"]] = counts.get(r["species"], 0) + 1
    assert {k: v for k, v in summary["species"].items() if v} == counts


def test_root_layer_is_a_valid_stage(workspace):
    from pxr import Usd, UsdGeom

    ws, summary = workspace
    stage = Usd.Stage.Open(str(ws / "reef.usda"))
    assert stage.GetDefaultPrim().GetPath() == "/Reef"
    assert UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.z
    assert UsdGeom.GetStageMetersPerUnit(stage) == 1.0
    assert Usd.ModelAPI(stage.GetDefaultPrim()).GetKind() == "assembly"
    assert stage.GetPrimAtPath("/Reef/Seabed").IsA(UsdGeom.Mesh)
    rows = read_population(ws)
    for sid, count in summary["species"].items():
        inst = UsdGeom.PointInstancer(stage.GetPrimAtPath(f"/Reef/Population/{sid}"))
        assert inst, sid
        positions = np.array(inst.GetPositionsAttr().Get())
        ids = np.array(inst.GetIdsAttr().Get())
        assert len(positions) == len(ids) == count
        expected = [r for r in rows if r["species"] == sid]
        assert ids.tolist() == [int(r["id"]) for r in expected]
        if count:
            np.testing.assert_allclose(positions[:, 0], [float(r["x"]) for r in expected],
                                       atol=1e-3)
            scales = np.array(inst.GetScalesAttr().Get())
            np.testing.assert_allclose(scales[:, 0], [float(r["radius"]) for r in expected],
                                       rtol=1e-4, atol=1e-5)
            vigor = UsdGeom.PrimvarsAPI(inst).GetPrimvar("vigor")
            assert vigor.GetInterpolation() == UsdGeom.Tokens.vertex
            assert len(vigor.Get()) == count
            # orientations are unit quaternions about +z
            q = np.array(inst.GetOrientationsAttr().Get(), dtype=np.float64)
            np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=2e-3)
            assert np.all(q[:, 0] == 0) and np.all(q[:, 1] == 0)
    # prototypes sit under an `over`: a plain traversal does not see them
    assert not any("Prototypes" in str(p.GetPath()) for p in stage.Traverse())


def test_manifest_records_inputs_parameters_outputs(workspace, reef_exr):
    from reefcli.io.hashing import sha256_file

    ws, _ = workspace
    manifest = json.loads((ws / "manifest.json").read_text())
    assert manifest["schema"] == "reefcli.manifest/1"
    entry = manifest["stages"]["simulate"]
    assert entry["inputs"]["depth"]["sha256"] == sha256_file(reef_exr)
    assert len(entry["inputs"]["species"]) >= 12
    assert entry["seed"] == 5 and entry["parameters"]["steps"] == STEPS
    for key in ("layer", "population_csv", "population_npz", "environment"):
        assert (ws / entry["outputs"][key]).is_file(), key
    for rel in entry["outputs"]["plots"] + entry["outputs"]["species"]:
        assert (ws / rel).is_file(), rel
    assert entry["stats"]["individuals"] > 0
    assert entry["timings"]["simulation_s"] > 0


def test_environment_exr_channels(workspace, bundled_species):
    from reefcli.io.exr import read_exr

    ws, _ = workspace
    image = read_exr(ws / "environment.exr")
    names = set(image.channels)
    assert {"depth", "light", "shear_stress"} <= names
    assert {f"growth.{s.id}" for s in bundled_species} <= names
    depth = image.channels["depth"]
    light = image.channels["light"]
    wet = np.isfinite(depth)
    np.testing.assert_allclose(light[wet], 1500.0 * np.exp(-0.08 * depth[wet]), rtol=1e-5)
    assert image.attribute("reef:pixelSize") == 1.5


def test_plots_are_pictures(workspace):
    import matplotlib.image as mpimg

    ws, _ = workspace
    for name in ("population", "environment_profile", "environment_maps", "history"):
        img = mpimg.imread(ws / "plots" / f"{name}.png")
        assert img.shape[0] > 300 and img[..., :3].std() > 0.05, name


def test_determinism_same_seed_same_bytes(reef_exr, tmp_path, runner):
    outs = []
    for k, seed in enumerate((9, 9, 10)):
        out = tmp_path / f"w{k}"
        result = runner.invoke(app, ["simulate", str(reef_exr), "--site", "fringing",
                                     "--steps", "8", "--count", "3000", "--seed", str(seed),
                                     "--out", str(out), "--quiet"])
        assert result.exit_code == 0, result.output
        outs.append((out / "population.csv").read_bytes())
    assert outs[0] == outs[1]
    assert outs[0] != outs[2]


def test_no_overlap_beyond_the_rule(simulation):
    allowed = simulation.rules.overlap_allowed
    assert simulation.max_overlap() <= allowed + 1e-9


def test_self_thinning_cover_plateaus(simulation):
    cover = np.array([h.cover.sum() for h in simulation.history])
    late = cover[-10:]
    assert late.mean() > 3 * cover[0]  # the reef filled in
    assert (late.max() - late.min()) / late.mean() < 0.05  # and levelled off
    # while the count of individuals kept turning over: births balance deaths
    births = np.array([h.births for h in simulation.history[-10:]])
    deaths = np.array([sum(h.deaths.values()) for h in simulation.history[-10:]])
    assert abs(births.sum() - deaths.sum()) < 0.2 * deaths.sum()


def test_zonation_follows_depth_preference(simulation, bundled_species):
    pop = simulation.population
    depth = simulation.env.depth
    row, col, _ = simulation.cells(pop.x, pop.y)
    d = depth[row, col]
    medians = {}
    for k, sp in enumerate(bundled_species):
        sel = pop.species == k
        if sel.sum() >= 30:
            medians[sp.id] = (sp.ecology.depth_preferred_m, float(np.median(d[sel])))
    assert len(medians) >= 8
    for a, (pa, ma) in medians.items():
        for b, (pb, mb) in medians.items():
            if pb - pa >= 8.0:
                assert ma < mb, f"{a} prefers {pa} m, {b} {pb} m, medians {ma:.1f} vs {mb:.1f}"


def _dominant(simulation, bundled_species, mask_fn):
    pop = simulation.population
    row, col, _ = simulation.cells(pop.x, pop.y)
    sel = mask_fn(simulation.env.depth[row, col])
    benthic = simulation.table.layer[pop.species] == 0
    area = np.bincount(pop.species[sel & benthic], weights=pop.radius[sel & benthic] ** 2,
                       minlength=len(bundled_species))
    return bundled_species[int(np.argmax(area))]


def test_shade_tolerant_species_dominate_deep_cells(simulation, bundled_species):
    top = _dominant(simulation, bundled_species, lambda d: d > 20.0)
    compensations = sorted(s.ecology.light_compensation for s in bundled_species
                           if s.ecology.layer == "benthic")
    assert top.ecology.light_compensation <= compensations[2], top.id


def test_wave_tolerant_species_dominate_the_flat(simulation, bundled_species):
    top = _dominant(simulation, bundled_species, lambda d: d < 2.0)
    tolerances = sorted((s.ecology.shear_tolerance_pa for s in bundled_species
                         if s.ecology.layer == "benthic"), reverse=True)
    assert top.ecology.shear_tolerance_pa >= tolerances[2], top.id


def test_recruits_settle_only_where_they_can_grow(simulation):
    pop = simulation.population
    young = pop.age <= 1
    assert young.any()
    assert np.all(pop.growth[young] > 0)


def test_rerun_replaces_the_workspace_and_failed_run_keeps_it(reef_exr, tmp_path, runner):
    out = tmp_path / "w"
    ok = runner.invoke(app, ["simulate", str(reef_exr), "--steps", "2", "--count", "500",
                             "--out", str(out), "--quiet"])
    assert ok.exit_code == 0
    # The workspace's lock (reefcli/formats/lock.py) is no part of it.
    before = {p.name: p.read_bytes() for p in out.iterdir()
              if p.is_file() and p.name != ".reefcli.lock"}
    bad = tmp_path / "bad.exr"
    bad.write_text("not exr")
    fail = runner.invoke(app, ["simulate", str(bad), "--steps", "2", "--out", str(out)])
    assert fail.exit_code == 2
    after = {p.name: p.read_bytes() for p in out.iterdir()
             if p.is_file() and p.name != ".reefcli.lock"}
    assert before == after
    assert not [p for p in out.rglob(".*tmp*")]


def test_initial_csv_places_the_given_individuals(ramp_exr, tmp_path, runner):
    init = tmp_path / "init.csv"
    init.write_text("x,y,species,radius,age\n10.5,5.25,montipora_capitata,0.3,4\n"
                    "40,50,annella_mollis,0.2,0\n\n32,20,porites_lobata,1.0,12\n")
    out = tmp_path / "w"
    result = runner.invoke(app, ["simulate", str(ramp_exr), "--initial", str(init), "--steps",
                                 "0", "--out", str(out), "--json"])
    assert result.exit_code == 0, result.output
    rows = read_population(out)
    got = [(r["species"], float(r["x"]), float(r["y"]), float(r["radius"]), int(r["age"]))
           for r in rows]
    assert got == [("montipora_capitata", 10.5, 5.25, 0.3, 4), ("annella_mollis", 40.0, 50.0,
                                                                0.2, 0),
                   ("porites_lobata", 32.0, 20.0, 1.0, 12)]
    # z is the seabed under each point: the ramp is 0.5 m at row 0 to 30 m at row 63
    assert float(rows[1]["z"]) == pytest.approx(-(0.5 + 29.5 * (50 - 0.5) / 63), abs=1e-3)


# -- hosted species: the clown anemonefish lives on its anemone ------------------------------
def _guests_and_hosts(sim, species, guest_id):
    ids = [s.id for s in species]
    guest = species[ids.index(guest_id)]
    host = ids.index(guest.ecology.host)
    pop = sim.population
    g, h = pop.species == ids.index(guest_id), pop.species == host
    gap = (np.hypot(pop.x[g][:, None] - pop.x[h][None], pop.y[g][:, None] - pop.y[h][None])
           - pop.radius[h][None])  # distance from each guest to each host's edge
    return guest, gap


def test_hosted_species_live_only_within_reach_of_a_living_host(simulation, bundled_species):
    guest, gap = _guests_and_hosts(simulation, bundled_species, "amphiprion_ocellaris")
    assert guest.ecology.host == "heteractis_magnifica"
    assert gap.shape[0] >= 20  # a population of clownfish lives on the reef
    assert np.all(gap.min(axis=1) <= guest.ecology.host_distance_m + 1e-9)
    # groups are small: no anemone keeps much more than its capacity (residents are
    # counted at their nearest anemone, so a cluster of anemones may share a few more)
    nearest = np.bincount(np.argmin(gap, axis=1))
    assert nearest.max() <= 2 * guest.ecology.host_capacity
    # and they recruit there: young fish too
    k = [s.id for s in bundled_species].index("amphiprion_ocellaris")
    assert np.any(simulation.population.age[simulation.population.species == k] <= 2)


def test_hosted_species_die_when_their_host_is_gone(bundled_species):
    env, site = fringing(64, bundled_species)
    sim = Simulation(env, bundled_species, site, seed=3)
    sim.seed_random(3000)
    ids = [s.id for s in bundled_species]
    guests = sim.population.species == ids.index("amphiprion_ocellaris")
    assert guests.sum() > 10
    _guest, gap = _guests_and_hosts(sim, bundled_species, "amphiprion_ocellaris")
    assert np.all(gap.min(axis=1) <= 0.1 + 1e-9)  # the initial spread sits them on hosts
    # every anemone dies: its fish go with it in the next step
    host = sim.population.species == ids.index("heteractis_magnifica")
    sim.population = sim.population.select(~host)
    stats = sim.step()
    assert stats.deaths["host"] >= guests.sum() - stats.deaths["mortality"] - \
        stats.deaths["age"] - stats.deaths["size"]
    assert not np.any(sim.population.species == ids.index("amphiprion_ocellaris"))


def test_unknown_host_species_is_an_error_naming_file_and_field(tmp_path, runner, ramp_exr):
    from reefcli.data import data_dir
    from reefcli.errors import ReefError
    from reefcli.species import load_species_dir

    folder = tmp_path / "species"
    folder.mkdir()
    for path in sorted(data_dir("species").glob("*.yaml")):
        text = path.read_text()
        if path.stem == "amphiprion_ocellaris":
            text = text.replace("host: heteractis_magnifica", "host: heteractis_magnifca")
        (folder / path.name).write_text(text)
    bad = folder / "amphiprion_ocellaris.yaml"
    known = ", ".join(sorted(p.stem for p in folder.glob("*.yaml")))
    message = (f"{bad}: ecology.host: unknown host species 'heteractis_magnifca' "
               f"(the species are {known})")
    with pytest.raises(ReefError) as err:
        load_species_dir(folder)
    assert str(err.value) == message
    result = runner.invoke(app, ["simulate", str(ramp_exr), "--species", str(folder),
                                 "--steps", "1", "--out", str(tmp_path / "w")])
    assert result.exit_code == 2
    assert message in " ".join(result.output.split())


def test_host_fields_go_together(tmp_path):
    from reefcli.errors import ReefError
    from reefcli.species import load_species

    text = (REPO / "species" / "amphiprion_ocellaris.yaml").read_text()
    path = tmp_path / "amphiprion_ocellaris.yaml"
    path.write_text(text.replace("  host_distance_m: 0.1\n", ""))
    with pytest.raises(ReefError, match="host and host_distance_m go together"):
        load_species(path)
    path.write_text(text.replace("host: heteractis_magnifica", "host: amphiprion_ocellaris"))
    with pytest.raises(ReefError, match="'amphiprion_ocellaris' cannot be its own host"):
        load_species(path)


def test_simulation_needs_the_host_among_its_species(bundled_species):
    from reefcli.errors import ReefError

    without = [s for s in bundled_species if s.id != "heteractis_magnifica"]
    env, site = fringing(32, without)
    with pytest.raises(ReefError) as err:
        Simulation(env, without, site, seed=1)
    assert str(err.value).startswith("amphiprion_ocellaris: ecology.host: host species "
                                     "'heteractis_magnifica' is not among the simulated "
                                     "species (")

"""The soft parts of a baked reef as chains (reefcli/dynamics/reef_chains.py) and the species'
``dynamics`` section."""

from __future__ import annotations

import numpy as np
import pytest

from reefcli.errors import ReefError
from tests.conftest import slope_inputs

SPECIES = ("heteractis_magnifica", "xenia_umbellata", "porites_lobata", "amphiprion_ocellaris")


@pytest.fixture(scope="module")
def baked(tmp_path_factory):
    from reefcli.formats.baked import load_baked
    from reefcli.pipeline import Reef, run_until
    from reefcli.report import Reporter

    rows = ["x,y,species,radius,age"]
    for k, sid in enumerate(SPECIES[:3]):
        for y in (3.0, 17.0):
            rows.append(f"{4.0 + 6 * k},{y},{sid},{(0.3, 0.15, 0.5)[k]},5")
    # Two clown fish at the anemones (x = 4 m), one 20 cm off each.
    rows += ["4.2,3.0,amphiprion_ocellaris,0.04,2", "4.0,17.2,amphiprion_ocellaris,0.04,2"]
    # A slope from 2 m to 14 m along +y: shallow and deep individuals of each species.
    root = slope_inputs(tmp_path_factory.mktemp("soft"), SPECIES, rows, (2.0, 14.0), cells=40)
    ws = root / "reef"
    run_until(Reef(work=ws, depth=root / "depth.exr", species=root / "species", steps=0,
                   initial=root / "initial.csv", variants=2, jobs=1), "bake",
              Reporter(quiet=True))
    return load_baked(ws)


def test_soft_species_give_posed_chains_without_contacts_at_rest(baked):
    from reefcli.dynamics import kernels
    from reefcli.dynamics.reef_chains import reef_chains

    chains, owner = reef_chains(baked)
    soft = {baked.species_ids[int(baked.pop.species[i])] for i in owner.tolist()}
    assert soft == {"heteractis_magnifica", "xenia_umbellata"}  # porites is not soft
    assert len(owner) == len(chains.chain_start) - 1 and len(chains) > 100
    # A chain's root is its decoded root, scaled, turned by the yaw and set on the bed.
    sid = "heteractis_magnifica"
    arrays = baked.decoded[sid]
    members = baked.individuals(sid)
    first = int(np.flatnonzero(owner == members[0])[0])
    k = 0
    variant, scale = int(arrays["variant"][k]), float(arrays["scale"][k])
    c = int(np.flatnonzero(arrays["chain_variant"] == variant)[0])
    p = arrays["chain_points"][arrays["chain_offsets"][c]] * scale
    yaw = float(baked.pop.yaw[members[0]])
    turned = [p[0] * np.cos(yaw) - p[1] * np.sin(yaw), p[0] * np.sin(yaw) + p[1] * np.cos(yaw),
              p[2]]
    base = [baked.pop.x[members[0]], baked.pop.y[members[0]], baked.z[members[0]]]
    assert chains.rest[chains.chain_start[first]] == pytest.approx(np.add(turned, base))
    x, v = chains.rest.copy(), np.zeros_like(chains.rest)
    assert kernels.collide(x, v, chains.cluster_start, chains.chain_of, chains.pinned,
                           chains.contact, 1) == 0


def test_shallow_individuals_of_a_species_sway_more(baked):
    from reefcli.dynamics.reef_chains import reef_chains
    from reefcli.dynamics.solver import Solver

    sid = "xenia_umbellata"
    members = baked.individuals(sid)
    shallow, deep = sorted(members.tolist(), key=lambda i: baked.pop.y[i])
    chains, owner = reef_chains(baked, individuals=np.array([shallow, deep]))
    amp = np.linalg.norm(chains.surge_amp, axis=1)
    on = np.repeat(owner, np.diff(chains.chain_start))
    assert amp[on == shallow].min() > amp[on == deep].max() > 0
    solver = Solver(chains, period_s=10.0, collisions=False)
    reach = np.zeros(len(chains))
    for _ in range(30):
        solver.advance(int(0.2 / solver.h))
        reach = np.maximum(reach, np.linalg.norm(solver.x - chains.rest, axis=1))
    assert reach[on == shallow].max() > 1.3 * reach[on == deep].max() > 0


def test_the_dynamics_section_takes_its_grammar_defaults_and_reports_errors(tmp_path):
    from reefcli.data import data_dir
    from reefcli.dynamics.schema import GRAMMAR_DEFAULTS, dynamics_section
    from reefcli.species.load import load_species

    anemone = load_species(data_dir("species") / "heteractis_magnifica.yaml")
    assert dynamics_section(anemone).stiffness == GRAMMAR_DEFAULTS["actiniaria"]["stiffness"]
    assert not dynamics_section(load_species(data_dir("species") / "porites_lobata.yaml")).soft
    text = (data_dir("species") / "heteractis_magnifica.yaml").read_text()
    bad = tmp_path / "heteractis_magnifica.yaml"
    bad.write_text(text + "dynamics:\n  stiffness: -3\n")
    with pytest.raises(ReefError, match=r"heteractis_magnifica.yaml:\d+: dynamics.stiffness"):
        dynamics_section(load_species(bad), bad)
    bad.write_text(text + "dynamics:\n  stifness: 3\n")
    with pytest.raises(ReefError, match=r"heteractis_magnifica.yaml:\d+: dynamics.stifness"):
        dynamics_section(load_species(bad), bad)
    fine = tmp_path / "ok" / "heteractis_magnifica.yaml"
    fine.parent.mkdir()
    fine.write_text(text + "dynamics:\n  shelter: 0.5\n")
    assert dynamics_section(load_species(fine), fine).shelter == 0.5


def test_the_reef_s_clown_fish_keep_to_their_anemones(baked):
    from reefcli.dynamics.reef_fish import coral_cylinders, reef_school

    school, fish = reef_school(baked, seed=3)
    assert sorted(baked.species_ids[int(baked.pop.species[i])] for i in fish) == [
        "amphiprion_ocellaris"] * 2
    coral, index = coral_cylinders(baked)
    anemones = set(baked.individuals("heteractis_magnifica").tolist())
    assert all(int(index[h]) in anemones for h in school.host)  # each has its host
    hosts = coral[school.host]
    assert np.hypot(*(school.start[:, :2] - hosts[:, :2]).T).max() < 0.25
    far = 0.0
    for _ in range(40):
        school.run_to(school.t + 0.5)
        far = max(far, float(np.linalg.norm(school.pos - school.home, axis=1).max()))
    assert far < 2 * school.params["home_radius"].max()

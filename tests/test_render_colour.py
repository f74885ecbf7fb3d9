"""Colour from colony to colony (reefcli/colors.py individual_colors, drawn by the renderer):
within the species file's ranges, a function of the seed and the id alone, paler with stress
and youth, and visible per individual in a frame (measured through the ID pass)."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.colors import rgb_to_hsv

from reefcli.colors import PALE, hex_rgb, individual_colors
from reefcli.species.schema import ColorVariation

COLOR = "#c2b84f"  # Porites lobata's cream


def test_colours_stay_within_the_ranges():
    v = ColorVariation(hue_deg=10.0, saturation=0.2, value=0.1, stress_pale=0.0,
                       young_pale=0.0)
    ids = np.arange(20_000)
    got = rgb_to_hsv(individual_colors(COLOR, v, 3, ids, np.ones(len(ids)), np.full(len(ids),
                                                                                     99)))
    base = rgb_to_hsv(hex_rgb(COLOR))
    dh = (got[:, 0] - base[0] + 0.5) % 1.0 - 0.5
    assert np.abs(dh).max() <= 10.0 / 360 + 1e-9 and np.abs(dh).max() > 9.5 / 360
    assert np.abs(got[:, 1] / base[1] - 1).max() <= 0.2 + 1e-9
    assert np.abs(got[:, 2] / base[2] - 1).max() <= 0.1 + 1e-9
    # Spread over the whole range, not piled up: about uniform.
    assert abs(np.mean(np.abs(dh)) - 5.0 / 360) < 0.2 / 360


def test_an_individuals_colour_depends_on_the_seed_and_its_id_alone():
    v = ColorVariation()
    ids = np.array([5, 17, 2**40 + 3, 2**62 - 1])
    vigor, age = np.full(4, 0.8), np.full(4, 30)
    whole = individual_colors(COLOR, v, 9, ids, vigor, age)
    alone = individual_colors(COLOR, v, 9, ids[2:3], vigor[2:3], age[2:3])
    assert np.array_equal(whole[2:3], alone)  # whoever else is in the reef
    assert not np.allclose(whole, individual_colors(COLOR, v, 10, ids, vigor, age))
    assert np.array_equal(whole, individual_colors(COLOR, v, 9, ids, vigor, age))


@pytest.mark.parametrize(("vigor", "age", "pale"), [
    (1.0, 1000, 0.0), (0.5, 1000, 0.0), (0.25, 1000, 0.175), (0.0, 1000, 0.35),
    (1.0, 0, 0.15)])
def test_stress_and_youth_pale_a_colony(vigor, age, pale):
    """No variation: the colour moves from the species' towards the bleached white by the
    documented share (stress_pale below vigor 0.5, young_pale fading with age)."""
    v = ColorVariation(hue_deg=0, saturation=0, value=0)
    got = individual_colors(COLOR, v, 1, np.array([7]), np.array([vigor]), np.array([age]))[0]
    want = hex_rgb(COLOR) + (PALE - hex_rgb(COLOR)) * pale
    assert got == pytest.approx(want, abs=1e-9)


def test_the_species_file_sets_the_ranges(tmp_path):
    """material.variation is read from the species file; a range out of bounds is named."""
    import yaml

    from reefcli.errors import ReefError
    from reefcli.io.yamlfile import load_model
    from reefcli.species.schema import Species
    from tests.conftest import REPO

    data = yaml.safe_load((REPO / "species" / "porites_lobata.yaml").read_text())
    data["material"]["variation"] = {"hue_deg": 25, "value": 0.3}
    good = tmp_path / "porites_lobata.yaml"
    good.write_text(yaml.safe_dump(data))
    v = load_model(good, Species).material.variation
    assert (v.hue_deg, v.value, v.saturation) == (25, 0.3, ColorVariation().saturation)
    data["material"]["variation"] = {"hue_deg": 200}
    good.write_text(yaml.safe_dump(data))
    with pytest.raises(ReefError, match=r"material\.variation\.hue_deg"):
        load_model(good, Species)


@pytest.fixture(scope="module")
def mounds(tmp_path_factory):
    """A 24 m slope with 36 Porites mounds in a 6 x 6 grid, built to bake (no growth)."""
    from tests.conftest import run_cli, slope_inputs

    rows = ["x,y,species,radius,age"] + [f"{6 + 2.2 * (k % 6):.2f},{6 + 2.2 * (k // 6):.2f},"
                                         f"porites_lobata,0.7,40" for k in range(36)]
    root = slope_inputs(tmp_path_factory.mktemp("mounds"), ("porites_lobata",), rows,
                        (4.0, 5.0))
    run_cli("build", root / "depth.exr", "--species", root / "species", "--initial",
            root / "initial.csv", "--steps", "0", "--out", root / "reef", "--no-views",
            "--until", "bake", "--jobs", "1", "-q")
    return root / "reef"


def _mound_colours(ctx, reef, plain_tints: bool) -> np.ndarray:
    """The mean colour of each mound's pixels seen from above (found through the ID pass),
    with the reef's own colours or (``plain_tints``) every mound in the species colour."""
    from reefcli.render.camera import Camera
    from reefcli.render.frame import Renderer
    from reefcli.render.ids import render_ids
    from reefcli.render.look import Look

    if plain_tints:
        reef._tints = np.ones((len(reef.pop.x), 3), np.float32)
    renderer = Renderer(ctx, reef)
    camera = Camera((11.5, 11.5, -0.3), 0.0, -90.0, 90.0, 320, 320, far=60.0)
    look = Look().plain()
    frame = renderer.render(camera, 0.0, look, impostors=False)
    ids = render_ids(renderer, camera, look)
    renderer.release()
    assert ctx.error == "GL_NO_ERROR"
    seen = [i for i in np.unique(ids.individual[ids.individual >= 0])
            if (ids.individual == i).sum() >= 50]
    assert len(seen) >= 12
    return np.array([frame.image[ids.individual == i].mean(axis=0) for i in seen])


def test_colonies_of_a_species_differ_in_a_frame(gl_ctx, mounds):
    """The standard deviation of the mounds' mean colours is well above zero, and well above
    what the same mounds show in one colour (their shapes and the light alone)."""
    from reefcli.render.scene import load_reef

    varied = np.std(_mound_colours(gl_ctx, load_reef(mounds), False), axis=0)
    same = np.std(_mound_colours(gl_ctx, load_reef(mounds), True), axis=0)
    assert varied.max() > 3.0, varied  # 8-bit levels
    assert varied.max() > 1.5 * same.max(), (varied, same)

"""Shared fixtures: small depth maps, the bundled species, and a CLI runner."""

from __future__ import annotations

import contextlib
from pathlib import Path

import numpy as np
import pytest

from reefcli.io.exr import write_exr

REPO = Path(__file__).resolve().parent.parent


@pytest.fixture(autouse=True, scope="session")
def strict_mode():
    """Library self-checks (reefcli.strict) are on for the whole suite."""
    import reefcli.strict

    reefcli.strict.enabled = True
    yield
    reefcli.strict.enabled = False


@pytest.fixture
def runner():
    from typer.testing import CliRunner

    return CliRunner()


_GL: dict = {}  # the session's context, once a test asked for it


@pytest.fixture(scope="session")
def gl_ctx():
    """One headless OpenGL 4.3+ context for the GL tests (EGL: Mesa llvmpipe or a GPU)."""
    try:
        import moderngl

        ctx = moderngl.create_context(standalone=True, backend="egl", require=430)
    except Exception as exc:  # no EGL / no GL 4.3 driver on this machine
        pytest.skip(f"no headless OpenGL 4.3 context through EGL: {exc}")
    _GL["ctx"] = ctx
    yield ctx
    _GL.clear()
    ctx.release()


@pytest.fixture(autouse=True)
def _gl_current(request):
    """The session's GL context is current again after every test, and a test that used it
    leaves no GL error behind. A command run in-process (`reefcli render`) makes its own
    context current and releases it; the GL calls after it (the next test, a module
    fixture's teardown) must go to this one. GL errors stick until read, so an unchecked one
    would fail whichever test reads next."""
    yield
    ctx = _GL.get("ctx")
    if ctx is None:
        return
    ctx.__enter__()  # make it current (glcontext keeps the previous one; never restored)
    if "gl_ctx" in request.fixturenames:
        error = ctx.error
        assert error == "GL_NO_ERROR", f"{request.node.name} left {error}"


@pytest.fixture(scope="session")
def bundled_species():
    from reefcli.species import load_species_dir

    return [s for _p, s in load_species_dir()]


LONG_STEPS = 130  # long enough for the cover to level off (slow corals: cm per year)


def fringing(size: int, species):
    """(environment, site) of the fringing preset, ``size`` cells of 2 m (terrain seed 11)."""
    from reefcli.ecology.environment import compute_environment
    from reefcli.site import resolve_site
    from reefcli.terrain import generate

    site, _ = resolve_site("fringing")
    return compute_environment(generate("fringing", size, 2.0, 11), 2.0, site, species), site


@pytest.fixture(scope="session")
def simulation(bundled_species):
    """The fringing preset, 256 m across at 2 m pixels, after LONG_STEPS years."""
    from reefcli.simulate.model import Simulation

    env, site = fringing(128, bundled_species)
    sim = Simulation(env, bundled_species, site, seed=5)
    sim.seed_random(5000)
    sim.run(LONG_STEPS)
    return sim


def write_depth(path: Path, depth: np.ndarray, pixel_size: float | None = 1.0,
                channel: str = "depth") -> Path:
    attrs = {"reef:pixelSize": float(pixel_size)} if pixel_size is not None else {}
    write_exr(path, {channel: depth}, attrs)
    return path


def slope_inputs(root: Path, species: tuple[str, ...], rows: list[str],
                 depth_m: tuple[float, float], cells: int = 48, pixel: float = 0.5) -> Path:
    """A small reef's inputs under ``root``: ``depth.exr`` sloping from ``depth_m[0]`` to
    ``depth_m[1]`` metres along +y (``cells`` square at ``pixel`` m), ``species/`` with
    copies of the bundled files of ``species``, and ``initial.csv`` of ``rows`` (its header
    first). Returns ``root``."""
    import shutil

    from reefcli.data import data_dir

    depth = np.repeat(np.linspace(*depth_m, cells, dtype=np.float32)[:, None], cells, axis=1)
    write_depth(root / "depth.exr", depth, pixel)
    (root / "species").mkdir()
    for sid in species:
        shutil.copy(data_dir("species") / f"{sid}.yaml", root / "species")
    (root / "initial.csv").write_text("\n".join(rows) + "\n")
    return root


@pytest.fixture
def ramp_exr(tmp_path) -> Path:
    """A 64x64 slope from 0.5 m (south) to 30 m (north) at 1 m pixels."""
    depth = np.repeat(np.linspace(0.5, 30.0, 64, dtype=np.float32)[:, None], 64, axis=1)
    return write_depth(tmp_path / "ramp.exr", depth)


@pytest.fixture(scope="session")
def x_display():
    """A real X server for window tests (reefcli.preview.xvfb): 24-bit, 1920x1080. Skipped
    where Xvfb is not installed, unless REEFCLI_REQUIRE_XVFB is set (CI sets it, after
    installing Xvfb)."""
    import os

    from reefcli.errors import ReefError
    from reefcli.preview.xvfb import NoXvfb, virtual_display

    try:
        with virtual_display() as display:
            yield display
    except NoXvfb as exc:
        if os.environ.get("REEFCLI_REQUIRE_XVFB"):
            pytest.fail(f"{exc} (REEFCLI_REQUIRE_XVFB is set)")
        pytest.skip(str(exc))
    except ReefError as exc:
        pytest.fail(str(exc))


@contextlib.contextmanager
def numba_threads(count: int):
    """numba's parallel kernels on ``count`` threads inside the block (the determinism tests
    compare one thread against all)."""
    import numba

    before = numba.get_num_threads()
    numba.set_num_threads(count)
    try:
        yield
    finally:
        numba.set_num_threads(before)


# -- small workspaces, built once per session; copy one before changing it ------------------
def run_cli(*args: str):
    """Invoke reefcli in-process and insist it succeeded."""
    from typer.testing import CliRunner

    from reefcli.cli.app import app

    result = CliRunner().invoke(app, [str(a) for a in args])
    assert result.exit_code == 0, result.output
    return result


def copy_workspace(source: Path, target: Path) -> Path:
    import shutil

    shutil.copytree(source, target)
    return target


@pytest.fixture(scope="session")
def simulated_reef(tmp_path_factory) -> Path:
    """A 96 px fringing reef at 2 m, 1,500 individuals of every bundled species, 25 steps."""
    from reefcli.pipeline import Reef, run_until
    from reefcli.report import Reporter
    from reefcli.terrain import generate

    root = tmp_path_factory.mktemp("simulated")
    exr = write_depth(root / "depth.exr", np.nan_to_num(generate("fringing", 96, 2.0, 3)), 2.0)
    ws = root / "reef"
    run_until(Reef(work=ws, depth=exr, site="fringing", steps=25, count=1500, seed=2),
              "simulate", Reporter(quiet=True))
    return ws


@pytest.fixture(scope="session")
def decoded_reef(simulated_reef, tmp_path_factory) -> Path:
    """simulated_reef decoded into 6 variants per species (tips of every kind)."""
    from reefcli.pipeline import Reef, run_until
    from reefcli.report import Reporter

    ws = copy_workspace(simulated_reef, tmp_path_factory.mktemp("decoded") / "reef")
    run_until(Reef(work=ws, variants=6, jobs=2), "decode", Reporter(quiet=True),
              first="decode")
    return ws


@pytest.fixture(scope="session")
def small_baked_reef(tmp_path_factory) -> Path:
    """A 16 m crop of the bundled reef built up to bake, 40 individuals: every command has
    what it reads. Copy it before changing it."""
    work = tmp_path_factory.mktemp("small-baked") / "reef"
    run_cli("build", "--region", "184,40,200,56", "--count", "40", "--steps", "0", "--until",
            "bake", "--jobs", "1", "-q", "--out", work)
    return work


# -- a tiled reef: 512 m x 256 m at 2 m cells, two tiles of 256 m --------------------------
# A guest, its host and a large coral: larvae, strips and guests all cross tile borders.
TILE_SPECIES = ("amphiprion_ocellaris", "heteractis_magnifica", "porites_lobata")


@pytest.fixture(scope="session")
def tiled_inputs(tmp_path_factory):
    import shutil

    from reefcli.terrain import generate

    root = tmp_path_factory.mktemp("tiled")
    depth = np.nan_to_num(generate("fringing", 256, 2.0, 11), nan=0.0)[:128]
    folder = root / "species"
    folder.mkdir()
    for sid in TILE_SPECIES:
        shutil.copy(REPO / "species" / f"{sid}.yaml", folder / f"{sid}.yaml")
    return write_depth(root / "depth.exr", depth, 2.0), folder


def tiled_build(inputs, out, *extra):
    """`reefcli build` of the tiled reef (6 steps), in-process."""
    from typer.testing import CliRunner

    from reefcli.cli.app import app

    depth, species = inputs
    return CliRunner().invoke(app, ["build", str(depth), "--species", str(species),
                                    "--site", "fringing", "--steps", "6", "--count", "400",
                                    "--tile-size", "256", "--no-views", "--out", str(out),
                                    "--quiet", *extra])


@pytest.fixture(scope="session")
def serial_build(tiled_inputs, tmp_path_factory):
    """The tiled reef built in one process: its workspace (the package in package/)."""
    out = tmp_path_factory.mktemp("serial") / "reef"
    result = tiled_build(tiled_inputs, out)
    assert result.exit_code == 0, result.output
    return out

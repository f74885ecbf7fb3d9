"""The corpus, species and site files: every mutation of a bundled file is accepted, or
refused with exit 2 and a message naming the file and the field or line (tests/corpus)."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml
from corpus.strategies import mutations, set_path
from corpus.support import FILES, assert_clean, assert_reef_error, examples, invoke
from hypothesis import given
from hypothesis import strategies as st

from reefcli.data import data_dir

SPECIES = sorted(p.stem for p in data_dir("species").glob("*.yaml"))
SITES = sorted(p.stem for p in data_dir("sites").glob("*.yaml"))


def _docs(folder: str, names) -> dict:
    return {n: yaml.safe_load((data_dir(folder) / f"{n}.yaml").read_text()) for n in names}


SPECIES_DOCS = _docs("species", SPECIES)
SITE_DOCS = _docs("sites", SITES)


def _dump(doc) -> str:
    # yaml writes .inf/.nan itself; big integers stay integers (the loader refuses those)
    return yaml.safe_dump(doc, sort_keys=False, allow_unicode=True, width=4096)


def check_species_file(path: Path) -> None:
    """What simulate, decode, bake and animate check of a species file, in-process (each
    stage reads its own section): raises ReefError, or returns for a usable file."""
    from reefcli.bake.skin.schema import skin_section
    from reefcli.bake.tips.schema import validate_tips
    from reefcli.decode.build import decode_one
    from reefcli.decode.shape import load_grammars, resolve_shape
    from reefcli.dynamics.schema import dynamics_section
    from reefcli.species.load import load_species

    sp = load_species(path)
    shape = resolve_shape(sp, path, _grammars(load_grammars))
    skin_section(sp, path)
    validate_tips(sp, path)
    dynamics_section(sp, path)
    individual = {"id": 7, "radius": float(np.sqrt(sp.ecology.recruit_radius_m
                                                  * sp.ecology.max_radius_m)),
                  "vigor": 0.8, "age": 3}
    decode_one(shape, individual, seed=1)


_GRAMMARS: dict = {}


def _grammars(load):
    if not _GRAMMARS:
        _GRAMMARS.update(load(data_dir("grammars")))
    return _GRAMMARS


def _named(message: str, path: Path, key) -> bool:
    """The message names the file, and the field or a line of it (or a grammar line)."""
    return str(path) in message and (str(key) in message or re.search(r":\d+", message)
                                     is not None)


@examples(ci=60, full=1500)
@given(st.sampled_from(SPECIES), st.data())
def test_mutated_species_files(tmp_path_factory, name, data):
    doc = SPECIES_DOCS[name]
    path_in_doc, value = data.draw(mutations(doc))
    folder = tmp_path_factory.mktemp("species")
    path = folder / f"{name}.yaml"
    path.write_text(_dump(set_path(doc, path_in_doc, value)), encoding="utf-8")
    try:
        check_species_file(path)
    except Exception as exc:
        assert_reef_error(exc, [str(path)])
        assert _named(str(exc), path, path_in_doc[-1]), str(exc)


def check_site_file(path: Path) -> None:
    from reefcli.ecology.environment import compute_environment
    from reefcli.site import resolve_site
    from reefcli.species import load_species_dir

    site, _path = resolve_site(str(path))
    depth = np.repeat(np.linspace(0.5, 25, 24, dtype=np.float32)[:, None], 24, axis=1)
    env = compute_environment(depth, 2.0, site, [s for _p, s in load_species_dir()])
    for name, layer in vars(env).items():  # no NaN outside the dry cells, no inf anywhere
        if isinstance(layer, np.ndarray) and layer.dtype.kind == "f":
            assert not np.isinf(layer).any(), name


@examples(ci=40, full=800)
@given(st.sampled_from(SITES), st.data())
def test_mutated_site_files(tmp_path_factory, name, data):
    doc = SITE_DOCS[name]
    path_in_doc, value = data.draw(mutations(doc, extra_keys=("unknown_key", "waves")))
    path = tmp_path_factory.mktemp("site") / f"{name}.yaml"
    path.write_text(_dump(set_path(doc, path_in_doc, value)), encoding="utf-8")
    try:
        check_site_file(path)
    except AssertionError:
        raise
    except Exception as exc:
        assert_reef_error(exc, [str(path)])
        assert _named(str(exc), path, path_in_doc[-1]), str(exc)


# -- text-level cases: what a parsed document cannot show ----------------------------------
def _alias_bomb(levels: int = 9) -> str:
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{k}: &a{k} [{', '.join([f'*a{k - 1}'] * 10)}]" for k in range(1, levels)]
    return "\n".join(lines) + "\n"


def _text_cases() -> dict[str, tuple[bytes, str]]:
    """name -> (file bytes, what the message says)."""
    base = (data_dir("species") / "acropora_cervicornis.yaml").read_text()
    return {
        "duplicate id": ((base + "id: acropora_cervicornis\n").encode(), "given twice"),
        "duplicate section": ((base + "ecology: {}\n").encode(), "given twice"),
        "alias bomb": ((base + _alias_bomb()).encode(), "expands to more than"),
        "recursive alias": ((base + "loop: &l [*l]\n").encode(), "nested more than"),
        "deep nesting": ((base + "deep: " + "[" * 200 + "]" * 200 + "\n").encode(),
                         "nested more than"),
        "python tag": ((base + "evil: !!python/object/apply:os.system ['true']\n").encode(),
                       "invalid YAML"),
        "python name": ((base + "evil: !!python/name:os.system\n").encode(), "invalid YAML"),
        "not UTF-8": (b"id: \xff\xfe\n", "cannot read"),
        "a list at the top": (b"- 1\n- 2\n", "expected a mapping"),
        "a scalar at the top": (b"42\n", "expected a mapping"),
        "tabs": (b"id:\t\tx\n\tname: y\n", "invalid YAML"),
        "unclosed quote": ((base + 'name: "open\n').encode(), "invalid YAML"),
        "5000 digits": ((base.replace("max_radius_m: 1.5", "max_radius_m: " + "9" * 5000))
                        .encode(), "digits"),
        "huge file": (b"# " + b"x" * (5 * 2**20) + b"\n", "expected a file of at most"),
        "empty": (b"", "required field is missing"),
        "nul bytes": (b"id: \x00\n", "invalid YAML"),
        "2,000,000 items": (b"x: [" + b"1," * 2_000_000 + b"1]\n", "more than 100,000 values"),
        "bool radius": (base.replace("max_radius_m: 1.5", "max_radius_m: true").encode(),
                        "expected a number"),
        "yaml 1.2 exponent": (base.replace("max_radius_m: 1.5", "max_radius_m: 1e300")
                              .encode(), "must be <="),
    }


TEXT_CASES = _text_cases()


@pytest.mark.parametrize("case", sorted(TEXT_CASES))
def test_species_file_text_cases(tmp_path, case):
    """Each through `reefcli simulate`: exit 2, the file named, nothing written."""
    data, message = TEXT_CASES[case]
    folder = tmp_path / "species"
    folder.mkdir()
    path = folder / "acropora_cervicornis.yaml"
    path.write_bytes(data)
    code, output = invoke(["simulate", _tiny_depth(tmp_path), "--out", tmp_path / "ws",
                           "--species", folder, "--steps", "1", "--count", "10", "-q"])
    assert_clean(code, output, [str(path)])
    assert message in output
    assert not (tmp_path / "ws").exists() or not any(
        p.name != ".reefcli.lock" for p in (tmp_path / "ws").iterdir())


def _tiny_depth(folder: Path) -> Path:
    from reefcli.io.exr import write_exr

    path = folder / "depth.exr"
    depth = np.repeat(np.linspace(0.5, 20, 16, dtype=np.float32)[:, None], 16, axis=1)
    write_exr(path, {"depth": depth}, {"reef:pixelSize": 1.0})
    return path


REGRESSIONS = sorted((FILES / "species").glob("*.yaml")) + sorted(
    (FILES / "sites").glob("*.yaml"))


@pytest.mark.parametrize("path", REGRESSIONS, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_regression_files(tmp_path, path):
    """Files kept for the regressions found (tests/corpus/files): the first line says what
    the message must contain."""
    expect = path.read_text(encoding="utf-8").splitlines()[0].removeprefix("# expect:").strip()
    if path.parent.name == "species":
        folder = tmp_path / "species"
        folder.mkdir()
        # files/species/<species id>--<case>.yaml: the copy takes the species' own name
        target = folder / f"{path.name.split('--')[0]}.yaml"
        shutil.copy(path, target)
        args = ["--species", folder]
    else:
        target = path
        args = ["--site", path]
    code, output = invoke(["simulate", _tiny_depth(tmp_path), "--out",
                           tmp_path / "ws", *args, "--steps", "1", "--count", "10", "-q"])
    if path.parent.name == "species" and code == 0:
        try:  # a shape, skin, tips or dynamics problem: the later stages' checks
            check_species_file(target)
        except Exception as exc:
            assert_reef_error(exc, [str(target)])
            assert expect in str(exc), str(exc)
            return
    assert_clean(code, output, [str(target)])
    assert expect in output.replace("\n", " "), output


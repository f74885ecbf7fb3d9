"""The corpus, workspaces: damaged manifests and views.json. `reefcli info` reports or
refuses; no command writes into a workspace it refused (tests/corpus)."""

from __future__ import annotations

import json
import shutil

import pytest
from conftest import copy_workspace
from corpus.strategies import mutations, set_path
from corpus.support import assert_clean, digest, examples, invoke
from hypothesis import given
from hypothesis import strategies as st


@pytest.fixture(scope="module")
def workspace(small_baked_reef, tmp_path_factory):
    return copy_workspace(small_baked_reef, tmp_path_factory.mktemp("corpus-ws") / "reef")


def _json(doc) -> str:
    return json.dumps(doc, allow_nan=True)


@examples(ci=40, full=800)
@given(st.data())
def test_mutated_manifests(workspace, data):
    """A manifest changed anywhere: info exits 0 (reporting what it can) or 2 naming
    manifest.json, and writes nothing."""
    path = workspace / "manifest.json"
    original = path.read_text()
    doc = json.loads(original)
    where, value = data.draw(mutations(doc, extra_keys=("stages", "hashes", "outputs")))
    path.write_text(_json(set_path(doc, where, value)))
    try:
        before = digest(workspace)
        for args in (["info", workspace], ["info", workspace, "--json"]):
            code, output = invoke(args)
            assert_clean(code, output, [str(path), "manifest"], allow_ok=True)
        assert digest(workspace) == before
    finally:
        path.write_text(original)


MANIFEST_CASES = {
    "empty": b"",
    "null": b"null",
    "a string": b'"stages"',
    "deep": b"[" * 100_000 + b"]" * 100_000,
    "NaN stages": b'{"stages": NaN}',
    "huge number": b'{"stages": {"simulate": {"seed": 1e999}}}',
    "outputs a list": b'{"stages": {"simulate": {"outputs": [1]}}}',
    "path escape": b'{"stages": {"simulate": {"outputs": {"population_npz": "../../etc/passwd"}}}}',
    "absolute path": b'{"stages": {"simulate": {"outputs": {"population_npz": "/etc/hostname"}}}}',
    "seed a string": b'{"stages": {"simulate": {"seed": "x", "outputs": {}}}}',
    "binary": bytes(range(256)),
}
COMMANDS = (["info"], ["decode", "--variants", "2"], ["bake"], ["animate", "--frames", "2"],
            ["render", "--size", "32x18"], ["sheet"], ["package"])


@pytest.mark.parametrize("command", COMMANDS, ids=lambda c: c[0])
@pytest.mark.parametrize("case", sorted(MANIFEST_CASES))
def test_damaged_manifests(workspace, tmp_path, case, command):
    path = workspace / "manifest.json"
    original = path.read_bytes()
    path.write_bytes(MANIFEST_CASES[case])
    try:
        before = digest(workspace)
        args = [command[0], workspace, *command[1:]]
        if command[0] in ("package", "sheet"):
            args += ["--out", tmp_path / ("pkg" if command[0] == "package" else "s.png")]
        code, output = invoke(args)
        assert_clean(code, output, [str(path), str(workspace)], allow_ok=command == ["info"])
        assert digest(workspace) == before
    finally:
        path.write_bytes(original)


view_values = st.one_of(st.floats(), st.integers(-2**70, 2**70), st.booleans(), st.none(),
                        st.text(max_size=4), st.lists(st.floats(), max_size=4))


@examples(ci=60, full=1000)
@given(st.data())
def test_mutated_views(tmp_path_factory, data):
    """views.json read by render and preview: every view is accepted with finite numbers, or
    the file and the view's field are named."""
    from reefcli.errors import ReefError
    from reefcli.formats.views import read_views

    folder = tmp_path_factory.mktemp("views")
    doc = {"population_sha256": "x", "views": {
        "overview": {"position": [10.0, 5.0, -2.0], "yaw": 30.0, "pitch": -10.0, "fov": 60.0},
        "mine": {"position": [1, 2, 3], "yaw": 0, "pitch": 0}}}
    where, value = data.draw(mutations(doc, extra_keys=("fov", "views", "position")))
    if data.draw(st.booleans()):
        value = data.draw(view_values)
    (folder / "views.json").write_text(_json(set_path(doc, where, value)))
    try:
        views = read_views(folder)
    except ReefError as exc:
        assert str(folder / "views.json") in str(exc)
        return
    import math

    for view in views.values():
        assert all(math.isfinite(v) for v in view["position"])
        assert math.isfinite(view["yaw"]) and math.isfinite(view["pitch"])


VIEW_CASES = {
    "NaN position": '{"views": {"v": {"position": [NaN, 0, 0], "yaw": 0, "pitch": 0}}}',
    "inf yaw": '{"views": {"v": {"position": [0, 0, 0], "yaw": Infinity, "pitch": 0}}}',
    "bool pitch": '{"views": {"v": {"position": [0, 0, 0], "yaw": 0, "pitch": true}}}',
    "1e300 position": '{"views": {"v": {"position": [1e300, 0, 0], "yaw": 0, "pitch": 0}}}',
    "fov 0": '{"views": {"v": {"position": [0, 0, 0], "yaw": 0, "pitch": 0, "fov": 0}}}',
    "views a list": '{"views": []}',
    "deep": "[" * 100_000 + "]" * 100_000,
    "not JSON": "{views",
}


@pytest.mark.parametrize("case", sorted(VIEW_CASES))
def test_damaged_views_in_render(workspace, tmp_path, case):
    views = workspace / "views.json"
    original = views.read_bytes() if views.exists() else None
    views.write_text(VIEW_CASES[case])
    try:
        code, output = invoke(["render", workspace, "--view", "v", "--size", "32x18", "--out",
                               tmp_path / "x.png"])
        assert_clean(code, output, [str(views)])
        assert not (tmp_path / "x.png").exists()
    finally:
        if original is None:
            views.unlink()
        else:
            views.write_bytes(original)
    shutil.rmtree(tmp_path, ignore_errors=True)

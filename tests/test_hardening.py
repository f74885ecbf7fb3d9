"""Damaged workspaces and odd arguments: exit 2 with one line naming the file or the option,
never an internal error (issue 16's regressions, one test per kind)."""

from __future__ import annotations

import pytest

COMMANDS = (["info"], ["decode"], ["bake"], ["render", "--size", "32x18"], ["animate"],
            ["package", "--out", "pkg"])
DAMAGED = {
    "a JSON list": (b"[1, 2]", "not a reefcli manifest (expected a JSON object"),
    "not UTF-8": (b"\xff\xfe{}", "unreadable manifest ("),
    "not JSON": (b"{\"stages\": ", "unreadable manifest ("),
    "stages a list": (b"{\"stages\": []}", "not a reefcli manifest"),
}


@pytest.mark.parametrize("damage", sorted(DAMAGED))
@pytest.mark.parametrize("command", COMMANDS, ids=lambda c: c[0])
def test_a_damaged_manifest_is_named(tmp_path, runner, command, damage):
    from reefcli.cli.app import app

    ws = tmp_path / "ws"
    ws.mkdir()
    data, message = DAMAGED[damage]
    (ws / "manifest.json").write_bytes(data)
    before = sorted(p.name for p in ws.iterdir())
    args = [command[0], str(ws), *command[1:]]
    if command[0] == "package":
        args[-1] = str(tmp_path / "pkg")
    result = runner.invoke(app, args)
    assert result.exit_code == 2, result.output
    assert f"{ws / 'manifest.json'}: {message}" in result.output
    assert "internal error" not in result.output
    assert sorted(p.name for p in ws.iterdir()) == before  # nothing written


def test_package_out_dot_is_the_current_folder(tmp_path, runner, monkeypatch):
    """`--out .` names a folder like any other (it is not empty and not a package here, so
    it is refused as such)."""
    from reefcli.cli.app import app

    (tmp_path / "notes.txt").write_text("mine")
    monkeypatch.chdir(tmp_path)
    ws = tmp_path / "ws"
    ws.mkdir()
    result = runner.invoke(app, ["package", str(ws), "--out", "."])
    assert result.exit_code == 2
    assert "internal error" not in result.output

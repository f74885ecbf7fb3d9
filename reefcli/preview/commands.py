"""What the session does for a key press, a script action and an edit the watcher saw."""

from __future__ import annotations

from datetime import datetime
from pathlib import Path

from reefcli.errors import ReefError
from reefcli.preview.keys import BINDINGS, VIEW_KEYS
from reefcli.preview.state import DETAIL_MODES, STEP_S

TOGGLES = ("hud", "help", "wireframe", "lod_colors", "base_only", "tips", "impostors",
           "terrain", "fog", "caustics", "god_rays", "snow", "shadows", "contact",
           "pause", "dynamics")


# -- keys ----------------------------------------------------------------------------------------
def press(session, name: str) -> None:
    if name in VIEW_KEYS:
        names = list(session.views)
        k = VIEW_KEYS.index(name)
        if k < len(names):
            session.view_name = names[k]
            session.rig.fly_to(session.views[names[k]])
        return
    binding = BINDINGS.get(name)
    if binding is None:
        return
    command = binding[0]
    if command in TOGGLES:
        session.toggles.flip("paused" if command == "pause" else command)
    else:
        _COMMANDS[command](session)


def _step(session) -> None:
    if session.toggles.paused:
        session.clock += STEP_S


def _save_view(session) -> None:
    from reefcli.formats.views import read_views, stored_population, write_views

    views = read_views(session.work)
    k = 1
    while f"view-{k}" in views:
        k += 1
    name = f"view-{k}"
    views[name] = session.rig.view()
    write_views(session.work, stored_population(session.work), views)
    session.views[name] = views[name]
    session.view_name = name
    session.note = f"saved the camera as view {name} in views.json"


def _screenshot(session) -> None:
    stamp = datetime.now().strftime("%Y%m%d-%H%M%S-%f")
    path = session.screenshot(session.work / "screenshots" / f"preview-{stamp}.png")
    session.note = f"screenshot {path}"


def _simulate(session) -> None:
    if session.pending_simulation and session.rebuild is None:
        session.pending_simulation = False
        _start_rebuild(session, [], simulate=True)


def _quit(session) -> None:
    session.quit = True


def _detail(session) -> None:
    modes = DETAIL_MODES
    session.detail = modes[(modes.index(session.detail) + 1) % len(modes)]
    session.note = f"detail: {session.detail}"


_COMMANDS = {
    "detail": _detail,
    "filter_mode": lambda s: s.filter.cycle_mode(),
    "filter_previous": lambda s: s.filter.step(-1),
    "filter_next": lambda s: s.filter.step(1),
    "save_view": _save_view, "step": _step, "simulate": _simulate,
    "screenshot": _screenshot, "quit": _quit,
}


# -- scripts -------------------------------------------------------------------------------------
def play(session, player, elapsed: float) -> list:
    """Apply the script's actions that come before the next frame; return those that read
    it (click, screenshot, stats)."""
    before, after, released = player.due(elapsed)
    held = session.window.input
    for key in released:
        held.release(key)
    for action in before:
        name, args = action.name, action.args
        if name == "key":
            held.pressed.append(args[0])  # a tap: pressed and released within the frame
        elif name == "hold":
            held.press(args[0])
        elif name == "mouse":
            held.look[0] += args[0]
            held.look[1] += args[1]
        elif name == "view":
            if args[0] not in session.views:
                raise ReefError(f"{session.args.script}:{action.line}: view {args[0]!r}: no "
                                f"such view (known: {', '.join(session.views)})")
            session.view_name = args[0]
            session.rig.jump(session.views[args[0]])
        elif name == "quit":
            session.quit = True
    return after


def after_frame(session, action) -> None:
    name, args = action.name, action.args
    if name == "click":
        session.pick((args[0], args[1]))
    elif name == "screenshot":
        session.screenshot(Path(args[0]))
    elif name == "stats":
        session.write_stats(Path(args[0]))


# -- the live loop -------------------------------------------------------------------------------
def input_folders(session) -> tuple[Path | None, Path | None]:
    """The species and grammar folders the live loop follows and rebuilds from: those
    given, else those the workspace was built from (None: the bundled ones)."""
    args = session.args
    species, grammars = args.species, args.grammars
    if species is None or grammars is None:
        from reefcli.builder.recorded import recorded_args

        try:
            built = recorded_args(session.work)
        except ReefError:
            built = None
        if built is not None:
            species = species if species is not None else built.species
            grammars = grammars if grammars is not None else built.grammars
    return species, grammars


def watched_folders(session) -> dict:
    from reefcli.data import data_dir

    species, grammars = input_folders(session)
    return {"shaders": session.args.shaders or data_dir("shaders"),
            "species": species or data_dir("species"),
            "grammars": grammars or data_dir("grammars")}


def live(session) -> None:
    """The watcher's edits since the last frame, and a finished rebuild swapped in."""
    if session.rebuild is not None and session.rebuild.ready():
        _finish_rebuild(session)
    if session.watcher is None:
        return
    changed = session.watcher.take()
    if "shaders" in changed:
        reload_shaders(session)
    if "species" in changed or "grammars" in changed:
        _species_edit(session, changed)


def reload_shaders(session) -> None:
    from reefcli.gl.programs import recompile_programs

    try:
        recompile_programs(session.ctx)
    except ReefError as exc:
        session.errors["shader"] = str(exc)
        return
    session.errors.pop("shader", None)
    session.overlay.rebuild()
    session.upload()  # the passes' vertex arrays on the new programs (geometry from the cache)
    session.note = "shaders reloaded"


def _species_edit(session, changed: dict) -> None:
    from reefcli.preview.live import check_edit, edited_species

    species, grammars = input_folders(session)
    try:
        what = edited_species(changed, species)
        needs_simulation = check_edit(session.work, species, grammars)
    except ReefError as exc:
        session.errors["species"] = str(exc)
        return
    session.errors.pop("species", None)
    if needs_simulation:
        session.pending_simulation = True
        session.note = "this edit changes the ecology: press R to simulate again"
        return
    if session.rebuild is None:
        _start_rebuild(session, what)
    else:
        session.queued = sorted({*(session.queued or []), *what})  # after the running one


def _start_rebuild(session, what: list[str], simulate: bool = False) -> None:
    from reefcli.preview.live import Rebuild

    species, grammars = input_folders(session)
    session.rebuild = Rebuild(session.work, species, grammars, what, simulate)
    session.note = None


def _finish_rebuild(session) -> None:
    rebuild, session.rebuild = session.rebuild, None
    try:
        data = rebuild.result()
    except ReefError as exc:
        session.errors["rebuild"] = str(exc)
    else:
        session.errors.pop("rebuild", None)
        session.load()
        session.rebuilds.append({"species": rebuild.what, **data})
        session.note = f"rebuilt {', '.join(rebuild.what) or 'the reef'}"
    queued = session.queued
    if queued is not None:
        session.queued = None
        _start_rebuild(session, queued)

"""The preview's live loop (``--watch``): watchfiles reports edits to the shader, species and
grammar folders from a thread; the session reads them between frames.

- A shader edit: every program compiled again (all or none), the passes rebuilt on them.
- A species or grammar edit: the build (reefcli/builder) runs again in a worker process up
  to bake, with the settings the workspace was built with and its incremental rules: decode
  and bake redo the edited species alone. The window keeps drawing meanwhile.
- An edit that needs a new simulation (an ecology section) waits for a key press.
- A file with an error: its message, the last good reef stays.

    watcher = Watcher({"shaders": dir, "species": dir, "grammars": dir})
    changed = watcher.take()              # {"species": {paths}, ...}, drained
    rebuild = Rebuild(work, species_dir, grammars_dir, ["porites_lobata"])
    rebuild.ready() and rebuild.result()  # what it redid, or ReefError with the message
"""

from __future__ import annotations

import multiprocessing
import queue
import threading
from pathlib import Path

from reefcli.errors import ReefError

SUFFIXES = {"shaders": (".glsl",), "species": (".yaml", ".yml"), "grammars": (".grammar",)}


class Watcher:
    def __init__(self, folders: dict[str, Path]):
        self.folders = {kind: Path(f).resolve() for kind, f in folders.items()
                        if f is not None}
        self._queue: queue.Queue = queue.Queue()
        self._stop = threading.Event()
        self._ready = threading.Event()
        self._thread = threading.Thread(target=self._run, name="reefcli-watch", daemon=True)
        self._thread.start()
        self._ready.wait(5.0)

    def _run(self) -> None:
        import watchfiles

        self._ready.set()
        for changes in watchfiles.watch(*self.folders.values(), stop_event=self._stop,
                                        debounce=150, step=50, rust_timeout=500,
                                        yield_on_timeout=False, raise_interrupt=False):
            for _change, path in changes:
                self._queue.put(Path(path))

    def take(self) -> dict[str, set[Path]]:
        """The edited files since the last take, by kind (only files of that kind's
        suffixes)."""
        out: dict[str, set[Path]] = {}
        while True:
            try:
                path = self._queue.get_nowait()
            except queue.Empty:
                return out
            for kind, folder in self.folders.items():
                if path.is_relative_to(folder) and path.suffix in SUFFIXES[kind]:
                    out.setdefault(kind, set()).add(path)

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)


def edited_species(changed: dict[str, set[Path]], species_dir: Path | None) -> list[str]:
    """The species an edit touches: edited species files, and the species whose shape uses
    an edited grammar. An unreadable file raises its ReefError (file:line:field)."""
    from reefcli.species.load import load_species, load_species_dir

    ids = set()
    for path in sorted(changed.get("species", ())):
        if path.is_file():
            ids.add(load_species(path).id)
    grammars = {p.stem for p in changed.get("grammars", ())}
    if grammars:
        for _path, sp in load_species_dir(species_dir):
            if dict(sp.shape).get("grammar") in grammars:
                ids.add(sp.id)
    return sorted(ids)


def check_edit(work: Path, species_dir: Path | None, grammars_dir: Path | None) -> bool:
    """Validate the edited inputs the way the build will read them (an error names the file,
    line and field) and say whether the build would simulate again. The species files are
    read, and checked, by the simulation's key itself."""
    from reefcli.builder.recorded import recorded_args, simulation_stale

    if grammars_dir is not None:
        from reefcli.decode.shape import load_grammars

        load_grammars(Path(grammars_dir))
    return simulation_stale(recorded_args(work, **_inputs(species_dir, grammars_dir)))


def _inputs(species_dir, grammars_dir) -> dict:
    out = {}
    if species_dir is not None:
        out["species"] = Path(species_dir)
    if grammars_dir is not None:
        out["grammars"] = Path(grammars_dir)
    return out


def rebuild_worker(work: str, species_dir: str | None, grammars_dir: str | None,
                   simulate: bool) -> dict:
    """In the worker process: the build up to bake (refusing to simulate unless
    ``simulate``), holding the workspace's lock as `reefcli build` does: while another
    command writes there it stops at once with that command's name. Returns what it redid,
    or {"error": message}."""
    from reefcli.builder.recorded import recorded_args, simulation_stale
    from reefcli.builder.run import run
    from reefcli.formats.lock import workspace_lock
    from reefcli.report import Reporter

    try:
        with workspace_lock(Path(work)):
            args = recorded_args(Path(work), until="bake", views=False,
                                 **_inputs(species_dir, grammars_dir))
            if not simulate and simulation_stale(args):
                return {"error": "this edit needs a new simulation (press R to run it)"}
            data = run(args, Reporter(quiet=True)).data
    except ReefError as exc:
        return {"error": str(exc)}
    return {"stages": {name: s for name, s in data["stages"].items() if s["ran"]},
            "seconds": data["seconds"]}


class Rebuild:
    """One rebuild in a worker process of its own (spawned: the window's GL context and
    threads stay in this one). The window can end while it runs: stop() ends it, and the
    workspace keeps what the last finished stage wrote (stages write by rename and record
    themselves once done)."""

    def __init__(self, work: Path, species_dir, grammars_dir, what: list[str],
                 simulate: bool = False):
        ctx = multiprocessing.get_context("spawn")
        self.what = what
        self.simulate = simulate
        self._receive, send = ctx.Pipe(duplex=False)
        # Not a daemon: the build's decode and bake start worker processes of their own.
        self._process = ctx.Process(
            target=_worker_main, name="reefcli-rebuild",
            args=(send, str(work), None if species_dir is None else str(species_dir),
                  None if grammars_dir is None else str(grammars_dir), simulate))
        self._process.start()
        send.close()

    def ready(self) -> bool:
        return self._receive.poll() or not self._process.is_alive()

    def result(self) -> dict:
        """The worker's result; ReefError with its message when the build failed."""
        data = None
        if self._receive.poll(5.0):
            try:
                data = self._receive.recv()
            except EOFError:
                data = None
        self._process.join(timeout=10.0)
        if data is None:
            raise ReefError(f"the rebuild worker ended without a result (exit code "
                            f"{self._process.exitcode})")
        if "error" in data:
            raise ReefError(data["error"])
        return data

    def stop(self) -> None:
        if self._process.is_alive():
            self._process.terminate()
            self._process.join(timeout=5.0)
        self._receive.close()


def _worker_main(send, work, species_dir, grammars_dir, simulate) -> None:
    try:
        data = rebuild_worker(work, species_dir, grammars_dir, simulate)
    except Exception as exc:  # a bug in the worker: reported in the window, not a traceback
        data = {"error": f"the rebuild failed: {type(exc).__name__}: {exc}"}
    send.send(data)
    send.close()

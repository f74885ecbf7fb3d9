"""One progress display for a whole build: a bar over the stages and, under it, the bar of
the stage at work (the stages' own progress, shown in the same rich display)."""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator

from reefcli.report import Reporter


class BuildReporter(Reporter):
    def __init__(self, quiet: bool = False, as_json: bool = False):
        super().__init__(quiet, as_json)
        self._bar = None
        self._overall = None

    @contextlib.contextmanager
    def build(self, stages: int) -> Iterator[Callable[[str], None]]:
        """The display for ``stages`` stages; the yielded function starts the next one."""
        if self.quiet:
            yield lambda _name: None
            return
        with self.progress_display() as bar:
            self._bar = bar
            self._overall = bar.add_task("build", total=stages)
            try:
                yield lambda name: bar.update(self._overall, description=f"build: {name}")
            finally:
                self._bar = None

    def set_stages(self, stages: int) -> None:
        """A tiled build has fewer stages than the plan it started with."""
        if self._bar is not None:
            self._bar.update(self._overall, total=stages)

    def stage_done(self) -> None:
        if self._bar is not None:
            self._bar.advance(self._overall)

    @contextlib.contextmanager
    def progress(self, total: int, description: str) -> Iterator[Callable[[str], None]]:
        if self._bar is None:
            with super().progress(total, description) as advance:
                yield advance
            return
        if total == 0:
            yield lambda _text: None
            return
        task = self._bar.add_task(f"  {description}", total=total)
        try:
            yield lambda text: self._bar.update(task, advance=1, description=f"  {text}")
        finally:
            self._bar.remove_task(task)

    def info(self, message: str) -> None:
        if not self.quiet:
            (self._bar.console if self._bar is not None else self.err).print(
                message, highlight=False)

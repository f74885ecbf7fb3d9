"""A virtual X screen (Xvfb) for the preview where there is no display: scripted reviews on
a build machine, the window tests, the preview benchmark.

    with virtual_display() as display:      # ":N", the number Xvfb picked (-displayfd)
        subprocess.run([...], env={**os.environ, "DISPLAY": display})
"""

from __future__ import annotations

import contextlib
import os
import shutil
import subprocess

from reefcli.errors import ReefError


class NoXvfb(ReefError):
    """Xvfb is not installed."""


@contextlib.contextmanager
def virtual_display(size: tuple[int, int] = (1920, 1080)):
    """Xvfb on a display number of its own choosing, 24-bit, ``size`` pixels; stopped on
    the way out. NoXvfb where it is not installed, ReefError where it does not start."""
    binary = shutil.which("Xvfb")
    if binary is None:
        raise NoXvfb("Xvfb is not installed (Debian: apt-get install xvfb)")
    read, write = os.pipe()
    server = subprocess.Popen([binary, "-displayfd", str(write), "-screen", "0",
                               f"{size[0]}x{size[1]}x24", "-nolisten", "tcp"],
                              pass_fds=(write,), stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    os.close(write)
    with os.fdopen(read) as pipe:
        number = pipe.readline().strip()
    try:
        if not number:
            raise ReefError("Xvfb did not start")
        yield f":{number}"
    finally:
        server.terminate()
        server.wait(timeout=10)

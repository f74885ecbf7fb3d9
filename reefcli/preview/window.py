"""The preview's OS window (GLFW): an OpenGL 4.3 core context that moderngl draws into, and
the input as named events.

    window = Window.open((1280, 720), fullscreen=False, title="reefcli preview")
    while not window.should_close:
        window.poll()                   # fills window.input
        ...draw with window.ctx into window.ctx.screen...
        window.swap()
    window.close()

Input reaches the session as names (``Input``): keys by their lowercase GLFW names ("w",
"1", "f1", "space", "left_shift", "escape"), the mouse as look deltas (the left button held
and dragged) and clicks (pressed and released without a drag). A scripted session feeds the
same Input, so a script and a person drive the same code.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

from reefcli.errors import ReefError

GL_VERSION = (4, 3)
DRAG_PIXELS = 4.0  # a press that moves further than this is a look, not a click


class NoDisplay(ReefError):
    """There is no screen to open a window on."""


@dataclass
class Input:
    """What happened since the session last read it, and what is held now."""

    held: set[str] = field(default_factory=set)
    pressed: list[str] = field(default_factory=list)  # in order, with the modifiers held
    look: list[float] = field(default_factory=lambda: [0.0, 0.0])  # pixels dragged (dx, dy)
    scroll: float = 0.0
    clicks: list[tuple[float, float]] = field(default_factory=list)  # window pixels, top-left

    def press(self, name: str) -> None:
        self.pressed.append(name)
        self.held.add(name)

    def release(self, name: str) -> None:
        self.held.discard(name)

    def take(self) -> tuple[list[str], tuple[float, float], float, list]:
        """The events since the last take (held keys stay)."""
        out = (self.pressed, (self.look[0], self.look[1]), self.scroll, self.clicks)
        self.pressed, self.look, self.scroll, self.clicks = [], [0.0, 0.0], 0.0, []
        return out


def display_problem() -> str | None:
    """Why no window can open here, or None (a display server is named)."""
    if os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"):
        return None
    return "no display (DISPLAY is not set)"


class Window:
    def __init__(self, handle, ctx, glfw):
        self.handle, self.ctx, self._glfw = handle, ctx, glfw
        self.input = Input()
        self._press_at: tuple[float, float] | None = None
        self._dragged = False
        self._last_cursor: tuple[float, float] | None = None
        glfw.set_key_callback(handle, self._on_key)
        glfw.set_mouse_button_callback(handle, self._on_button)
        glfw.set_cursor_pos_callback(handle, self._on_cursor)
        glfw.set_scroll_callback(handle, self._on_scroll)

    @classmethod
    def open(cls, size: tuple[int, int], fullscreen: bool = False,
             title: str = "reefcli preview") -> Window:
        """A window of ``size`` pixels (the monitor's own size when ``fullscreen``) with its
        moderngl context current. NoDisplay when there is no display or GLFW cannot reach
        it; ReefError when the driver has no OpenGL 4.3."""
        problem = display_problem()
        if problem:
            raise NoDisplay(problem)
        import glfw

        errors: list[str] = []
        glfw.set_error_callback(lambda _code, text: errors.append(
            text.decode() if isinstance(text, bytes) else str(text)))
        if not glfw.init():
            raise NoDisplay(f"no display ({'; '.join(errors) or 'GLFW could not start'})")
        glfw.window_hint(glfw.CONTEXT_VERSION_MAJOR, GL_VERSION[0])
        glfw.window_hint(glfw.CONTEXT_VERSION_MINOR, GL_VERSION[1])
        glfw.window_hint(glfw.OPENGL_PROFILE, glfw.OPENGL_CORE_PROFILE)
        glfw.window_hint(glfw.OPENGL_FORWARD_COMPAT, True)
        glfw.window_hint(glfw.SCALE_TO_MONITOR, False)
        monitor = glfw.get_primary_monitor() if fullscreen else None
        if monitor:
            mode = glfw.get_video_mode(monitor)
            size = (mode.size.width, mode.size.height)
        handle = glfw.create_window(size[0], size[1], title, monitor, None)
        if not handle:
            glfw.terminate()
            raise ReefError(f"could not open an OpenGL {GL_VERSION[0]}.{GL_VERSION[1]} "
                            f"window ({'; '.join(errors) or 'no reason given'})")
        glfw.make_context_current(handle)
        glfw.swap_interval(0)  # the frame rate is the renderer's, not the monitor's
        import moderngl

        try:
            ctx = moderngl.create_context(require=GL_VERSION[0] * 100 + GL_VERSION[1] * 10)
        except Exception as exc:  # moderngl raises plain Exception subclasses
            glfw.destroy_window(handle)
            glfw.terminate()
            raise ReefError(f"the window's OpenGL context is unusable ({exc})") from None
        return cls(handle, ctx, glfw)

    # -- the loop --------------------------------------------------------------------------
    @property
    def should_close(self) -> bool:
        return bool(self._glfw.window_should_close(self.handle))

    def request_close(self) -> None:
        self._glfw.set_window_should_close(self.handle, True)

    @property
    def size(self) -> tuple[int, int]:
        """The framebuffer's size in pixels."""
        w, h = self._glfw.get_framebuffer_size(self.handle)
        return max(1, int(w)), max(1, int(h))

    def poll(self) -> None:
        self._glfw.poll_events()

    def wait(self, seconds: float) -> None:
        """Like poll, after waiting up to ``seconds`` for an event."""
        self._glfw.wait_events_timeout(seconds)

    def swap(self) -> None:
        self._glfw.swap_buffers(self.handle)

    def set_title(self, text: str) -> None:
        self._glfw.set_window_title(self.handle, text)

    def close(self) -> None:
        glfw = self._glfw
        try:
            self.ctx.release()
        finally:
            glfw.destroy_window(self.handle)
            glfw.terminate()

    # -- GLFW callbacks ----------------------------------------------------------------------
    def _on_key(self, _win, key, _scancode, action, _mods) -> None:
        glfw = self._glfw
        name = key_name(glfw, key)
        if name is None:
            return
        if action == glfw.PRESS:
            self.input.press(name)
        elif action == glfw.RELEASE:
            self.input.release(name)

    def _on_button(self, _win, button, action, _mods) -> None:
        glfw = self._glfw
        if button != glfw.MOUSE_BUTTON_LEFT:
            return
        x, y = glfw.get_cursor_pos(self.handle)
        if action == glfw.PRESS:
            self._press_at, self._dragged, self._last_cursor = (x, y), False, (x, y)
        elif action == glfw.RELEASE:
            if self._press_at is not None and not self._dragged:
                self.input.clicks.append((x, y))
            self._press_at = None

    def _on_cursor(self, _win, x, y) -> None:
        if self._press_at is None:
            return
        if abs(x - self._press_at[0]) + abs(y - self._press_at[1]) > DRAG_PIXELS:
            self._dragged = True
        if self._dragged and self._last_cursor is not None:
            self.input.look[0] += x - self._last_cursor[0]
            self.input.look[1] += y - self._last_cursor[1]
        self._last_cursor = (x, y)

    def _on_scroll(self, _win, _dx, dy) -> None:
        self.input.scroll += dy


_NAMED = {"SPACE": "space", "ESCAPE": "escape", "TAB": "tab", "ENTER": "enter",
          "BACKSPACE": "backspace", "LEFT_SHIFT": "left_shift", "RIGHT_SHIFT": "right_shift",
          "LEFT_CONTROL": "left_control", "RIGHT_CONTROL": "right_control",
          "PERIOD": "period", "COMMA": "comma", "LEFT_BRACKET": "left_bracket",
          "RIGHT_BRACKET": "right_bracket", "MINUS": "minus", "EQUAL": "equal",
          "SLASH": "slash", "BACKSLASH": "backslash", "UP": "up", "DOWN": "down",
          "LEFT": "left", "RIGHT": "right", "PAGE_UP": "page_up", "PAGE_DOWN": "page_down"}


def key_name(glfw, key: int) -> str | None:
    """GLFW key code -> the name scripts and the help overlay use."""
    if glfw.KEY_A <= key <= glfw.KEY_Z:
        return chr(ord("a") + key - glfw.KEY_A)
    if glfw.KEY_0 <= key <= glfw.KEY_9:
        return chr(ord("0") + key - glfw.KEY_0)
    if glfw.KEY_F1 <= key <= glfw.KEY_F12:
        return f"f{key - glfw.KEY_F1 + 1}"
    for attr, name in _NAMED.items():
        if key == getattr(glfw, f"KEY_{attr}", None):
            return name
    return None

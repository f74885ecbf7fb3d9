"""The preview's 2D layers on the GL side (shaders/overlay.glsl): the frame blitted into the
window, and text panels (the HUD, the help, errors) drawn on the CPU with Pillow's bundled
font and uploaded as textures.

    layers = Overlay(ctx)
    layers.frame(texture, window_size)            # the reef's image, scaled to the window
    layers.text("hud", lines, window_size, corner="top-left")
"""

from __future__ import annotations

import numpy as np

from reefcli.gl.programs import load_program

FONT_PX = 14
LINE_PX = 18
PAD_PX = 8
PANEL = (8, 16, 24, 190)  # the panels' backing: dark, mostly opaque
TEXT = (235, 240, 235, 255)
WARN = (255, 200, 90, 255)
ERROR = (255, 110, 100, 255)


class Overlay:
    def __init__(self, ctx):
        self.ctx = ctx
        self.program = load_program(ctx, "overlay")
        self.vao = ctx.vertex_array(self.program, [])
        self._font = None
        self._panels: dict[str, tuple[tuple, object]] = {}  # name -> (content key, texture)

    def frame(self, texture, window: tuple[int, int]) -> None:
        """``texture`` (bottom row first, as GL renders) over the whole window."""
        import moderngl

        self.ctx.disable(moderngl.BLEND | moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        self.ctx.viewport = (0, 0, *window)
        texture.filter = (moderngl.LINEAR, moderngl.LINEAR)
        self._draw(texture, (-1.0, -1.0, 1.0, 1.0), top_down=False)

    def text(self, name: str, lines: list[tuple[str, str]], window: tuple[int, int],
             corner: str = "top-left") -> None:
        """A panel of (text, kind) lines, kind "text", "warn" or "error", in a corner of the
        window ("top-left", "top-right", "bottom-left", "centre"). Drawn again only when its
        lines change."""
        import moderngl

        if not lines:
            return
        key = tuple(lines)
        known = self._panels.get(name)
        if known is None or known[0] != key:
            if known is not None:
                known[1].release()
            image = self.render_panel(lines)
            tex = self.ctx.texture((image.shape[1], image.shape[0]), 4, image.tobytes())
            tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
            self._panels[name] = known = (key, tex)
        tex = known[1]
        w, h = window
        pw, ph = tex.size
        x0 = {"top-left": PAD_PX, "bottom-left": PAD_PX, "top-right": w - pw - PAD_PX,
              "centre": (w - pw) // 2}[corner]
        y0 = {"top-left": PAD_PX, "top-right": PAD_PX, "bottom-left": h - ph - PAD_PX,
              "centre": (h - ph) // 2}[corner]  # from the top
        rect = (2.0 * x0 / w - 1.0, 1.0 - 2.0 * (y0 + ph) / h,
                2.0 * (x0 + pw) / w - 1.0, 1.0 - 2.0 * y0 / h)
        self.ctx.viewport = (0, 0, w, h)
        self.ctx.enable_only(moderngl.BLEND)
        self.ctx.blend_func = moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA
        self._draw(tex, rect, top_down=True)
        self.ctx.disable(moderngl.BLEND)

    def render_panel(self, lines: list[tuple[str, str]]) -> np.ndarray:
        """(H, W, 4) uint8 premultiplied RGBA, first row at the top."""
        from PIL import Image, ImageDraw

        font = self.font()
        width = max(int(font.getlength(text)) for text, _kind in lines) + 2 * PAD_PX
        height = LINE_PX * len(lines) + 2 * PAD_PX - (LINE_PX - FONT_PX)
        image = Image.new("RGBA", (width, height), PANEL)
        draw = ImageDraw.Draw(image)
        colours = {"text": TEXT, "warn": WARN, "error": ERROR}
        for i, (text, kind) in enumerate(lines):
            draw.text((PAD_PX, PAD_PX + i * LINE_PX), text, font=font,
                      fill=colours.get(kind, TEXT))
        rgba = np.asarray(image, np.float32)
        rgba[..., :3] *= rgba[..., 3:4] / 255.0
        return rgba.round().astype(np.uint8)

    def font(self):
        if self._font is None:
            from PIL import ImageFont

            self._font = ImageFont.load_default(size=FONT_PX)
        return self._font

    def _draw(self, texture, rect, top_down: bool) -> None:
        texture.use(0)
        self.program["u_image"] = 0
        self.program["u_rect"] = rect
        self.program["u_top_down"] = 1 if top_down else 0
        import moderngl

        self.vao.render(moderngl.TRIANGLE_STRIP, vertices=4)

    def release(self) -> None:
        for _key, tex in self._panels.values():
            tex.release()
        self._panels.clear()
        self.vao.release()

    def rebuild(self) -> None:
        """After the programs were compiled again: the vertex array on the new program."""
        self.vao.release()
        self.program = load_program(self.ctx, "overlay")
        self.vao = self.ctx.vertex_array(self.program, [])

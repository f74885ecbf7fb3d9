// The preview's 2D layers: one texture on a screen rectangle. The reef's frame is drawn with
// it scaled to the window (when it was rendered at a lower resolution while moving), the HUD
// and help panels over it, blended by their (premultiplied) alpha.
//
// Four vertices, no buffers: a triangle strip over u_rect.

#ifdef VERTEX_SHADER
uniform vec4 u_rect;  // x0, y0, x1, y1 in normalised device coordinates
out vec2 v_uv;

void main() {
    vec2 corner = vec2(float(gl_VertexID & 1), float(gl_VertexID >> 1));
    v_uv = corner;
    gl_Position = vec4(mix(u_rect.xy, u_rect.zw, corner), 0.0, 1.0);
}
#endif

#ifdef FRAGMENT_SHADER
uniform sampler2D u_image;
uniform int u_top_down;  // 1: the texture's first row is the top (a picture drawn on the CPU)
in vec2 v_uv;
out vec4 f_color;

void main() {
    vec2 uv = u_top_down == 1 ? vec2(v_uv.x, 1.0 - v_uv.y) : v_uv;
    f_color = texture(u_image, uv);
}
#endif

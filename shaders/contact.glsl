// Contact occlusion (reefcli/render/contact.py): each sessile colony splats into a map-space
// texture the share of the sky its body hides from the bed around it: 1 under it, then as a
// dome seen from the bed, (r / d)^2, faded out smoothly to 0 at u_reach radii; overlapping
// colonies keep the largest (MAX blend). The seabed (terrain.glsl) darkens by it: the dark
// ring where a colony meets the sand.

#if defined(VERTEX_SHADER)
in vec2 in_corner;   // per vertex: the unit quad, -1..1
in vec3 in_disc;     // per instance: base x, y (m, the map's frame) and radius (m)
uniform vec2 u_size_m;  // the texture's extent in metres
uniform float u_reach;  // how far out the occlusion reaches, in radii
out vec2 v_offset;      // position in radii from the centre

void main() {
    float r = in_disc.z * u_reach;
    vec2 p = in_disc.xy + in_corner * r;
    v_offset = in_corner * u_reach;
    gl_Position = vec4(p / u_size_m * 2.0 - 1.0, 0.0, 1.0);
}
#endif

#if defined(FRAGMENT_SHADER)
in vec2 v_offset;
uniform float u_reach;
layout(location = 0) out vec4 f_occlusion;

void main() {
    float d = length(v_offset);  // radii from the centre
    float occ = min(1.0, 1.0 / max(d * d, 1e-6)) * (1.0 - smoothstep(0.6 * u_reach, u_reach, d));
    f_occlusion = vec4(occ, 0.0, 0.0, 1.0);
}
#endif

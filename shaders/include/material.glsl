// The species material of base meshes, shared by the tessellated path (base.glsl) and the
// plain fully expanded meshes (mesh.glsl) so the two render the same pixels.
#ifndef REEF_MATERIAL_GLSL
#define REEF_MATERIAL_GLSL
#include "lighting.glsl"
#include "../impostor_fade.glsl"

uniform sampler2D u_albedo;  // an sRGB texture: the sampler returns linear values
uniform vec2 u_albedo_repeat;
uniform vec3 u_color;        // linear tint multiplied in (1 with a baked albedo map)
uniform float u_roughness;
uniform float u_geom_normal; // share of the faceted normal (shows displaced spines)
#ifdef LOD_FADE
uniform float u_fade;        // in the impostor cross-fade band: drop this share of pixels
#endif

// pos, normal: world; uv: shading uv; level: tessellation factor; height: displacement / max;
// tint: the individual's own colour as a multiplier of its species' (reefcli/colors.py).
// With CAPTURE_ALBEDO (the impostor bake) the unlit linear albedo is written instead.
vec4 base_material(vec3 pos, vec3 normal, vec2 uv, float level, float height, vec3 tint) {
#ifdef LOD_FADE
    // Only the fading batches' programs have the discard: a shader that may discard loses
    // the early depth test on some drivers (llvmpipe among them), and overdraw is paid in
    // full.
    if (lod_dither(gl_FragCoord.xy) < u_fade) discard;
#endif
    vec3 n = normalize(normal);
    vec3 g = normalize(cross(dFdx(pos), dFdy(pos)));
    if (dot(g, n) < 0.0) g = -g;
    n = normalize(mix(n, g, u_geom_normal));
    if (!gl_FrontFacing) n = -n;
    vec3 albedo = texture(u_albedo, uv * u_albedo_repeat).rgb * u_color * tint;  // sRGB map
    albedo *= mix(0.8, 1.1, clamp(height, 0.0, 1.0));  // spine and bump tips a little paler
#ifdef CAPTURE_ALBEDO
    return vec4(albedo, 1.0);
#endif
    if (u_modes.x == 1) albedo = lod_color(log2(max(level, 1.0)) * 0.75);
#ifdef WIREFRAME
    return vec4(u_modes.x == 1 ? albedo : vec3(0.9), 1.0);  // the line colour
#endif
    return vec4(reef_shade(albedo, n, pos, u_roughness), 1.0);
}

vec4 base_material(vec3 pos, vec3 normal, vec2 uv, float level, float height) {
    return base_material(pos, normal, uv, level, height, vec3(1.0));
}
#endif

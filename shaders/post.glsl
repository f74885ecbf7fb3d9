// Full-screen passes. With BACKGROUND defined: the open water along each view ray, drawn
// into the HDR target behind everything (after the scene, where nothing covers the far
// plane). With GOD_RAYS: the sunlight shafts scattered in the water (from the surface
// ripples focusing light), at half resolution (they are soft).
// Without either: the last pass, adding the shafts (bilinear), then exposure, white balance,
// tone map and sRGB; it reads the linear HDR colour and the depth buffer of the scene.
#include "frame.glsl"
#include "water.glsl"
#include "caustics.glsl"

uniform sampler2D u_hdr;
uniform sampler2D u_depth_tex;
uniform sampler2D u_rays;  // the half-resolution god rays
uniform mat4 u_inv_view_proj;
uniform float u_exposure;
uniform vec3 u_white;  // partial white balance to the light at the eye's depth
uniform float u_far;

#if defined(VERTEX_SHADER)
out vec2 v_ndc;
void main() {
    // One triangle covering the screen.
    vec2 p = vec2(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0);
    v_ndc = p;
#ifdef BACKGROUND
    // On the far plane: drawn after the scene with the depth test <=, it fills only the
    // pixels nothing covered (the others fail the early depth test, unshaded).
    gl_Position = vec4(p, 1.0, 1.0);
#else
    gl_Position = vec4(p, 0.0, 1.0);
#endif
}
#endif

#if defined(FRAGMENT_SHADER)
in vec2 v_ndc;
layout(location = 0) out vec4 f_color;

vec3 unproject(vec2 ndc, float depth01) {
    vec4 p = u_inv_view_proj * vec4(ndc, depth01 * 2.0 - 1.0, 1.0);
    return p.xyz / p.w;
}

// Shafts: the broad ripples of the surface (two octaves of drifting value noise), looked up
// where the light crossed the surface; sharpened into beams.
float shaft(vec3 p) {
    vec2 q = surface_entry(p) / 4.0;
    float t = frame_time() * 0.15;
    float n = 0.65 * value_noise(q + vec2(t, 0.3 * t)) + 0.35 * value_noise(2.1 * q - t);
    return smoothstep(0.55, 0.8, n);
}

vec3 god_rays(vec3 dir, float dist) {
    const int N = 16;
    float len = min(dist, 30.0);
    float dt = len / float(N);
    // Per-pixel offset of the sample positions against banding (deterministic).
    float jitter = hash12(gl_FragCoord.xy);
    vec3 acc = vec3(0.0);
    // Scattering towards the eye is stronger looking into the light (forward peak).
    float g = 0.6;
    float mu = -dot(dir, u_sun_dir.xyz);  // cosine of the scattering angle
    float phase = (1.0 - g * g) / pow(1.0 + g * g - 2.0 * g * mu, 1.5) / (4.0 * 3.14159265);
    // Below the surface the depth is linear along the ray, -(z0 + dz t), so the light there,
    // E(depth) exp(-c t), is exponential in t: one exp for the first sample and one for the
    // step ratio instead of two per sample (the samples above the surface end the march).
    vec3 kd = u_flags.x == 0 ? vec3(0.0) : u_kd.rgb;
    float t0 = jitter * dt;
    vec3 light = u_sun.rgb * exp(kd * (u_cam_pos.z + dir.z * t0) - u_beam.rgb * t0);
    vec3 ratio = exp((kd * dir.z - u_beam.rgb) * dt);
    for (int i = 0; i < N; ++i) {
        float t = (float(i) + jitter) * dt;
        vec3 p = u_cam_pos.xyz + dir * t;
        if (p.z > 0.0) break;
        acc += shaft(p) * light;
        light *= ratio;
    }
    return acc * u_scatter.rgb * phase * dt * 4.0;
}

vec3 tonemap(vec3 c) {
    c *= u_exposure * u_white;
    // ACES-like filmic curve (Narkowicz 2015 fit), then sRGB encoding.
    c = clamp((c * (2.51 * c + 0.03)) / (c * (2.43 * c + 0.59) + 0.14), 0.0, 1.0);
    return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(0.0031308, c));
}

#ifdef BACKGROUND
void main() {
    vec3 dir = normalize(unproject(v_ndc, 1.0) - u_cam_pos.xyz);
    vec3 color = u_modes.y == 1 ? vec3(0.02, 0.03, 0.05)
                                : (u_flags.x == 1 ? water_background(dir, u_far)
                                                  : vec3(0.05, 0.065, 0.08));  // no water: a backdrop
    f_color = vec4(color, 1.0);
}
#elif defined(GOD_RAYS)
void main() {
    // This half-resolution pixel covers four of the scene's; the nearest of them bounds the
    // shafts (so they stop at silhouettes rather than bleeding past them).
    ivec2 px = ivec2(gl_FragCoord.xy) * 2;
    ivec2 last = textureSize(u_depth_tex, 0) - 1;
    float d = 1.0;
    for (int k = 0; k < 4; ++k) {
        ivec2 q = min(px + ivec2(k & 1, k >> 1), last);
        d = min(d, texelFetch(u_depth_tex, q, 0).r);
    }
    vec3 dir = normalize(unproject(v_ndc, 1.0) - u_cam_pos.xyz);
    float dist = d < 1.0 ? distance(unproject(v_ndc, d), u_cam_pos.xyz) : u_far;
    f_color = vec4(god_rays(dir, dist), 1.0);
}
#else
void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    vec3 color = texelFetch(u_hdr, px, 0).rgb;
    if (u_flags.z == 1 && u_modes.y == 0) {
        color += texture(u_rays, gl_FragCoord.xy / vec2(textureSize(u_hdr, 0))).rgb;
    }
    f_color = vec4(tonemap(color), 1.0);
}
#endif
#endif

// Caustics: the bright net that surface waves focus onto the bed. The net is the edges of a
// cellular (Worley) pattern whose feature points drift with time; two octaves moving in
// different directions make it shimmer. Light reaching a point at p travelled along the sun
// direction from the surface, so the pattern is looked up where that ray left the surface.
// The factor averages about 1, so caustics move light around without adding energy.
// The net's edge distance comes from a tiling, looping 3D texture (caustics_bake.glsl, baked
// once per context by reefcli/render/caustics.py and bound at unit 7).
#ifndef REEF_CAUSTICS_GLSL
#define REEF_CAUSTICS_GLSL
#include "noise.glsl"
#include "frame.glsl"

#define CAUSTIC_CELLS 6       // cells across the texture's tile
#define CAUSTIC_PERIOD 12.566370614359172  // seconds per loop of its time axis

#ifndef COMPUTE_SHADER
layout(binding = 7) uniform sampler3D u_caustics;

// Worley edge distance f2 - f1 at p (cells) and time t (s): 0 on the cell edges.
float caustic_cells(vec2 p, float t) {
    vec3 at = vec3(p / float(CAUSTIC_CELLS), t / CAUSTIC_PERIOD);
    return texture(u_caustics, at).r;
}

// Where the light reaching p crossed the surface (z = 0), in the reef's frame.
vec2 surface_entry(vec3 p) {
    vec3 s = u_sun_dir.xyz;
    return p.xy + u_origin.xy - s.xy * (p.z / min(s.z, -1e-3));
}

// Mean-one caustic factor at p, fading with depth (waves focus less at depth) and scale (m).
float caustics(vec3 p, float scale) {
    if (u_flags.y == 0) return 1.0;
    vec2 q = surface_entry(p) / scale;
    float t = frame_time();
    float e = min(caustic_cells(q, t), caustic_cells(q * 1.7 + vec2(3.1, 7.7), t * 1.3 + 2.9));
    float net = exp(-e * 9.0) * 4.2;  // mean of exp(-9 e) over a cell is about 1 / 4.2
    float fade = exp(-0.08 * water_depth(p));
    return mix(1.0, net, 0.55 * fade);
}
#endif
#endif

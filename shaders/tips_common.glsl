// Tip instances and the one cull + LOD test, shared by tips_cull.glsl (compute),
// tips_feedback.glsl (vertex + geometry, the paper's pass 1) and tips.glsl (pass 2), so the
// two culling methods and the renderer agree bit for bit. Needs LODS defined. The camera
// (frustum planes, eye, pixels per metre) comes from the per-frame block of frame.glsl.
#include "frame.glsl"

// One instance: 7 words (reefcli/render/tips/arrays.py packs them). The quaternion and the
// phase stay f16 as baked; unpackHalf2x16 reads them.
struct TipInstance {
    float px, py, pz, scale;
    uint qxy, qzw;
    uint type_phase;  // type in the low 16 bits, f16 phase in the high 16
};

layout(std430, binding = 0) readonly buffer TipInstances { TipInstance tip_inst[]; };
layout(std430, binding = 1) readonly buffer TipBounds { float tip_bound_radius[]; };

uniform float u_lod_pixels[LODS - 1]; // finest first; step to the next LOD below each
uniform float u_sway;                 // sway amplitude as a fraction of the tip's length
uniform float u_min_pixels;           // detail culling: drop spheres smaller on screen (0: off)
uniform float u_motion_reach;         // the dynamics' largest displacement this frame (m)

vec3 tip_position(TipInstance t) { return vec3(t.px, t.py, t.pz); }
vec4 tip_quat(TipInstance t) {
    return normalize(vec4(unpackHalf2x16(t.qxy), unpackHalf2x16(t.qzw)));
}
uint tip_type(TipInstance t) { return t.type_phase & 0xffffu; }
float tip_phase(TipInstance t) { return unpackHalf2x16(t.type_phase >> 16).x; }

vec3 quat_rotate(vec4 q, vec3 v) { return v + 2.0 * cross(q.xyz, cross(q.xyz, v) + q.w * v); }

// -1 when the instance's bounding sphere is outside the frustum, else its LOD. The sphere is
// LOD 0's bound around the tip's middle (0, 0, 0.5), grown by the sway so a bending tip never
// pokes out of it; the LOD comes from the sphere's projected diameter in pixels, measured by
// distance (not depth) so turning the camera does not change LODs. Grown by the dynamics'
// reach too, so a tip the water moves stays inside it. Spheres under
// u_min_pixels across are dropped as well (detail culling; off at 0).
int tip_cull_lod(TipInstance t) {
    vec3 c = tip_position(t) + (0.5 * t.scale) * quat_rotate(tip_quat(t), vec3(0.0, 0.0, 1.0));
    float r = (tip_bound_radius[tip_type(t)] + u_sway) * t.scale + u_motion_reach;
    for (int k = 0; k < 6; ++k) {
        if (dot(u_planes[k].xyz, c) + u_planes[k].w < -r) return -1;
    }
    float pixels = 2.0 * r * u_viewport.z / max(distance(c, u_cam_pos.xyz), 1e-6);
    if (pixels < u_min_pixels) return -1;
    int lod = 0;
    while (lod < LODS - 1 && pixels < u_lod_pixels[lod]) ++lod;
    return lod;
}

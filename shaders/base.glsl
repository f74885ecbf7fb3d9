// Base meshes expanded on the GPU (paper section 5.2.1): PN-AEN patches of 9 control points
// (reefcli/render/pnaen.py), adaptive tessellation with per-patch frustum culling, then the
// species' parameter map offsets the surface (spines, bumps). The patch math is in
// include/pnaen.glsl (shared with the offline expansion, expand.glsl).
//
// Crack-freedom: two patches sharing an edge must produce bit-identical vertices on it. The
// edge factor depends only on the edge's two world-space endpoints (symmetric in them), and
// every value on an edge is evaluated canonically (include/pnaen.glsl). Define
// EXPAND_CAPTURE and load the vertex, tessellation and geometry stages to append the
// tessellated triangles to a storage buffer instead of rasterising them (tests); rendering
// loads every stage but the geometry one. ID_PASS (reefcli/render/ids.py) writes, instead of
// a colour, the species' index in the legend and the individual's population index (exact
// floats below 2^24) of every pixel; DEPTH_ONLY draws depth alone (the shadow map).
#include "frame.glsl"

#if defined(VERTEX_SHADER)
in vec3 in_pos;
in vec3 in_normal;
in vec4 in_tangent;
in vec2 in_uv;
in vec2 in_dom_uv;
in vec4 in_inst;   // per instance: world position xyz, uniform scale w
in float in_yaw;   // per instance: rotation about +z (radians)
in vec4 in_sway;   // per instance: the dynamics' sway (reefcli/render/motion_gpu.py): the
                   // base bends by xyz * (h / w)^2 at height h over it; w = 0: still
#ifdef ID_PASS
in float in_individual;  // per instance: its population index
#else
in vec3 in_tint;         // per instance: its colour, a multiplier of the species' (linear)
#endif

#include "drape.glsl"

// Fish swim (u_swim.w = 1): a body wave along the body's +x axis (mesh units), lateral
// (local y), growing toward the tail: u_swim.x amplitude per unit of body length,
// u_swim.y the body's length, u_swim.z tail beats per second.
uniform vec4 u_swim;

vec3 swim(vec3 p, float phase) {
    float along = clamp((u_swim.y * 0.5 - p.x) / max(u_swim.y, 1e-6), 0.0, 1.0);
    float wave = sin(6.2831853 * (p.x / max(u_swim.y, 1e-6)
                                  - u_swim.z * u_cam_pos.w) + phase);
    return p + vec3(0.0, u_swim.x * u_swim.y * (0.2 + along * along) * wave, 0.0);
}

#ifdef BASE_PLAIN
// Batches too far for any edge to get more than one segment are drawn as plain triangles:
// the corners displaced exactly as the tessellation path displaces them at factor 1 (the
// point's dominant uv), so switching a batch between the two paths changes nothing.
#include "pnaen.glsl"
uniform sampler2D u_param;
uniform vec2 u_repeat;
uniform float u_disp_scale;
uniform float u_height_max;
out vec3 te_pos;
out vec3 te_normal;
out vec2 te_uv;
out float te_level;
out float te_height;
#ifdef ID_PASS
flat out float te_individual;
#else
flat out vec3 te_tint;
#endif
#else
out vec3 v_pos;
out vec3 v_normal;
out vec4 v_tangent;
out vec2 v_uv;
out vec2 v_dom_uv;
out float v_scale;
flat out int v_id;
#ifdef ID_PASS
flat out float v_individual;
#else
flat out vec3 v_tint;
#endif
#endif

void main() {
    float c = cos(in_yaw), s = sin(in_yaw);
    mat3 r = mat3(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0);
    vec3 local = in_pos;
    if (u_swim.w > 0.0) local = swim(local, 6.2831853 * fract(in_inst.x * 1.37 + in_inst.y * 2.71));
    vec3 pos = in_inst.xyz + r * (local * in_inst.w);
    if (in_sway.w > 0.0) {
        float hs = clamp((pos.z - in_inst.z) / in_sway.w, 0.0, 1.0);
        pos += in_sway.xyz * (hs * hs);
    }
    vec3 nrm = r * in_normal;
    vec4 tan = vec4(r * in_tangent.xyz, in_tangent.w);
    if (u_drape > 0.0) drape(pos, nrm, tan, in_inst.xy);
#ifdef BASE_PLAIN
    nrm = normalize(nrm);
    float h = 0.0;
    if (u_disp_scale > 0.0) {
        h = pn_displace(pos, nrm, tan, in_dom_uv, u_param, u_repeat, in_inst.w * u_disp_scale,
                        u_height_max);
    }
    te_pos = pos;
    te_normal = nrm;
    te_uv = in_uv;
    te_level = 1.0;
    te_height = h;
#ifdef ID_PASS
    te_individual = in_individual;
#else
    te_tint = in_tint;
#endif
    gl_Position = u_view_proj * vec4(pos, 1.0);
#else
    v_pos = pos;
    v_normal = nrm;
    v_tangent = tan;
    v_uv = in_uv;
    v_dom_uv = in_dom_uv;
    v_scale = in_inst.w;
    v_id = gl_VertexID;
#ifdef ID_PASS
    v_individual = in_individual;
#else
    v_tint = in_tint;
#endif
#endif
}
#endif

#if defined(TESS_CONTROL_SHADER) || defined(TESS_EVALUATION_SHADER)
#include "pnaen.glsl"
uniform float u_fixed_level;  // > 0: every factor is this; 0: adaptive
uniform float u_expand;       // 0: base mesh only (factor 1, no displacement)
uniform float u_height_max;   // largest |displacement| of the species at scale 1 (m)
uniform int u_cull;           // 1: per-patch frustum test
#endif

#if defined(TESS_CONTROL_SHADER)
layout(vertices = 3) out;

in vec3 v_pos[];
in vec3 v_normal[];
in vec4 v_tangent[];
in vec2 v_uv[];
in vec2 v_dom_uv[];
in float v_scale[];
flat in int v_id[];
#ifdef ID_PASS
flat in float v_individual[];
patch out float p_individual;
#else
flat in vec3 v_tint[];
patch out vec3 p_tint;
#endif

out vec3 c_pos[];
out vec3 c_normal[];
out vec4 c_tangent[];
out vec2 c_uv[];
out vec2 c_dom_uv[];
out float c_scale[];
// Per edge e (corner e -> e+1): the two cubic control points (near corner e, near e+1),
// the quadratic mid-edge normal, and the edge's UVs at corners e and e+1 (the dominant
// side's on a seam).
patch out vec3 p_b[6];
patch out vec3 p_n[3];
patch out vec4 p_edge_uv[3];
#ifdef EXPAND_CAPTURE
patch out ivec3 p_corner_ids;  // names the patch in a capture (gl_PrimitiveID is not
                               // reliable in the tessellation stages on every driver)
#endif

float edge_factor(vec3 a, vec3 b) {
    if (u_fixed_level > 0.0) return u_fixed_level;
    if (u_expand == 0.0) return 1.0;
    vec3 mid = (a + b) * 0.5;
    float dist = max(distance(mid, u_cam_pos.xyz), 1e-3);
    float px = distance(a, b) * u_viewport.z / dist;
    return clamp(ceil(px / u_viewport.w), 1.0, float(u_modes.z));
}

bool patch_visible() {
    if (u_cull == 0) return true;
    vec3 c = (v_pos[0] + v_pos[1] + v_pos[2]) / 3.0;
    float r = max(max(distance(c, v_pos[0]), distance(c, v_pos[1])), distance(c, v_pos[2]));
    // The PN bulge stays within a quarter of the edge length; the skin adds its height.
    r = r * 1.25 + u_height_max * v_scale[0] * u_expand;
    for (int i = 0; i < 6; ++i) {
        if (dot(u_planes[i].xyz, c) + u_planes[i].w < -r) return false;
    }
    // Back side of a closed mesh: every corner normal turned well away from the eye. (At a
    // silhouette the normals are near 90 degrees and the patch stays; the skin offsets along
    // the normal, so a patch facing away displaces away from the eye.)
    float facing = -1.0;
    for (int i = 0; i < 3; ++i) {
        facing = max(facing, dot(normalize(u_cam_pos.xyz - v_pos[i]), v_normal[i]));
    }
    return facing > -0.3;
}

void main() {
    c_pos[gl_InvocationID] = v_pos[gl_InvocationID];
    c_normal[gl_InvocationID] = v_normal[gl_InvocationID];
    c_tangent[gl_InvocationID] = v_tangent[gl_InvocationID];
    c_uv[gl_InvocationID] = v_uv[gl_InvocationID];
    c_dom_uv[gl_InvocationID] = v_dom_uv[gl_InvocationID];
    c_scale[gl_InvocationID] = v_scale[gl_InvocationID];
    if (gl_InvocationID != 0) return;
    // Culled patches stop here, before the edge set-up (most of a far view's patches).
    if (!patch_visible()) {
        gl_TessLevelOuter[0] = gl_TessLevelOuter[1] = gl_TessLevelOuter[2] = 0.0;
        gl_TessLevelInner[0] = 0.0;
        return;
    }
#ifdef EXPAND_CAPTURE
    p_corner_ids = ivec3(v_id[0], v_id[1], v_id[2]);
#endif
#ifdef ID_PASS
    p_individual = v_individual[0];
#else
    p_tint = v_tint[0];
#endif

    for (int e = 0; e < 3; ++e) {
        int j = (e + 1) % 3, ka = 4 + 2 * e, kb = 3 + 2 * e;  // neighbour's vertex at a, b
        vec3 near_a, near_b, nmid;
        vec4 euv;
        pn_edge(v_pos[e], v_normal[e], v_pos[j], v_normal[j],
                v_pos[ka], v_normal[ka], v_pos[kb], v_normal[kb],
                ivec4(v_id[e], v_id[j], v_id[ka], v_id[kb]),
                v_uv[e], v_uv[j], v_uv[ka], v_uv[kb], near_a, near_b, nmid, euv);
        p_b[2 * e] = near_a;
        p_b[2 * e + 1] = near_b;
        p_n[e] = nmid;
        p_edge_uv[e] = euv;
    }

    // gl_TessLevelOuter[k] is the edge opposite corner k: [0] = edge 1, [1] = edge 2,
    // [2] = edge 0.
    float f0 = edge_factor(v_pos[0], v_pos[1]);
    float f1 = edge_factor(v_pos[1], v_pos[2]);
    float f2 = edge_factor(v_pos[2], v_pos[0]);
    gl_TessLevelOuter[0] = f1;
    gl_TessLevelOuter[1] = f2;
    gl_TessLevelOuter[2] = f0;
    gl_TessLevelInner[0] = max(max(f0, f1), f2);
}
#endif

#if defined(TESS_EVALUATION_SHADER)
layout(triangles, equal_spacing, ccw) in;

in vec3 c_pos[];
in vec3 c_normal[];
in vec4 c_tangent[];
in vec2 c_uv[];
in vec2 c_dom_uv[];
in float c_scale[];
patch in vec3 p_b[6];
patch in vec3 p_n[3];
patch in vec4 p_edge_uv[3];
#ifdef EXPAND_CAPTURE
patch in ivec3 p_corner_ids;
#endif
#ifdef ID_PASS
patch in float p_individual;
flat out float te_individual;
#else
patch in vec3 p_tint;
flat out vec3 te_tint;
#endif

uniform sampler2D u_param;  // rgb: offset direction in the tangent frame, a: metres
uniform vec2 u_repeat;      // the map repeats ru x rv times over the uv square
uniform float u_disp_scale; // 0 turns displacement off

out vec3 te_pos;
out vec3 te_normal;
out vec2 te_uv;
out float te_level;
out float te_height;
#ifdef EXPAND_CAPTURE
out vec3 te_coord;
flat out ivec3 te_patch;
#endif

void main() {
    PnPatch P;
    for (int i = 0; i < 3; ++i) {
        P.pos[i] = c_pos[i];
        P.nrm[i] = c_normal[i];
        P.tan[i] = c_tangent[i];
        P.uv[i] = c_uv[i];
        P.dom[i] = c_dom_uv[i];
        P.n[i] = p_n[i];
        P.euv[i] = p_edge_uv[i];
    }
    for (int i = 0; i < 6; ++i) P.b[i] = p_b[i];
    vec3 w = gl_TessCoord;
    vec3 edge_n = vec3(gl_TessLevelOuter[2], gl_TessLevelOuter[0], gl_TessLevelOuter[1]);
    vec3 p, nrm;
    vec4 tan;
    vec2 duv, uv;
    pn_eval(P, w, edge_n, p, nrm, tan, duv, uv);
    float h = 0.0;
    if (u_expand > 0.0 && u_disp_scale > 0.0) {
        h = pn_displace(p, nrm, tan, duv, u_param, u_repeat, c_scale[0] * u_disp_scale,
                        u_height_max);
    }
    te_pos = p;
    te_normal = nrm;
    te_uv = uv;
    te_level = gl_TessLevelInner[0];
    te_height = h;
#ifdef ID_PASS
    te_individual = p_individual;
#else
    te_tint = p_tint;
#endif
#ifdef EXPAND_CAPTURE
    te_coord = w;
    te_patch = p_corner_ids;
#else
    gl_Position = u_view_proj * vec4(p, 1.0);
#endif
}
#endif

#if defined(GEOMETRY_SHADER) && defined(WIREFRAME)
// --wireframe: the corners' barycentric vectors for include/wireframe.glsl.
layout(triangles) in;
layout(triangle_strip, max_vertices = 3) out;
in vec3 te_pos[];
in vec3 te_normal[];
in vec2 te_uv[];
in float te_level[];
in float te_height[];
out vec3 w_pos;
out vec3 w_normal;
out vec2 w_uv;
out float w_level;
out float w_height;
noperspective out vec3 w_bary;

void main() {
    for (int i = 0; i < 3; ++i) {
        w_pos = te_pos[i];
        w_normal = te_normal[i];
        w_uv = te_uv[i];
        w_level = te_level[i];
        w_height = te_height[i];
        w_bary = vec3(i == 0, i == 1, i == 2);
        gl_Position = gl_in[i].gl_Position;
        EmitVertex();
    }
    EndPrimitive();
}
#elif defined(GEOMETRY_SHADER)
// Capture only (load with the vertex, tessellation and geometry stages, rasterizer discard):
// each tessellated triangle is appended to a storage buffer, 3 vertices x 14 floats
// (position, normal, uv, tessellation coordinate, the patch's three corner vertex ids). The
// order is the driver's; readers sort by patch and coordinate.
layout(triangles) in;
layout(points, max_vertices = 1) out;

in vec3 te_pos[];
in vec3 te_normal[];
in vec2 te_uv[];
in vec3 te_coord[];
flat in ivec3 te_patch[];

layout(std430, binding = 1) buffer Capture {
    uint cap_count;     // triangles produced (may exceed the capacity: the caller checks)
    uint cap_capacity;  // triangles that fit in cap_data
    uint cap_pad[2];
    float cap_data[];
};

void main() {
    uint slot = atomicAdd(cap_count, 1u);
    if (slot >= cap_capacity) return;
    uint base = slot * 42u;
    for (int i = 0; i < 3; ++i) {
        uint o = base + uint(i) * 14u;
        cap_data[o + 0u] = te_pos[i].x;
        cap_data[o + 1u] = te_pos[i].y;
        cap_data[o + 2u] = te_pos[i].z;
        cap_data[o + 3u] = te_normal[i].x;
        cap_data[o + 4u] = te_normal[i].y;
        cap_data[o + 5u] = te_normal[i].z;
        cap_data[o + 6u] = te_uv[i].x;
        cap_data[o + 7u] = te_uv[i].y;
        cap_data[o + 8u] = te_coord[i].x;
        cap_data[o + 9u] = te_coord[i].y;
        cap_data[o + 10u] = te_coord[i].z;
        cap_data[o + 11u] = float(te_patch[i].x);
        cap_data[o + 12u] = float(te_patch[i].y);
        cap_data[o + 13u] = float(te_patch[i].z);
    }
}
#endif

#if defined(FRAGMENT_SHADER)
#include "material.glsl"

#ifdef WIREFRAME
#include "wireframe.glsl"
in vec3 w_pos;
in vec3 w_normal;
in vec2 w_uv;
in float w_level;
in float w_height;
noperspective in vec3 w_bary;
layout(location = 0) out vec4 f_color;

void main() {
    vec4 c = base_material(w_pos, w_normal, w_uv, w_level, w_height);
    f_color = vec4(wire_color(c.rgb, w_bary), 1.0);
}
#elif defined(DEPTH_ONLY)
// The shadow map (reefcli/render/shadows.py): depth alone, nothing shaded.
void main() {}
#elif defined(ID_PASS)
flat in float te_individual;
uniform float u_species_index;  // the species' index in the legend
layout(location = 0) out vec4 f_id;

void main() { f_id = vec4(u_species_index, te_individual, 0.0, 1.0); }
#else
in vec3 te_pos;
in vec3 te_normal;
in vec2 te_uv;
in float te_level;
in float te_height;
flat in vec3 te_tint;
layout(location = 0) out vec4 f_color;

void main() { f_color = base_material(te_pos, te_normal, te_uv, te_level, te_height, te_tint); }
#endif
#endif

// Pass 2 of the tip instancing: the atlas mesh of one (type, LOD) drawn once per entry of
// that stream. The per-instance attribute is the instance index that pass 1 appended; the
// indirect command's baseInstance points the attribute at the stream's region. The vertex
// shader poses the unit tip (base at the origin, length 1 along +z) by the instance's
// quaternion and scale and sways it gently by its phase and the frame time; the fragment
// shader shades with the reef's underwater lighting (lighting.glsl).
//
// Defines: LODS; CAPTURE_ALBEDO for the impostor capture (TipPass.draw_range): the unlit
// linear albedo, as base.glsl's capture writes it; ID_PASS (reefcli/render/ids.py): the
// species' legend index and the owner's population index, as base.glsl's ID pass.

#include "../tips_common.glsl"

#ifdef VERTEX_SHADER
layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 3) in uint in_instance;

uniform float u_sway_hz;     // sway cycles per second
uniform vec2 u_current;      // unit direction of the water's swing, world xy

// The dynamics (reefcli/render/motion_gpu.py), when u_motion = 1: per instance a slot in the
// moving tips' table (0xffffffff: not moving); an entry is (first control point, points,
// sway slot or -1, 0). A tip along a chain follows the chain's displacement from its rest
// pose, a Catmull-Rom curve through the control points' displacements from the base (z = 0)
// to the end (z = 1); a tip of a swaying individual moves with its body (base.glsl's sway).
layout(std430, binding = 7) readonly buffer MotionSlots { uint motion_slot[]; };
layout(std430, binding = 8) readonly buffer MotionTips { ivec4 motion_tip[]; };
layout(std430, binding = 9) readonly buffer MotionPoints { vec4 motion_point[]; };
layout(std430, binding = 10) readonly buffer MotionSway { vec4 motion_sway[]; };  // 2 per
// individual: (bend xyz, reach), (base xyz, 0)
uniform int u_motion;

vec3 chain_displacement(int first, int n, float z) {
    float u = clamp(z, 0.0, 1.0) * float(n - 1);
    int j = min(int(floor(u)), n - 2);
    float f = u - float(j);
    vec3 p0 = motion_point[first + max(j - 1, 0)].xyz;
    vec3 p1 = motion_point[first + j].xyz;
    vec3 p2 = motion_point[first + j + 1].xyz;
    vec3 p3 = motion_point[first + min(j + 2, n - 1)].xyz;
    return 0.5 * (2.0 * p1 + (p2 - p0) * f + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * f * f
                  + (3.0 * p1 - p0 - 3.0 * p2 + p3) * f * f * f);
}

vec3 sway_displacement(int s, vec3 p) {
    vec4 bend = motion_sway[2 * s];
    float h = clamp((p.z - motion_sway[2 * s + 1].z) / max(bend.w, 1e-6), 0.0, 1.0);
    return bend.xyz * (h * h);
}

out vec3 v_world;
out vec3 v_normal;
out float v_height;
flat out uint v_type;
#ifdef ID_PASS
layout(std430, binding = 11) readonly buffer TipOwners { uint tip_owner[]; };
flat out float v_owner;
#else
// Per instance, its owner's colour as a multiplier of the species' (reefcli/colors.py): a
// polyp takes the tint of the colony it grows on.
layout(std430, binding = 13) readonly buffer TipTints { vec4 tip_tint[]; };
flat out vec3 v_tint;
#endif

void main() {
    TipInstance t = tip_inst[in_instance];
#ifdef ID_PASS
    v_owner = float(tip_owner[in_instance]);
#else
    v_tint = tip_tint[in_instance].rgb;
#endif
    vec4 q = tip_quat(t);
    vec3 axis = quat_rotate(q, vec3(0.0, 0.0, 1.0));
    vec3 p = tip_position(t) + t.scale * quat_rotate(q, in_position);
    vec3 n = quat_rotate(q, in_normal);

    // Sway: bend across the tip's axis, growing with the square of the height along it, so
    // the base stays put and the end moves at most u_sway tip lengths (the cull sphere is
    // grown by as much). Each instance swings on its own phase.
    float z = clamp(in_position.z, 0.0, 1.0);
    uint slot = u_motion == 1 ? motion_slot[in_instance] : 0xffffffffu;
    if (slot != 0xffffffffu) {
        ivec4 m = motion_tip[slot];
        if (m.z >= 0) p += sway_displacement(m.z, tip_position(t));
        if (m.x >= 0) {
            p += chain_displacement(m.x, m.y, z);
            // The same first-order normal as the sway's below, with the chain's slope.
            vec3 g = (chain_displacement(m.x, m.y, z + 0.02)
                      - chain_displacement(m.x, m.y, z - 0.02)) / (0.04 * t.scale);
            n -= dot(g, n) * axis;
        }
    } else {
        vec3 across = vec3(u_current, 0.0) - axis * dot(vec3(u_current, 0.0), axis);
        float swing = u_sway * sin(6.2831853 * (tip_phase(t) + frame_time() * u_sway_hz));
        p += (t.scale * swing * z * z) * across;
        // Normals of the bent surface: p -> p + f(z) across has Jacobian I + across g^T with
        // g = f'(z) axis / scale, and across is orthogonal to axis: n' = n - g (across . n).
        n -= (2.0 * swing * z * dot(across, n)) * axis;
    }

    v_world = p;
    v_normal = n;
    v_height = z;
    v_type = tip_type(t);
    gl_Position = u_view_proj * vec4(p, 1.0);
}
#endif

#ifdef FRAGMENT_SHADER
#include "lighting.glsl"

layout(std430, binding = 6) readonly buffer TipColors { vec4 tip_color[]; };  // linear rgb, roughness

in vec3 v_world;
in vec3 v_normal;
in float v_height;
flat in uint v_type;
#ifndef ID_PASS
flat in vec3 v_tint;
#endif

uniform int u_lod;

layout(location = 0) out vec4 f_color;

#ifdef ID_PASS
layout(std430, binding = 12) readonly buffer TipSpecies { float tip_species[]; };
flat in float v_owner;

void main() { f_color = vec4(tip_species[v_type], v_owner, 0.0, 1.0); }
#else
void main() {
    // Tips are thin open shells seen from both sides.
    vec3 n = normalize(gl_FrontFacing ? v_normal : -v_normal);
    // A little darker towards the base, where neighbours shade it.
    vec3 albedo = tip_color[v_type].rgb * v_tint * mix(0.7, 1.0, v_height);
#ifdef CAPTURE_ALBEDO
    f_color = vec4(albedo, 1.0);
    return;
#endif
    if (u_modes.x == 1) albedo = lod_color(float(u_lod));
    if (u_modes.y == 1) {
        f_color = vec4(u_modes.x == 1 ? albedo : vec3(0.85), 1.0);
        return;
    }
    f_color = vec4(reef_shade(albedo, n, v_world, tip_color[v_type].a), 1.0);
}
#endif
#endif

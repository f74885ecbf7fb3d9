// Plain instanced triangle meshes: the fully expanded geometry (reefcli/render/expand.py)
// drawn without tessellation, with the same instance transform, colour per colony, drape of
// the substrate over the bed and material as base.glsl. The benchmark compares this path
// against the GPU expansion.
#include "frame.glsl"

#if defined(VERTEX_SHADER)
in vec3 in_pos;
in vec3 in_normal;  // the smooth PN normal before displacement (as base.glsl shades with)
in vec2 in_uv;
in float in_height;
in vec4 in_inst;
in float in_yaw;
in vec3 in_tint;  // per instance: its colour, a multiplier of the species' (linear)
#include "drape.glsl"

out vec3 te_pos;
out vec3 te_normal;
out vec2 te_uv;
out float te_height;
flat out vec3 te_tint;

void main() {
    float c = cos(in_yaw), s = sin(in_yaw);
    mat3 r = mat3(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0);
    vec3 pos = in_inst.xyz + r * (in_pos * in_inst.w);
    vec3 nrm = r * in_normal;
    vec4 tan = vec4(1.0, 0.0, 0.0, 1.0);  // unused: the expanded mesh is displaced already
    if (u_drape > 0.0) drape(pos, nrm, tan, in_inst.xy);
    te_pos = pos;
    te_normal = nrm;
    te_uv = in_uv;
    te_height = in_height;
    te_tint = in_tint;
    gl_Position = u_view_proj * vec4(te_pos, 1.0);
}
#endif

#if defined(FRAGMENT_SHADER)
#include "material.glsl"

in vec3 te_pos;
in vec3 te_normal;
in vec2 te_uv;
in float te_height;
flat in vec3 te_tint;
uniform float u_level;
layout(location = 0) out vec4 f_color;

void main() { f_color = base_material(te_pos, te_normal, te_uv, u_level, te_height, te_tint); }
#endif

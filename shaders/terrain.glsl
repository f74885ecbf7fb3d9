// The seabed from the depth map (paper: "endless terrains"): a grid of quad patches over the
// map, each tessellated by its edges' projected size (edge factors depend only on the edge's
// endpoints, so neighbours agree), culled against the frustum by its height range, displaced
// by the depth texture in the evaluation stage and shaded sand / rubble / rock by depth and
// slope.
#include "frame.glsl"

uniform sampler2D u_depth;  // r: depth in metres (positive down; dry cells hold -0.5)
uniform vec2 u_map_size;    // metres across x and y
uniform vec2 u_map_corner;  // where the texture's corner lies (a tile's margin: -1 cell)
uniform vec2 u_texel;       // 1 / (columns, rows)

// The seabed height z = -depth at map position xy, bilinear between cell centres (as
// reefcli.simulate.tables.seabed_z does for the population's z).
float seabed_z(vec2 xy) {
    return -textureLod(u_depth, (xy - u_map_corner) / u_map_size, 0.0).r;
}

#if defined(VERTEX_SHADER)
in vec2 in_xy;      // patch corner
in vec2 in_zrange;  // the patch's lowest and highest seabed z

out vec2 v_xy;
out vec2 v_zrange;

void main() {
    v_xy = in_xy;
    v_zrange = in_zrange;
}
#endif

#if defined(TESS_CONTROL_SHADER)
layout(vertices = 4) out;

in vec2 v_xy[];
in vec2 v_zrange[];
out vec2 c_xy[];
uniform float u_quality;    // pixels per tessellated edge
uniform float u_max_level;  // cap: about one segment per depth-map cell

float factor(vec2 a, vec2 b) {
    vec3 pa = vec3(a, seabed_z(a)), pb = vec3(b, seabed_z(b));
    float dist = max(distance((pa + pb) * 0.5, u_cam_pos.xyz), 1e-3);
    float px = distance(pa, pb) * u_viewport.z / dist;
    return clamp(ceil(px / u_quality), 1.0, u_max_level);
}

bool visible() {
    vec3 lo = vec3(min(v_xy[0], v_xy[2]), v_zrange[0].x);
    vec3 hi = vec3(max(v_xy[0], v_xy[2]), v_zrange[0].y);
    for (int i = 0; i < 6; ++i) {
        vec3 n = u_planes[i].xyz;
        vec3 p = vec3(n.x >= 0.0 ? hi.x : lo.x, n.y >= 0.0 ? hi.y : lo.y,
                      n.z >= 0.0 ? hi.z : lo.z);
        if (dot(n, p) + u_planes[i].w < 0.0) return false;
    }
    return true;
}

void main() {
    c_xy[gl_InvocationID] = v_xy[gl_InvocationID];
    if (gl_InvocationID != 0) return;
    // Corners 0 (x0,y0), 1 (x1,y0), 2 (x1,y1), 3 (x0,y1). For quads, outer[0] is the u = 0
    // edge (3-0), [1] v = 0 (0-1), [2] u = 1 (1-2), [3] v = 1 (2-3).
    bool keep = visible();
    float e30 = factor(v_xy[3], v_xy[0]), e01 = factor(v_xy[0], v_xy[1]);
    float e12 = factor(v_xy[1], v_xy[2]), e23 = factor(v_xy[2], v_xy[3]);
    gl_TessLevelOuter[0] = keep ? e30 : 0.0;
    gl_TessLevelOuter[1] = keep ? e01 : 0.0;
    gl_TessLevelOuter[2] = keep ? e12 : 0.0;
    gl_TessLevelOuter[3] = keep ? e23 : 0.0;
    gl_TessLevelInner[0] = keep ? max(e01, e23) : 0.0;
    gl_TessLevelInner[1] = keep ? max(e30, e12) : 0.0;
}
#endif

#if defined(TESS_EVALUATION_SHADER)
layout(quads, equal_spacing, ccw) in;

in vec2 c_xy[];
out vec3 te_pos;
out float te_level;

void main() {
    vec2 t = gl_TessCoord.xy;
    vec2 xy = mix(mix(c_xy[0], c_xy[1], t.x), mix(c_xy[3], c_xy[2], t.x), t.y);
    te_pos = vec3(xy, seabed_z(xy));
    te_level = max(gl_TessLevelInner[0], gl_TessLevelInner[1]);
    gl_Position = u_view_proj * vec4(te_pos, 1.0);
}
#endif

#if defined(GEOMETRY_SHADER)
// --wireframe only: the corners' barycentric vectors for include/wireframe.glsl.
layout(triangles) in;
layout(triangle_strip, max_vertices = 3) out;
in vec3 te_pos[];
in float te_level[];
out vec3 w_pos;
out float w_level;
noperspective out vec3 w_bary;

void main() {
    for (int i = 0; i < 3; ++i) {
        w_pos = te_pos[i];
        w_level = te_level[i];
        w_bary = vec3(i == 0, i == 1, i == 2);
        gl_Position = gl_in[i].gl_Position;
        EmitVertex();
    }
    EndPrimitive();
}
#endif

#if defined(FRAGMENT_SHADER)
#include "lighting.glsl"
#include "noise.glsl"
#include "wireframe.glsl"

#ifdef WIREFRAME
in vec3 w_pos;
in float w_level;
noperspective in vec3 w_bary;
#define te_pos w_pos
#define te_level w_level
#else
in vec3 te_pos;
in float te_level;
#endif
layout(location = 0) out vec4 f_color;

// Contact occlusion (reefcli/render/contact.py): the share of the sky a colony's base hides
// from the bed around it, in the reef's map frame of this draw.
uniform sampler2D u_contact;
uniform vec2 u_contact_size;      // the texture's extent (m)
uniform float u_contact_strength; // 0: off
// The bed shear stress the waves exert (Pa, environment.exr's shear_stress, on the depth
// texture's cells) read as coarse carbonate reef sand (about 1 mm) and rubble (2-6 cm)
// respond to it (Shields: a grain moves from theta = tau / ((rho_s - rho) g D) of about 0.05,
// the bed is swept flat in sheet flow from about 0.8): ripples across the waves' way from
// 0.5 Pa, flat sheet-flow sand from about 13 Pa, and from about 30 Pa, where even the gravel
// moves, a lag of rubble.
uniform sampler2D u_shear;
uniform int u_has_shear;
uniform vec2 u_wave_dir;  // unit vector the waves travel along
const float RIPPLE_M = 0.25;  // wave-ripple spacing (orbital ripples of coarse sand)

const vec3 SAND = vec3(0.74, 0.67, 0.52);
const vec3 RUBBLE = vec3(0.52, 0.48, 0.42);
const vec3 ROCK = vec3(0.30, 0.29, 0.27);
const vec3 TURF = vec3(0.28, 0.33, 0.22);  // algal turf on shallow rock
const vec3 LAND = vec3(0.45, 0.52, 0.30);

#ifdef ID_PASS
void main() { f_color = vec4(-1.0, -1.0, 0.0, 1.0); }  // the seabed: no species, no one
#else
void main() {
    vec2 xy = te_pos.xy;
    vec2 step = u_texel * u_map_size;  // one cell
    float dzdx = (seabed_z(xy + vec2(step.x, 0)) - seabed_z(xy - vec2(step.x, 0))) / (2.0 * step.x);
    float dzdy = (seabed_z(xy + vec2(0, step.y)) - seabed_z(xy - vec2(0, step.y))) / (2.0 * step.y);
    vec3 n = normalize(vec3(-dzdx, -dzdy, 1.0));
    float slope = 1.0 - n.z;  // 0 flat .. 1 vertical
    float depth = -te_pos.z;
    // Sand settles on flat ground, rubble collects on gentle slopes of the reef front and at
    // mid depth below the crest, bare rock shows where it is steep.
    vec2 reef_xy = xy + u_origin.xy;  // the grain continues across tiles
    float grain = fbm(reef_xy * 0.7);
    float fine = value_noise(reef_xy * 9.0);
    float tau = u_has_shear == 1 ? textureLod(u_shear, (xy - u_map_corner) / u_map_size, 0.0).r
                                 : 0.0;
    // Ripples: moving sand not yet swept flat, faded where a pixel spans half a ripple.
    float phase = dot(reef_xy, u_wave_dir) * (6.2831853 / RIPPLE_M) + 4.0 * grain;
    float ripples = smoothstep(0.3, 0.8, tau) * (1.0 - smoothstep(10.0, 16.0, tau))
                    * (1.0 - smoothstep(0.25, 0.5, fwidth(phase) / 6.2831853));
    if (ripples > 0.0) {
        n = normalize(n + vec3(u_wave_dir * (0.35 * ripples * cos(phase)), 0.0));
    }
    float rubble = smoothstep(0.06, 0.2, slope + 0.15 * (grain - 0.5))
                   * (0.6 + 0.4 * smoothstep(3.0, 12.0, depth));
    // A lag of rubble where the waves carry the sand away (the reef crest, the spur tops).
    rubble = max(rubble, smoothstep(25.0, 40.0, tau + 8.0 * (grain - 0.5)) * 0.85);
    float rock = smoothstep(0.28, 0.5, slope + 0.2 * (grain - 0.5));
    vec3 rock_col = mix(TURF, ROCK, smoothstep(2.0, 15.0, depth));
    vec3 albedo = mix(mix(SAND, RUBBLE, rubble), rock_col, rock);
    albedo *= 0.85 + 0.3 * fine;
    if (u_contact_strength > 0.0) {
        albedo *= 1.0 - u_contact_strength * texture(u_contact, xy / u_contact_size).r;
    }
    if (te_pos.z > 0.0) albedo = LAND;
    if (u_modes.x == 1) albedo = lod_color(log2(te_level) * 0.6);
#ifdef WIREFRAME
    f_color = vec4(wire_color(u_modes.x == 1 ? albedo : vec3(0.35, 0.4, 0.45), w_bary), 1.0);
#else
    f_color = vec4(reef_shade(albedo, n, te_pos, mix(0.9, 0.6, rock)), 1.0);
#endif
}
#endif
#endif

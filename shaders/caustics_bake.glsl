// The caustics net, baked once per context into a tiling, looping 3D texture (x, y: the
// pattern over CELLS x CELLS cells; z: time over one loop of PERIOD seconds) that
// include/caustics.glsl samples. Each texel is the Worley edge distance f2 - f1 of feature
// points that drift on closed orbits: the cell hash wraps every CELLS cells, so the pattern
// tiles, and each point circles at a whole number of turns per loop, so it loops in time.
// A 3D lookup with trilinear filtering costs a fraction of the 3 x 3 cell search it replaces
// in every fragment of every lit surface (two octaves of it per fragment before).
//
// Defines: SIZE and LAYERS (the image's texels across and in time); the tile's cells and
// loop period are include/caustics.glsl's, which samples it.
#ifdef COMPUTE_SHADER
#include "caustics.glsl"
#define CELLS CAUSTIC_CELLS
#define PERIOD CAUSTIC_PERIOD

layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;
layout(r16f, binding = 0) writeonly uniform image3D u_net;

float cell_edges(vec2 p, float t) {
    vec2 i = floor(p), f = fract(p);
    float f1 = 8.0, f2 = 8.0;
    for (int y = -1; y <= 1; ++y) {
        for (int x = -1; x <= 1; ++x) {
            vec2 g = vec2(x, y);
            vec2 o = hash22(mod(i + g, float(CELLS)));
            // 1, 2 or 3 turns a loop: about 0.5 to 1.5 radians a second.
            float turns = 1.0 + floor(3.0 * o.y);
            o = 0.5 + 0.45 * sin(6.2831853 * (turns * t / float(PERIOD) + o));
            float d = length(g + o - f);
            if (d < f1) { f2 = f1; f1 = d; } else if (d < f2) { f2 = d; }
        }
    }
    return f2 - f1;  // 0 on the cell edges
}

void main() {
    ivec3 texel = ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(texel, ivec3(SIZE, SIZE, LAYERS)))) return;
    vec2 p = (vec2(texel.xy) + 0.5) * (float(CELLS) / float(SIZE));
    float t = float(texel.z) * (float(PERIOD) / float(LAYERS));
    imageStore(u_net, texel, vec4(cell_edges(p, t)));
}
#endif

// Pass 1 of the tip instancing, the modern form: one thread per instance tests its bounding
// sphere and LOD (tips_common.glsl) and appends its index to the (type, LOD) stream; the
// append counters are the instanceCount fields of the DrawElementsIndirectCommand buffer
// that pass 2 draws from, so no count ever comes back to the CPU.
//
// Defines: LODS, STREAMS (= types * LODS), RESET_COMMANDS for the kernel that rewrites the
// commands from the atlas ranges before a cull, LOCAL_APPEND to gather appends per work group
// in shared memory first (one global atomic per stream and group instead of per instance).

#ifdef COMPUTE_SHADER
#include "../tips_common.glsl"

layout(local_size_x = 256) in;

// 5 words per command (count, instanceCount, firstIndex, baseVertex, baseInstance), command
// lod * types + type so each LOD's commands are one multi-draw.
layout(std430, binding = 2) buffer Commands { uint cmd[]; };
layout(std430, binding = 3) writeonly buffer Streams { uint stream[]; };
// 4 words per command: first index, index count, base vertex, first slot of the type's
// instances (the type's region in every LOD stream).
layout(std430, binding = 4) readonly buffer Ranges { int range[]; };

uniform uint u_first;          // the first instance of this dispatch's range
uniform uint u_count;          // instances in the range
uniform uint u_types;
uniform uint u_stream_stride;  // words between one LOD's stream and the next's

#ifdef RESET_COMMANDS
void main() {
    uint c = gl_GlobalInvocationID.x;
    if (c >= uint(STREAMS)) return;
    uint lod = c / u_types;
    cmd[5u * c + 0u] = uint(range[4u * c + 1u]);
    cmd[5u * c + 1u] = 0u;
    cmd[5u * c + 2u] = uint(range[4u * c + 0u]);
    cmd[5u * c + 3u] = uint(range[4u * c + 2u]);
    cmd[5u * c + 4u] = lod * u_stream_stride + uint(range[4u * c + 3u]);
}
#else

#ifdef LOCAL_APPEND
shared uint s_count[STREAMS];
shared uint s_base[STREAMS];
#endif

void main() {
    // 2D grid so more than 65535 * 256 instances fit in one dispatch.
    uint k = (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * 256u
        + gl_LocalInvocationIndex;
    uint i = u_first + k;
    int slot = -1;
    if (k < u_count) {
        TipInstance t = tip_inst[i];
        int lod = tip_cull_lod(t);
        if (lod >= 0) slot = lod * int(u_types) + int(tip_type(t));
    }
#ifdef LOCAL_APPEND
    for (uint s = gl_LocalInvocationIndex; s < uint(STREAMS); s += 256u) s_count[s] = 0u;
    barrier();
    uint local = 0u;
    if (slot >= 0) local = atomicAdd(s_count[slot], 1u);
    barrier();
    for (uint s = gl_LocalInvocationIndex; s < uint(STREAMS); s += 256u) {
        if (s_count[s] > 0u) s_base[s] = atomicAdd(cmd[5u * s + 1u], s_count[s]);
    }
    barrier();
    if (slot >= 0) stream[cmd[5u * uint(slot) + 4u] + s_base[slot] + local] = i;
#else
    if (slot >= 0) {
        uint k = atomicAdd(cmd[5u * uint(slot) + 1u], 1u);
        stream[cmd[5u * uint(slot) + 4u] + k] = i;
    }
#endif
}
#endif
#endif

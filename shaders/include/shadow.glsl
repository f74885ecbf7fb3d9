// The sun's shadow at a lit point (reefcli/render/shadows.py): the shadow map at binding 8,
// drawn from the sun camera whose matrix is the frame block's u_shadow_view_proj, compared by
// the sampler (2 x 2 taps each) over a 3 x 3 grid of 1.5 texels: a soft edge of about four
// texels. The point is moved a texel and a half along its normal first, so a surface does
// not shadow itself. 1: fully in the sun; the shadow fades with depth (u_shadow.z), as the
// sun's share of the light under water does.
#ifndef REEF_SHADOW_GLSL
#define REEF_SHADOW_GLSL
#include "frame.glsl"

#ifndef COMPUTE_SHADER
layout(binding = 8) uniform sampler2DShadow u_shadow_map;

float sun_visibility(vec3 p, vec3 n) {
    if (u_shadow.x < 0.5) return 1.0;
    vec4 c = u_shadow_view_proj * vec4(p + n * (1.5 * u_shadow.y), 1.0);
    vec3 s = c.xyz / c.w * 0.5 + 0.5;
    if (any(lessThan(s, vec3(0.0))) || any(greaterThan(s, vec3(1.0)))) return 1.0;
    vec2 texel = 1.0 / vec2(textureSize(u_shadow_map, 0));
    float lit = 0.0;
    for (int i = -1; i <= 1; ++i) {
        for (int j = -1; j <= 1; ++j) {
            lit += texture(u_shadow_map, vec3(s.xy + vec2(i, j) * 1.5 * texel, s.z));
        }
    }
    lit /= 9.0;
    float strength = exp(-max(-p.z, 0.0) / u_shadow.z);
    return mix(1.0, lit, strength);
}
#endif
#endif

// Per-frame values shared by every reef program: one std140 uniform block at binding 0,
// filled once a frame by reefcli/render/look.py (frame_block). Include it instead of declaring
// the camera and water uniforms per program, so every pass sees the same camera and water.
#ifndef REEF_FRAME_GLSL
#define REEF_FRAME_GLSL
layout(std140, binding = 0) uniform FrameBlock {
    mat4 u_view_proj;     // world -> clip
    mat4 u_view;          // world -> eye
    vec4 u_cam_pos;       // xyz eye position (m); w = time (s)
    vec4 u_viewport;      // x, y = size in pixels; z = pixels per metre at 1 m (P[1][1] h / 2);
                          // w = tessellation quality: target pixels per tessellated edge
    vec4 u_planes[6];     // frustum planes (a, b, c, d), inside where dot(p, xyz) + d >= 0
    vec4 u_kd;            // rgb: diffuse attenuation of downwelling light Kd (1/m); w: unused
    vec4 u_beam;          // rgb: beam attenuation c = a + b along a line of sight (1/m)
    vec4 u_scatter;       // rgb: scattering coefficient b (1/m); w: veiling-light gain
    vec4 u_sun_dir;       // xyz: unit direction the refracted sunlight travels (z < 0)
    vec4 u_sun;           // rgb: irradiance just below the surface; w: sky (ambient) share
    vec4 u_origin;        // xy: where this draw's frame lies in the reef's (a tile's corner,
                          // metres); the patterns that read positions add it. zw: unused
    mat4 u_shadow_view_proj;  // world -> the sun's shadow map (reefcli/render/shadows.py)
    vec4 u_shadow;        // x: 1 with shadows this frame; y: world metres per shadow texel;
                          // z: depth at which a shadow has faded to 1/e (m); w: unused
    ivec4 u_flags;        // x fog, y caustics, z god rays, w marine snow (1 = on)
    ivec4 u_modes;        // x lod colours, y wireframe, z max tessellation factor, w: unused
};

float frame_time() { return u_cam_pos.w; }
#endif

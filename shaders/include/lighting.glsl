// Surface shading under water: sunlight (refracted, attenuated to the point's depth,
// modulated by caustics, shadowed: shadow.glsl) plus sky light from above, Lambert diffuse
// and a soft specular.
// reef_shade() is the one call a material shader needs: it returns the linear radiance that
// reaches the eye, water included, for the HDR target.
#ifndef REEF_LIGHTING_GLSL
#define REEF_LIGHTING_GLSL
#include "frame.glsl"
#include "water.glsl"
#include "caustics.glsl"
#include "shadow.glsl"

// Share of the downwelling light coming back up from below: the irradiance reflectance of a
// sandy reef floor seen from just above it (sand reflects 0.3-0.5, less what the water
// absorbs on the way and the darker rubble and rock between).
const float UPWELLING = 0.2;

// Outgoing radiance of a surface at p (before the water between it and the eye).
vec3 surface_radiance(vec3 albedo, vec3 n, vec3 p, float roughness) {
    vec3 e = downwelling(water_depth(p));
    vec3 l = -u_sun_dir.xyz;
    vec3 v = normalize(u_cam_pos.xyz - p);
    float ndl = max(dot(n, l), 0.0);
    // Hemispherical ambient light, the diffuse in-scattered light field under water: from
    // above the sky share of the downwelling light, from below the light the reef floor and
    // the water column send back up (irradiance reflectance UPWELLING of the downwelling
    // light). Both are E(d), attenuated per channel with depth like the sun, so a vertical or
    // overhanging surface (a sponge's flank, a sea fan) is lit by the same ambient the sand
    // beside it reflects instead of falling to black where the sun does not reach it.
    float sky = u_sun.w * (0.5 + 0.5 * n.z) + UPWELLING * (0.5 - 0.5 * n.z);
    vec3 h = normalize(l + v);
    float shininess = mix(64.0, 4.0, roughness);
    float spec = (1.0 - roughness) * 0.25 * pow(max(dot(n, h), 0.0), shininess) * ndl;
    float sun = (1.0 - u_sun.w) * caustics(p, 0.7) * sun_visibility(p, n);
    return e / 3.14159265 * (albedo * (sun * ndl + sky) + spec * sun);
}

vec3 reef_shade(vec3 albedo, vec3 n, vec3 p, float roughness) {
    return water_transmit(surface_radiance(albedo, n, p, roughness), p);
}

// LOD debug colours (--lod-colors): level 0 green ... yellow, red, magenta.
vec3 lod_color(float level) {
    vec3 ramp[5] = vec3[](vec3(0.1, 0.8, 0.2), vec3(0.9, 0.9, 0.1), vec3(1.0, 0.5, 0.1),
                          vec3(0.9, 0.1, 0.1), vec3(0.8, 0.1, 0.9));
    int i = clamp(int(floor(level)), 0, 3);
    return mix(ramp[i], ramp[i + 1], clamp(level - float(i), 0.0, 1.0));
}
#endif

// A mat lying on the bed (u_drape = 1: the substrate layer, turf and coralline crusts)
// follows the seabed's relief instead of standing level at its centre's depth: each vertex
// moves by the bed's height under it less the height under the centre, and the normal and
// tangent turn with the bed's slope (the inverse transpose of z' = z + bed(x, y)).
uniform float u_drape;
uniform sampler2D u_bed;    // the seabed's depth texture (reefcli/render/terrain.py)
uniform vec2 u_bed_size;    // metres across x and y
uniform vec2 u_bed_corner;  // where the texture's corner lies
uniform float u_bed_step;   // metres: the slope's finite difference (a depth-map cell)

float bed_z(vec2 xy) {
    return -textureLod(u_bed, (xy - u_bed_corner) / u_bed_size, 0.0).r;
}

void drape(inout vec3 pos, inout vec3 nrm, inout vec4 tan, vec2 centre) {
    vec2 dx = vec2(u_bed_step, 0.0), dy = vec2(0.0, u_bed_step);
    vec2 g = vec2(bed_z(pos.xy + dx) - bed_z(pos.xy - dx),
                  bed_z(pos.xy + dy) - bed_z(pos.xy - dy)) / (2.0 * u_bed_step);
    pos.z += bed_z(pos.xy) - bed_z(centre);
    nrm = vec3(nrm.xy - g * nrm.z, nrm.z);
    tan.z += dot(g, tan.xy);
}

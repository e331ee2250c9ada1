#version 460
// Phong shading (per fragment): the interpolated normal is renormalised and the
// lighting model is evaluated at every fragment.
#include "lighting.glsl"

layout(location = 0) in vec3 in_world_position;
layout(location = 1) in vec3 in_world_normal;

layout(location = 0) out vec4 out_color;

void main() {
    vec3 n = normalize(in_world_normal);
    // Two-sided lighting: a back face (seen through a hole in an open mesh) is lit as
    // the surface it is, facing the viewer.
    if (!gl_FrontFacing) {
        n = -n;
    }
    vec3 v = normalize(frame.camera_position - in_world_position);
    vec3 radiance = classic_lighting(materials[draw.material_index], in_world_position, n, v);
    out_color = vec4(radiance * frame.exposure, 1.0);
}

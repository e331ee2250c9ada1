#version 460
// Phong shading evaluates the model here, per fragment, with the interpolated normal
// renormalised; Gouraud and flat shading output the colour the vertex shader computed.
#include "lighting.glsl"

layout(location = 0) in vec3 in_world_position;
layout(location = 1) in vec3 in_world_normal;
layout(location = 2) in vec2 in_uv;
layout(location = 3) in vec4 in_world_tangent;
layout(location = 4) in vec3 in_vertex_color;
layout(location = 5) flat in vec3 in_face_color;

layout(location = 0) out vec4 out_color;

void main() {
    vec3 color;
    if (SHADING == SHADING_FLAT) {
        color = in_face_color;
    } else if (SHADING == SHADING_GOURAUD) {
        color = in_vertex_color;
    } else {
        // Two-sided lighting: a back face (seen through a hole in an open mesh) is lit
        // as the surface it is, facing the viewer.
        vec3 normal = gl_FrontFacing ? in_world_normal : -in_world_normal;
        Surface surface = make_surface(in_world_position, normal, in_world_tangent, in_uv);
        vec3 v = normalize(frame.camera_position - in_world_position);
        color = shade(materials[draw.material_index], surface, v);
    }
    out_color = vec4(color, 1.0);
}

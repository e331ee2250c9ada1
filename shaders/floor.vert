#version 460
// The floor of a benchmark: the least a mesh pipeline can do — transform the vertex
// and hand on its normal. `shadelab bench` draws every scene's frames again with it
// (and the same raster state) to show how far the lit frame is from what the driver
// can do.
#include "scene.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;

layout(location = 0) out vec3 out_normal;

void main() {
    Object object = objects[draw.object_index];
    gl_Position = frame.view_proj * (object.model * vec4(in_position, 1.0));
    out_normal = mat3(object.normal_matrix) * in_normal;
}

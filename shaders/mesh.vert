#version 460
// Transforms a vertex to clip space and hands the fragment shader what it needs to
// light the surface per fragment: world position and world normal. (The vertex buffer
// also holds texture coordinates at location 2; no shader reads them yet.)
#include "scene.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;

layout(location = 0) out vec3 out_world_position;
layout(location = 1) out vec3 out_world_normal;

void main() {
    Object object = objects[draw.object_index];
    vec4 world = object.model * vec4(in_position, 1.0);
    out_world_position = world.xyz;
    out_world_normal = mat3(object.normal_matrix) * in_normal;
    gl_Position = frame.view_proj * world;
}

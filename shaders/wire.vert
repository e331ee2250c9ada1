#version 460
// The wireframe pass: each triangle drawn again over the shaded picture, either as
// lines (the pipeline's polygon mode), or filled with barycentric coordinates so the
// fragment shader can keep only the fragments near an edge. For the latter the mesh is
// faceted: vertex 3k + i is corner i of triangle k.
#include "scene.glsl"

layout(constant_id = SPEC_BARYCENTRIC) const uint BARYCENTRIC = 0u;

layout(location = 0) in vec3 in_position;
layout(location = 0) noperspective out vec3 out_barycentric;

// The same position as mesh.vert computes, to the bit.
invariant gl_Position;

void main() {
    Object object = objects[draw.object_index];
    vec4 world = object.model * vec4(in_position, 1.0);
    gl_Position = frame.view_proj * world;
    out_barycentric = BARYCENTRIC != 0u ? vec3(equal(ivec3(gl_VertexIndex % 3), ivec3(0, 1, 2))) : vec3(0.0);
}

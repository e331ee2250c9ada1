#version 460
// The depth of a vertex seen from a light: a shadow map's only input. No fragment
// shader runs; the rasteriser writes depth alone.
#include "scene.glsl"

layout(location = 0) in vec3 in_position;

void main() {
    Object object = objects[draw.object_index];
    gl_Position = frame.lights[draw.shadow_light].shadow_matrix * (object.model * vec4(in_position, 1.0));
}

#version 460
// The depth of a vertex seen from a light: a shadow map's only input. No fragment
// shader runs; the rasteriser writes depth alone.
#include "scene.glsl"

layout(location = 0) in vec3 in_position;

void main() {
    Object object = objects[draw.object_index];
    // The light whose map is drawn: the one using the tile.
    uint index = 0u;
    for (uint j = 0u; j < frame.light_count; ++j) {
        if (frame.lights[j].shadow_tile == int(draw.shadow_tile)) {
            index = j;
        }
    }
    gl_Position = frame.lights[index].shadow_matrix * (object.model * vec4(in_position, 1.0));
}

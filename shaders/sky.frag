#version 460
// The background, drawn after the opaque meshes where none covered the pixel (the
// depth test against the far plane): the backdrop image stretched over the frame
// (BACKGROUND_BACKDROP), or the environment — a sky or an environment map — seen
// along each pixel's ray. A plain colour is the pass's clear value, with no pass.
#include "environment.glsl"

layout(location = 0) in vec2 in_ndc;
layout(location = 1) noperspective in vec3 in_ray;   // towards the far plane (sky.vert)
layout(location = 0) out vec4 out_color;

void main() {
    vec3 color;
    if (BACKGROUND == BACKGROUND_BACKDROP) {
        color = textureLod(backdrop, in_ndc * 0.5 + 0.5, 0.0).rgb;
    } else {
        color = environment(in_ray);
    }
    out_color = vec4(color * scene_exposure(), 1.0);
}

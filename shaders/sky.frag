#version 460
// The background of a scene with a sky: the environment seen along each pixel's ray.
#include "environment.glsl"

layout(location = 0) in vec2 in_ndc;
layout(location = 0) out vec4 out_color;

void main() {
    vec4 far_point = frame.inverse_view_proj * vec4(in_ndc, 1.0, 1.0);
    vec3 direction = far_point.xyz / far_point.w - frame.camera_position;
    out_color = vec4(environment(direction) * frame.exposure, 1.0);
}

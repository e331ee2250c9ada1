#version 460
// The floor's fragment: the interpolated normal as a colour, nothing else.
layout(location = 0) in vec3 in_normal;
layout(location = 0) out vec4 out_color;

void main() {
    out_color = vec4(0.5 + 0.5 * in_normal, 1.0);
}

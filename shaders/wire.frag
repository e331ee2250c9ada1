#version 460
// The wireframe's colour; for barycentric edges, only within a pixel of an edge.
layout(constant_id = SPEC_BARYCENTRIC) const uint BARYCENTRIC = 0u;

layout(location = 0) noperspective in vec3 in_barycentric;
layout(location = 0) out vec4 out_color;

const vec3 WIRE_COLOR = vec3(0.02, 0.02, 0.02);

void main() {
    if (BARYCENTRIC != 0u) {
        // Distance to the nearest edge, in pixels: each coordinate is 0 along one edge.
        vec3 pixels = in_barycentric / max(fwidth(in_barycentric), vec3(1e-6));
        if (min(pixels.x, min(pixels.y, pixels.z)) > 1.0) {
            discard;
        }
    }
    out_color = vec4(WIRE_COLOR, 1.0);
}

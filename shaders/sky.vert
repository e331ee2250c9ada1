#version 460
// One triangle that covers the whole viewport, for the background pass; no vertex
// buffer. It also hands on the view ray towards each corner's point on the far plane:
// that point is inverse_view_proj · (ndc, 1, 1) in homogeneous coordinates, linear
// across the screen, so the ray far.xyz − eye·far.w (the direction scaled by far.w,
// which is the same everywhere on the screen) interpolates exactly, and the fragment
// shader reads no matrix.
#include "scene.glsl"

layout(location = 0) out vec2 out_ndc;
layout(location = 1) noperspective out vec3 out_ray;

void main() {
    vec2 corner = vec2(float((gl_VertexIndex << 1) & 2), float(gl_VertexIndex & 2));
    out_ndc = corner * 2.0 - 1.0;
    vec4 far_point = frame.inverse_view_proj * vec4(out_ndc, 1.0, 1.0);
    out_ray = (far_point.xyz - frame.camera_position * far_point.w) * sign(far_point.w);
    gl_Position = vec4(out_ndc, 1.0, 1.0);
}

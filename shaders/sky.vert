#version 460
// One triangle that covers the whole viewport, for the sky pass; no vertex buffer.
layout(location = 0) out vec2 out_ndc;

void main() {
    vec2 corner = vec2(float((gl_VertexIndex << 1) & 2), float(gl_VertexIndex & 2));
    out_ndc = corner * 2.0 - 1.0;
    gl_Position = vec4(out_ndc, 1.0, 1.0);
}

#version 460
// Phong shading evaluates the model here, per fragment, with the interpolated normal
// renormalised; Gouraud and flat shading take the light the vertex shader computed.
// Either way the texture is applied here, per fragment. Only the inputs the variant
// reads are declared (and so interpolated): mesh_varyings.glsl.
#define FRAGMENT_STAGE
#include "lighting.glsl"

#include "mesh_varyings.glsl"

layout(location = 0) out vec4 out_color;

void main() {
    Material m = draw_material();
    vec2 uv = USES_UV ? v_uv : vec2(0.0);
    Shaded lit;
    if (SHADING == SHADING_FLAT) {
        lit = Shaded(v_face_base, SEPARATE_SPECULAR ? v_face_specular : vec3(0.0));
    } else if (SHADING == SHADING_GOURAUD) {
        lit = Shaded(v_vertex_base, SEPARATE_SPECULAR ? v_vertex_specular : vec3(0.0));
    } else {
        // Two-sided lighting: a back face (seen through a hole in an open mesh) is lit
        // as the surface it is, facing the viewer. Where back faces are culled there
        // is none, and no choice to pay for in every fragment.
        vec3 normal = BACK_FACES_CULLED || gl_FrontFacing ? v_world_normal : -v_world_normal;
        vec4 tangent = USES_TANGENT ? v_world_tangent : vec4(0.0);
        Surface surface = make_surface(v_world_position, normal, tangent, uv);
        if (NORMAL_MAP) {
            surface = bend_normal(surface, m.normal_scale);
        }
        vec3 v = normalize(v_to_eye);
        lit = shade(m, surface, v);
    }
    out_color = compose(m, lit, uv);
    // A cutout is drawn, opaque, where its alpha reaches the cutoff; an opaque material
    // ignores its alpha.
    if (ALPHA_MODE == ALPHA_MASK) {
        if (out_color.a < m.alpha_cutoff) {
            discard;
        }
        out_color.a = 1.0;
    } else if (ALPHA_MODE == ALPHA_OPAQUE) {
        out_color.a = 1.0;
    }
}

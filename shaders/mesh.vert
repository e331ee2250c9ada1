#version 460
// Transforms a vertex to clip space. Under Phong shading it hands the fragment shader
// the world-space position, normal, tangent and texture coordinates to light each
// fragment; under Gouraud and flat shading it lights the vertex itself and hands on
// the light: interpolated across the triangle (Gouraud), or the first vertex's for the
// whole triangle (flat; the mesh is faceted so that vertex carries the face normal).
// The ambient and diffuse light and the specular light travel apart, so an albedo
// texture can colour the one and not the other. Only the outputs the variant's
// fragment shader reads are declared and written: mesh_varyings.glsl.
#include "lighting.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_uv;
layout(location = 3) in vec4 in_tangent;

#include "mesh_varyings.glsl"

// The same position as the wireframe pass computes, to the bit, so its depth test can
// find the surface's own fragments.
invariant gl_Position;

void main() {
    Object object = objects[draw.object_index];
    vec4 world = object.model * vec4(in_position, 1.0);
    vec3 normal = mat3(object.normal_matrix) * in_normal;
    vec4 tangent = USES_TANGENT ? vec4(mat3(object.model) * in_tangent.xyz, in_tangent.w) : vec4(0.0);
    vec2 uv = USES_UV ? in_uv : vec2(0.0);
    gl_Position = frame.view_proj * world;

    if (USES_UV) {
        v_uv = uv;
    }
    if (SHADING == SHADING_PHONG) {
        v_world_position = world.xyz;
        v_to_eye = frame.camera_position - world.xyz;
        v_world_normal = normal;
        if (USES_TANGENT) {
            v_world_tangent = tangent;
        }
        return;
    }
    Surface surface = make_surface(world.xyz, normal, tangent, uv);
    vec3 v = normalize(frame.camera_position - world.xyz);
    Material m = draw_material();
    Shaded lit = shade(m, surface, v);
    // One colour, one varying, unless an albedo map keeps the specular light apart:
    // any other texture joins the sum.
    if (!SEPARATE_SPECULAR) {
        lit = Shaded(lit.base + lit.specular, vec3(0.0));
    }
    // As OpenGL clamps vertex colours for a fixed-point framebuffer (GL_FIXED_ONLY):
    // the one colour, or the primary and the secondary (specular) colour apart
    // (GL_SEPARATE_SPECULAR_COLOR).
    if (CLAMP_VERTEX_COLOR) {
        if (SEPARATE_SPECULAR) {
            lit = Shaded(clamp(lit.base, 0.0, 1.0), clamp(lit.specular, 0.0, 1.0));
        } else {
            lit = Shaded(clamp(lit.base + lit.specular, 0.0, 1.0), vec3(0.0));
        }
    }
    if (SHADING == SHADING_FLAT) {
        v_face_base = lit.base;
        if (SEPARATE_SPECULAR) {
            v_face_specular = lit.specular;
        }
    } else {
        v_vertex_base = lit.base;
        if (SEPARATE_SPECULAR) {
            v_vertex_specular = lit.specular;
        }
    }
}

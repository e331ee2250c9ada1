// The varyings between shaders/mesh.vert and shaders/mesh.frag, declared only where
// `VARYINGS` (bit `1 << location`, the VARYING_* of src/shader_interface.rs; build.rs
// compiles a pair of modules for each set a variant can need) holds them. On llvmpipe
// every input a fragment shader declares is set up for interpolation on every
// triangle whether the shader reads it or not, and a specialization constant cannot
// take a declaration away. One left out is an ordinary variable instead: the vertex
// shader's write to it is dead code, and the fragment shader reads zero.
#ifndef MESH_VARYINGS_GLSL
#define MESH_VARYINGS_GLSL

#ifndef VARYINGS
#error "build.rs defines VARYINGS for each compiled set of the mesh shaders' varyings"
#endif

#ifdef FRAGMENT_STAGE
#define VARYING in
#else
#define VARYING out
#endif

#if (VARYINGS & VARYING_WORLD_POSITION) != 0
layout(location = 0) VARYING vec3 v_world_position;
#else
vec3 v_world_position = vec3(0.0);
#endif
#if (VARYINGS & VARYING_WORLD_NORMAL) != 0
layout(location = 1) VARYING vec3 v_world_normal;
#else
vec3 v_world_normal = vec3(0.0);
#endif
#if (VARYINGS & VARYING_UV) != 0
layout(location = 2) VARYING vec2 v_uv;
#else
vec2 v_uv = vec2(0.0);
#endif
#if (VARYINGS & VARYING_WORLD_TANGENT) != 0
layout(location = 3) VARYING vec4 v_world_tangent;
#else
vec4 v_world_tangent = vec4(0.0);
#endif
#if (VARYINGS & VARYING_VERTEX_BASE) != 0
layout(location = 4) VARYING vec3 v_vertex_base;
#else
vec3 v_vertex_base = vec3(0.0);
#endif
#if (VARYINGS & VARYING_VERTEX_SPECULAR) != 0
layout(location = 5) VARYING vec3 v_vertex_specular;
#else
vec3 v_vertex_specular = vec3(0.0);
#endif
#if (VARYINGS & VARYING_FACE_BASE) != 0
layout(location = 6) flat VARYING vec3 v_face_base;
#else
vec3 v_face_base = vec3(0.0);
#endif
#if (VARYINGS & VARYING_FACE_SPECULAR) != 0
layout(location = 7) flat VARYING vec3 v_face_specular;
#else
vec3 v_face_specular = vec3(0.0);
#endif
#if (VARYINGS & VARYING_TO_EYE) != 0
layout(location = 8) VARYING vec3 v_to_eye;
#else
vec3 v_to_eye = vec3(0.0);
#endif

#undef VARYING

#endif

// Scene data shared by every mesh shader: the per-frame uniform block, the per-object
// and per-material storage buffers, and the push constants that index them.
// The Rust side of these layouts is src/render/gpu_types.rs; keep the two in step.
#ifndef SCENE_GLSL
#define SCENE_GLSL

#define MAX_LIGHTS 8
#define LIGHT_POINT 0u
#define LIGHT_DIRECTIONAL 1u

struct Light {
    vec3 position;     // world space; point lights
    uint kind;         // LIGHT_POINT or LIGHT_DIRECTIONAL
    vec3 direction;    // world space, the way the light travels; directional lights
    float _pad0;
    vec3 radiance;     // colour × intensity: Lj of the lighting equation
    float _pad1;
    vec3 attenuation;  // k0, k1, k2 of att = 1 / (k0 + k1·d + k2·d²)
    float _pad2;
};

layout(set = 0, binding = 0, std140) uniform FrameUniforms {
    mat4 view_proj;
    vec3 camera_position;
    float exposure;        // scales linear radiance before it is stored
    vec3 ambient_light;    // La
    uint light_count;
    Light lights[MAX_LIGHTS];
} frame;

struct Object {
    mat4 model;
    mat4 normal_matrix;    // inverse transpose of the model matrix's upper 3×3
};

layout(set = 0, binding = 1, std430) readonly buffer Objects {
    Object objects[];
};

struct Material {
    vec3 ambient;          // ka
    float shininess;       // p, the specular exponent
    vec3 diffuse;          // kd
    float _pad0;
    vec3 specular;         // ks
    float _pad1;
};

layout(set = 0, binding = 2, std430) readonly buffer Materials {
    Material materials[];
};

layout(push_constant) uniform DrawConstants {
    uint object_index;
    uint material_index;
} draw;

#endif

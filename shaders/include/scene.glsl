// Scene data shared by every shader: the per-frame uniform block, the per-object
// storage buffer, the environment, backdrop and shadow-map images (set 0, bound once a
// frame), a material's parameters and texture maps (set 1, bound per material), and
// the push constants that index them. The Rust side of these layouts is
// src/render/gpu_types.rs; the limits and bindings are src/shader_interface.rs.
#ifndef SCENE_GLSL
#define SCENE_GLSL

#include "material.glsl"

struct Light {
    vec3 position;          // world space; point and spot lights
    uint kind;              // LIGHT_*; what the shaders branch on is the pipeline's LIGHT_KINDS
    vec3 direction;         // unit, world space, the way the light travels
    float spot_cos_cutoff;  // cosine of the spot cone's half angle
    vec3 radiance;          // colour × intensity × exposure: Lj of the lighting equation, exposed
    float spot_exponent;    // falloff towards the spot cone's edge
    vec3 attenuation;       // k0, k1, k2 of att = 1 / (k0 + k1·d + k2·d²)
    int shadow_tile;        // tile of the shadow-map atlas, or −1 for no shadows
    mat4 shadow_matrix;     // world to the light's clip space
};

layout(set = 0, binding = BINDING_FRAME, std140) uniform FrameUniforms {
    mat4 view_proj;
    mat4 inverse_view_proj;
    vec3 camera_position;
    float exposure;            // scales linear radiance before it is stored (the lights' and
                               // the ambient term's come scaled already)
    vec3 camera_forward;       // unit view direction
    float near;
    vec3 background_color;     // the environment when BACKGROUND is BACKGROUND_COLOR
    float far;
    vec3 sky_zenith;           // the environment when BACKGROUND is BACKGROUND_SKY
    float environment_intensity;  // scale of the environment map (BACKGROUND_MAP)
    vec3 sky_horizon;
    float shadow_map_size;     // texels along each side of a shadow map (an atlas tile)
    vec3 sky_ground;
    uint shadow_atlas_columns; // tiles per row of the shadow-map atlas
    Light lights[MAX_LIGHTS];
} frame;

struct Object {
    mat4 model;
    mat4 normal_matrix;    // inverse transpose of the model matrix's upper 3×3
};

layout(set = 0, binding = BINDING_OBJECTS, std430) readonly buffer Objects {
    Object objects[];
};

layout(set = 0, binding = BINDING_ENVIRONMENT_MAP) uniform sampler2D environment_map;   // equirectangular
layout(set = 0, binding = BINDING_BACKDROP) uniform sampler2D backdrop;
// The shadow maps, a tile per shadow-casting light, read texel by texel: the
// comparisons and their filtering are done in shadow_filter (lighting.glsl).
layout(set = 0, binding = BINDING_SHADOW_ATLAS) uniform sampler2D shadow_atlas;

// The draw's material: its parameters, and its maps (a 1×1 white image where it has
// none, never sampled then).
layout(set = SET_MATERIAL, binding = BINDING_MATERIAL, std140) uniform MaterialBlock {
    Material material;
};
layout(set = SET_MATERIAL, binding = BINDING_DIFFUSE_MAP) uniform sampler2D diffuse_map;
layout(set = SET_MATERIAL, binding = BINDING_SPECULAR_MAP) uniform sampler2D specular_map;
layout(set = SET_MATERIAL, binding = BINDING_NORMAL_MAP) uniform sampler2D normal_map;
layout(set = SET_MATERIAL, binding = BINDING_EMISSIVE_MAP) uniform sampler2D emissive_map;
layout(set = SET_MATERIAL, binding = BINDING_OCCLUSION_MAP) uniform sampler2D occlusion_map;
layout(set = SET_MATERIAL, binding = BINDING_METALLIC_ROUGHNESS_MAP) uniform sampler2D metallic_roughness_map;

layout(push_constant) uniform DrawConstants {
    uint object_index;
    uint material_index;   // the scene's material (its set is bound as SET_MATERIAL)
    uint shadow_light;     // the light whose shadow map a shadow pass draws
} draw;

// The lights and the material as the shaders read them: fixed in the pipeline, or
// from the blocks above.
#include "fixed_values.glsl"

#endif

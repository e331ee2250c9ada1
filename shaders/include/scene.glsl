// Scene data shared by every shader: the per-frame uniform block, the per-object and
// per-material storage buffers, the textures and shadow maps, and the push constants
// that index them. The Rust side of these layouts is src/render/gpu_types.rs and the
// bindings are SET_BINDINGS in src/render/gpu_scene.rs; keep them in step.
#ifndef SCENE_GLSL
#define SCENE_GLSL

#include "material.glsl"

#define MAX_LIGHTS 8
#define MAX_TEXTURES 16
#define LIGHT_POINT 0u
#define LIGHT_DIRECTIONAL 1u
#define LIGHT_SPOT 2u

#define BACKGROUND_COLOR 0u
#define BACKGROUND_SKY 1u
#define BACKGROUND_MAP 2u

struct Light {
    vec3 position;          // world space; point and spot lights
    uint kind;              // LIGHT_POINT, LIGHT_DIRECTIONAL or LIGHT_SPOT
    vec3 direction;         // unit, world space, the way the light travels
    float spot_cos_cutoff;  // cosine of the spot cone's half angle
    vec3 radiance;          // colour × intensity: Lj of the lighting equation
    float spot_exponent;    // falloff towards the spot cone's edge
    vec3 attenuation;       // k0, k1, k2 of att = 1 / (k0 + k1·d + k2·d²)
    int shadow_tile;        // tile of the shadow-map atlas, or −1 for no shadows
    mat4 shadow_matrix;     // world to the light's clip space
};

layout(set = 0, binding = 0, std140) uniform FrameUniforms {
    mat4 view_proj;
    mat4 inverse_view_proj;
    vec3 camera_position;
    float exposure;            // scales linear radiance before it is stored
    vec3 camera_forward;       // unit view direction
    float near;
    vec3 ambient_light;        // La
    float far;
    vec3 background_color;     // the environment when background_kind is BACKGROUND_COLOR
    uint background_kind;
    vec3 sky_zenith;           // the environment when background_kind is BACKGROUND_SKY
    uint light_count;
    vec3 sky_horizon;
    uint clamp_vertex_color;   // 1: per-vertex colours are clamped to [0, 1] (8-bit target)
    vec3 sky_ground;
    float environment_intensity;  // scale of the environment map (BACKGROUND_MAP)
    uint has_backdrop;         // 1: the backdrop image is shown behind the objects
    float shadow_map_size;     // texels along each side of a shadow map (an atlas tile)
    uint shadow_atlas_columns; // tiles per row of the shadow-map atlas
    uint _pad0;
    Light lights[MAX_LIGHTS];
} frame;

struct Object {
    mat4 model;
    mat4 normal_matrix;    // inverse transpose of the model matrix's upper 3×3
};

layout(set = 0, binding = 1, std430) readonly buffer Objects {
    Object objects[];
};

layout(set = 0, binding = 2, std430) readonly buffer Materials {
    Material materials[];
};

layout(set = 0, binding = 3) uniform sampler2D textures[MAX_TEXTURES];
layout(set = 0, binding = 4) uniform sampler2D environment_map;   // equirectangular
layout(set = 0, binding = 5) uniform sampler2D backdrop;
// The shadow maps, a tile per shadow-casting light, read texel by texel: the
// comparisons and their filtering are done in shadow_compare (lighting.glsl).
layout(set = 0, binding = 6) uniform sampler2D shadow_atlas;

layout(push_constant) uniform DrawConstants {
    uint object_index;
    uint material_index;
    uint shadow_tile;      // the atlas tile a shadow pass draws into
} draw;

#endif

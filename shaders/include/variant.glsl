// What one pipeline computes, fixed when the pipeline is built: specialization
// constants, so each combination is one pipeline of the same shaders and the driver
// compiles away every branch it does not take. That matters most on a SIMD driver
// such as llvmpipe, which runs both sides of any branch whose condition is not a
// compile-time constant. The ids and enum values are in src/shader_interface.rs; the
// Rust side of the key is `MeshVariant` in src/render/variant.rs.
#ifndef VARIANT_GLSL
#define VARIANT_GLSL

layout(constant_id = SPEC_MODEL) const uint MODEL = MODEL_BLINN_PHONG;
layout(constant_id = SPEC_SHADING) const uint SHADING = SHADING_PHONG;
layout(constant_id = SPEC_COMPONENT) const uint COMPONENT = COMPONENT_ALL;
// The lights: how many, each one's kind (LIGHT_KIND_BITS bits each, light 0 lowest),
// and which cast shadows (bit j for light j).
layout(constant_id = SPEC_LIGHT_COUNT) const uint LIGHT_COUNT = 1u;
layout(constant_id = SPEC_LIGHT_KINDS) const uint LIGHT_KINDS = 0u;
layout(constant_id = SPEC_SHADOW_MASK) const uint SHADOW_MASK = 0u;
// Bit j: light j is attenuated by 1/(k0 + k1·d + k2·d²); where it is not (OpenGL's
// default k = (1, 0, 0)), no distance is taken and nothing divided.
layout(constant_id = SPEC_ATTENUATION_MASK) const uint ATTENUATION_MASK = 0u;
// The material's texture maps and how the diffuse map joins the lit colour.
layout(constant_id = SPEC_DIFFUSE_MAP) const bool DIFFUSE_MAP = false;
layout(constant_id = SPEC_SPECULAR_MAP) const bool SPECULAR_MAP = false;
layout(constant_id = SPEC_BLEND) const uint BLEND = TEXTURE_BLEND_MODULATE;
layout(constant_id = SPEC_NORMAL_MAP) const bool NORMAL_MAP = false;
layout(constant_id = SPEC_EMISSIVE) const bool EMISSIVE = false;
layout(constant_id = SPEC_EMISSIVE_MAP) const bool EMISSIVE_MAP = false;
layout(constant_id = SPEC_OCCLUSION_MAP) const bool OCCLUSION_MAP = false;
layout(constant_id = SPEC_METALLIC_ROUGHNESS_MAP) const bool METALLIC_ROUGHNESS_MAP = false;
// How the alpha is used: blended (with TRANSPARENT), ignored, or a cutout.
layout(constant_id = SPEC_ALPHA_MODE) const uint ALPHA_MODE = ALPHA_BLEND;
// Whether the material lets what is behind show through; an opaque one's alpha is 1.
layout(constant_id = SPEC_TRANSPARENT) const bool TRANSPARENT = false;
// What the environment is (BACKGROUND_COLOR, _SKY or _MAP; _BACKDROP in the sky pass).
layout(constant_id = SPEC_BACKGROUND) const uint BACKGROUND = BACKGROUND_COLOR;
layout(constant_id = SPEC_CLAMP_VERTEX_COLOR) const bool CLAMP_VERTEX_COLOR = false;
// Whether the pipeline culls back faces (a closed mesh, single-sided and opaque): every
// fragment is then of a front face.
layout(constant_id = SPEC_BACK_FACES_CULLED) const bool BACK_FACES_CULLED = false;
// Whether the lights (all of them) and the draw's material are fixed in the pipeline,
// their values constants of it (fixed_values.glsl), rather than read from their blocks.
layout(constant_id = SPEC_FIXED_LIGHTS) const bool FIXED_LIGHTS = false;
layout(constant_id = SPEC_FIXED_MATERIAL) const bool FIXED_MATERIAL = false;
// Whether the environment and the exposure are fixed too (fixed_values.glsl).
layout(constant_id = SPEC_FIXED_ENVIRONMENT) const bool FIXED_ENVIRONMENT = false;

// The kind of light j: a constant once the pipeline is built.
uint light_kind(uint j) {
    return (LIGHT_KINDS >> (LIGHT_KIND_BITS * j)) & ((1u << LIGHT_KIND_BITS) - 1u);
}

bool casts_shadows(uint j) {
    return ((SHADOW_MASK >> j) & 1u) != 0u;
}

bool attenuated(uint j) {
    return ((ATTENUATION_MASK >> j) & 1u) != 0u;
}

// Whether the model reads the tangent frame (the anisotropic ones), or a normal map
// bends the normal within it; whether the specular light travels apart from the
// ambient and diffuse light (only an albedo map colours the one and not the other);
// whether anything samples a material's texture maps or shows the coordinates. The
// host decides these three (`MeshVariant` in src/render/variant.rs), because the same
// decisions choose the varyings of the pair of modules it builds the pipeline from.
layout(constant_id = SPEC_USES_TANGENT) const bool USES_TANGENT = false;
layout(constant_id = SPEC_SEPARATE_SPECULAR) const bool SEPARATE_SPECULAR = false;
layout(constant_id = SPEC_USES_UV) const bool USES_UV = false;
// Whether the diffuse map scales the base colour before the model is evaluated.
const bool BASE_COLOR_MAP = DIFFUSE_MAP && BLEND == TEXTURE_BLEND_BASE_COLOR;
// Whether the model sees the environment instead of the lights.
const bool MODEL_SEES_ENVIRONMENT = MODEL == MODEL_MIRROR || MODEL == MODEL_GLASS;

#endif

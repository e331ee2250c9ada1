// The parameters of a surface, as a material's uniform block holds them (the same
// layout in std140 and std430). On its own so that
// brdf.glsl, and a shader that only evaluates reflection models (brdf_eval.comp), need
// nothing else of the scene. The Rust side is GpuMaterial in src/render/gpu_types.rs.
#ifndef MATERIAL_GLSL
#define MATERIAL_GLSL

// Every parameter of every model; each model reads the ones its page in docs/models/ lists.
struct Material {
    vec3 ambient_term;     // ka ⊙ La × exposure: the ambient term whole (GpuMaterial::new)
    float shininess;       // p
    vec3 diffuse;          // kd, ρ, or the base colour
    float sigma;           // Oren-Nayar's σ, radians
    vec3 specular;         // ks, ρs, or a mirror's reflectance
    float roughness;       // perceptual roughness; α = roughness²
    float metallic;
    float f0;              // dielectric reflectance at normal incidence
    float alpha_x;         // α along the tangent
    float alpha_y;         // α along the bitangent
    float ior;             // glass: index of refraction
    float opacity;         // αm
    float _pad0;
    float _pad1;
    vec3 emissive;         // radiance given off, added unlit (× exposure in compose)
    float normal_scale;    // scales the normal map's x and y
    float occlusion_strength;  // how much of the occlusion map applies
    float alpha_cutoff;    // ALPHA_MASK: the least alpha drawn
    float _pad2;
    float _pad3;
};

#endif

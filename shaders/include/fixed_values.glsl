// The values that every frame of a prepared scene shares, fixed in the pipeline: the
// lights (all of them, FIXED_LIGHTS), the draw's material (FIXED_MATERIAL, where
// one material alone draws with the pipeline) and the environment with the exposure
// (FIXED_ENVIRONMENT). They are specialization constants, one
// per 32-bit word of the uniform block they would otherwise be read from, in memory
// order (the words are `GpuLight` and `GpuMaterial` of src/render/gpu_types.rs, cast),
// so a fixed value is a constant the driver folds into the code. On llvmpipe every
// uniform scalar a fragment shader reads costs a load, a bounds check and a broadcast
// for each 4×4 block it shades. Without them the same fields come from the blocks:
// `scene_light` and `draw_material` are what the shaders call. The two flags are
// declared with the other pipeline choices in variant.glsl (brdf.glsl reads them too).
#ifndef FIXED_VALUES_GLSL
#define FIXED_VALUES_GLSL

#include "variant.glsl"

// A Material from its block's rows (16 bytes each, as uvec4): the fields at their
// std140 offsets (material.glsl).
Material material_from_rows(uvec4 r0, uvec4 r1, uvec4 r2, uvec4 r3, uvec4 r4, uvec4 r5,
                            uvec4 r6) {
    vec4 f0 = uintBitsToFloat(r0), f1 = uintBitsToFloat(r1), f2 = uintBitsToFloat(r2),
         f3 = uintBitsToFloat(r3), f4 = uintBitsToFloat(r4), f5 = uintBitsToFloat(r5),
         f6 = uintBitsToFloat(r6);
    return Material(f0.xyz, f0.w,           // ambient_term, shininess
                    f1.xyz, f1.w,           // diffuse, sigma
                    f2.xyz, f2.w,           // specular, roughness
                    f3.x, f3.y, f3.z, f3.w, // metallic, f0, alpha_x, alpha_y
                    f4.x, f4.y, f4.z, f4.w, // ior, opacity, _pad0, _pad1
                    f5.xyz, f5.w,           // emissive, normal_scale
                    f6.x, f6.y, f6.z, f6.w); // occlusion_strength, alpha_cutoff, _pad2, _pad3
}

// A Light from its block's rows: the fields at their std140 offsets (scene.glsl).
Light light_from_rows(uvec4 r0, uvec4 r1, uvec4 r2, uvec4 r3, uvec4 r4, uvec4 r5, uvec4 r6,
                      uvec4 r7) {
    return Light(uintBitsToFloat(r0.xyz), r0.w,                // position, kind
                 uintBitsToFloat(r1.xyz), uintBitsToFloat(r1.w), // direction, spot_cos_cutoff
                 uintBitsToFloat(r2.xyz), uintBitsToFloat(r2.w), // radiance, spot_exponent
                 uintBitsToFloat(r3.xyz), int(r3.w),            // attenuation, shadow_tile
                 mat4(uintBitsToFloat(r4), uintBitsToFloat(r5), // shadow_matrix, by column
                      uintBitsToFloat(r6), uintBitsToFloat(r7)));
}

// The fields of the frame's block that no frame of a prepared scene changes: what the
// background and mirrors see, and the exposure that scales what is stored.
struct Environment {
    float exposure;
    vec3 background_color;       // BACKGROUND_COLOR
    vec3 sky_zenith;             // BACKGROUND_SKY
    vec3 sky_horizon;
    vec3 sky_ground;
    float environment_intensity; // BACKGROUND_MAP
};

// An Environment from its words, in the order FrameUniforms::environment_words
// (src/render/gpu_types.rs) gives them.
Environment environment_from_words(uint w[ENVIRONMENT_WORDS]) {
    return Environment(uintBitsToFloat(w[0]),
                       uintBitsToFloat(uvec3(w[1], w[2], w[3])),
                       uintBitsToFloat(uvec3(w[4], w[5], w[6])),
                       uintBitsToFloat(uvec3(w[7], w[8], w[9])),
                       uintBitsToFloat(uvec3(w[10], w[11], w[12])),
                       uintBitsToFloat(w[13]));
}

// The constants, and fixed_material() and fixed_light(j) (j a literal at every call in
// the mesh shaders, so all of it folds to constants), which hand the words to the two
// functions above, and fixed_environment(): written by build.rs from
// src/shader_interface.rs.
#include "fixed_words.glsl"

// Light j of the scene, fixed or from the frame's block.
Light scene_light(uint j) {
    if (FIXED_LIGHTS) {
        return fixed_light(j);
    }
    return frame.lights[j];
}

// The environment and exposure, fixed or from the frame's block.
Environment scene_environment() {
    if (FIXED_ENVIRONMENT) {
        return fixed_environment();
    }
    return Environment(frame.exposure, frame.background_color, frame.sky_zenith,
                       frame.sky_horizon, frame.sky_ground, frame.environment_intensity);
}

// What linear radiance is scaled by before it is stored.
float scene_exposure() {
    return scene_environment().exposure;
}

// The draw's material, fixed or from its block.
Material draw_material() {
    if (FIXED_MATERIAL) {
        return fixed_material();
    }
    return material;
}

#endif

// Evaluates one reflection model, the MODEL specialization constant, for every
// material of a set and every pair of directions of a list: the same brdf_lobes the
// renderer lights its fragments with, so what `shadelab brdf` measures is what the
// renderer draws. The host integrates and compares the values (src/brdf_analysis/).
//
// The directions are in the surface's own frame: normal +z, tangent +x, bitangent +y.
#version 460

#include "brdf.glsl"
#include "variant.glsl"

layout(local_size_x = 64) in;

// s: the unit direction towards the light (ωi); v: towards the viewer (ωo).
struct DirectionPair {
    vec4 s;
    vec4 v;
};

layout(set = 0, binding = 0, std430) readonly buffer Materials {
    Material materials[];
};

layout(set = 0, binding = 1, std430) readonly buffer Pairs {
    DirectionPair pairs[];
};

// For material m and pair k: values[2·(m·pair_count + k)] is the diffuse lobe and the
// next one the specular lobe, each with the cosine of incidence applied.
layout(set = 0, binding = 2, std430) writeonly buffer Values {
    vec4 values[];
};

// A dispatch covers the materials first_material, first_material + 1, … (one model),
// and the pairs from first_pair on (a long list takes several dispatches).
layout(push_constant) uniform Counts {
    uint pair_count;
    uint first_material;
    uint first_pair;
} counts;

void main() {
    uint k = counts.first_pair + gl_GlobalInvocationID.x;
    uint m = counts.first_material + gl_GlobalInvocationID.y;
    if (k >= counts.pair_count) {
        return;
    }
    DirectionPair pair = pairs[k];
    Lobes lobes = brdf_lobes(MODEL, materials[m], vec3(0.0, 0.0, 1.0), vec3(1.0, 0.0, 0.0),
                             vec3(0.0, 1.0, 0.0), pair.s.xyz, pair.v.xyz);
    uint out_index = 2u * (m * counts.pair_count + k);
    values[out_index] = vec4(lobes.diffuse, 0.0);
    values[out_index + 1u] = vec4(lobes.specular, 0.0);
}

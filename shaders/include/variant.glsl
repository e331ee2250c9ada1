// What one pipeline computes, fixed when the pipeline is built: specialization
// constants, so each combination is one pipeline of the same shaders and the driver
// compiles away the branches it does not take. Values: src/scene/material.rs (MODEL,
// SHADING) and src/scene/mod.rs (COMPONENT).
#ifndef VARIANT_GLSL
#define VARIANT_GLSL

#define SHADING_FLAT 0u
#define SHADING_GOURAUD 1u
#define SHADING_PHONG 2u

#define COMPONENT_ALL 0u
#define COMPONENT_AMBIENT 1u
#define COMPONENT_DIFFUSE 2u
#define COMPONENT_SPECULAR 3u
#define COMPONENT_NORMAL 4u
#define COMPONENT_DEPTH 5u
#define COMPONENT_UV 6u

layout(constant_id = 0) const uint MODEL = 2u;             // MODEL_* of brdf.glsl
layout(constant_id = 1) const uint SHADING = SHADING_PHONG;
layout(constant_id = 2) const uint COMPONENT = COMPONENT_ALL;

#endif

// The shader-interface probe of src/render/interface_tests.rs: one invocation copies every
// field of the renderer's shader-visible data, as scene.glsl declares it, word by word
// into a storage buffer, so the test can check that each field reads what the Rust side
// (src/render/gpu_types.rs) put there. A field moved on one side only then reads another
// field's value and the test names it.
//
// What it copies, in GLSL declaration order, floats as their bits, matrices column by
// column (m[c][r]):
//   every field of `frame` (FrameUniforms), every field of each of its MAX_LIGHTS lights;
//   every field of objects[i], i < PROBE_OBJECTS;
//   every field of the draw's `material` (its uniform block in set SET_MATERIAL);
//   every field of the push constants `draw` (DrawConstants).
// words[0] is the number of words that follow, so a field added on one side only
// shows as a count the test does not expect.
#version 460

#include "scene.glsl"

// Kept in step with src/render/interface_tests.rs.
#define PROBE_BINDING 15
#define PROBE_OBJECTS 3

layout(local_size_x = 1) in;

layout(set = 0, binding = PROBE_BINDING, std430) writeonly buffer Probe {
    uint words[];
} probe;

uint written = 0;

void put(uint w) {
    written += 1;
    probe.words[written] = w;
}

void put(int w) { put(uint(w)); }

void put(float f) { put(floatBitsToUint(f)); }

void put(vec3 v) {
    put(v.x);
    put(v.y);
    put(v.z);
}

void put(mat4 m) {
    for (int c = 0; c < 4; ++c) {
        for (int r = 0; r < 4; ++r) {
            put(m[c][r]);
        }
    }
}

void main() {
    put(frame.view_proj);
    put(frame.inverse_view_proj);
    put(frame.camera_position);
    put(frame.exposure);
    put(frame.camera_forward);
    put(frame.near);
    put(frame.background_color);
    put(frame.far);
    put(frame.sky_zenith);
    put(frame.environment_intensity);
    put(frame.sky_horizon);
    put(frame.shadow_map_size);
    put(frame.sky_ground);
    put(frame.shadow_atlas_columns);
    for (int i = 0; i < MAX_LIGHTS; ++i) {
        put(frame.lights[i].position);
        put(frame.lights[i].kind);
        put(frame.lights[i].direction);
        put(frame.lights[i].spot_cos_cutoff);
        put(frame.lights[i].radiance);
        put(frame.lights[i].spot_exponent);
        put(frame.lights[i].attenuation);
        put(frame.lights[i].shadow_tile);
        put(frame.lights[i].shadow_matrix);
    }

    for (int i = 0; i < PROBE_OBJECTS; ++i) {
        put(objects[i].model);
        put(objects[i].normal_matrix);
    }

    put(material.ambient_term);
    put(material.shininess);
    put(material.diffuse);
    put(material.sigma);
    put(material.specular);
    put(material.roughness);
    put(material.metallic);
    put(material.f0);
    put(material.alpha_x);
    put(material.alpha_y);
    put(material.ior);
    put(material.opacity);
    put(material._pad0);
    put(material._pad1);
    put(material.emissive);
    put(material.normal_scale);
    put(material.occlusion_strength);
    put(material.alpha_cutoff);
    put(material._pad2);
    put(material._pad3);


    put(draw.object_index);
    put(draw.material_index);
    put(draw.shadow_light);

    probe.words[0] = written;
}

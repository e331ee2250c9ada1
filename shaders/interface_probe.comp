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
//   every field of the push constants `draw` (DrawConstants);
//   every field of each of the MAX_LIGHTS fixed lights, of the fixed material and of
//   the fixed environment (fixed_values.glsl), which the test specializes with the
//   same blocks' words.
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

void put(Light light) {
    put(light.position);
    put(light.kind);
    put(light.direction);
    put(light.spot_cos_cutoff);
    put(light.radiance);
    put(light.spot_exponent);
    put(light.attenuation);
    put(light.shadow_tile);
    put(light.shadow_matrix);
}

void put(Material m) {
    put(m.ambient_term);
    put(m.shininess);
    put(m.diffuse);
    put(m.sigma);
    put(m.specular);
    put(m.roughness);
    put(m.metallic);
    put(m.f0);
    put(m.alpha_x);
    put(m.alpha_y);
    put(m.ior);
    put(m.opacity);
    put(m._pad0);
    put(m._pad1);
    put(m.emissive);
    put(m.normal_scale);
    put(m.occlusion_strength);
    put(m.alpha_cutoff);
    put(m._pad2);
    put(m._pad3);
}

void put(Environment e) {
    put(e.exposure);
    put(e.background_color);
    put(e.sky_zenith);
    put(e.sky_horizon);
    put(e.sky_ground);
    put(e.environment_intensity);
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
        put(frame.lights[i]);
    }

    for (int i = 0; i < PROBE_OBJECTS; ++i) {
        put(objects[i].model);
        put(objects[i].normal_matrix);
    }

    put(material);

    put(draw.object_index);
    put(draw.material_index);
    put(draw.shadow_light);

    // The same lights, material and environment as a pipeline that fixes them sees
    // them: the test specializes the probe with the blocks' words.
    for (uint i = 0u; i < MAX_LIGHTS; ++i) {
        put(fixed_light(i));
    }
    put(fixed_material());
    put(fixed_environment());

    probe.words[0] = written;
}

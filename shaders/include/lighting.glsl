// The classic local lighting equation of the lecture and of OpenGL's fixed function:
//   L = ka·La + Σj att_j · Lj ⊙ (kd·max(n·s,0) + ks·spec)
// with att = 1 / (k0 + k1·d + k2·d²) for point lights and att = 1 for directional ones.
#ifndef LIGHTING_GLSL
#define LIGHTING_GLSL

#include "scene.glsl"
#include "brdf.glsl"

// Direction towards light `light` from `p`, and its attenuation.
void light_incidence(Light light, vec3 p, out vec3 s, out float att) {
    if (light.kind == LIGHT_DIRECTIONAL) {
        s = -normalize(light.direction);
        att = 1.0;
    } else {
        vec3 to_light = light.position - p;
        float d = length(to_light);
        s = to_light / d;
        att = 1.0 / (light.attenuation.x + light.attenuation.y * d + light.attenuation.z * d * d);
    }
}

// Radiance leaving `p` towards the viewer under every light of the frame.
vec3 classic_lighting(Material m, vec3 p, vec3 n, vec3 v) {
    vec3 radiance = m.ambient * frame.ambient_light;
    for (uint j = 0u; j < frame.light_count; ++j) {
        vec3 s;
        float att;
        light_incidence(frame.lights[j], p, s, att);
        vec3 reflected = lambert_classic(m.diffuse, n, s)
                       + blinn_phong_specular(m.specular, m.shininess, n, s, v);
        radiance += att * frame.lights[j].radiance * reflected;
    }
    return radiance;
}

#endif

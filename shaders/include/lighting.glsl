// The lecture's discrete lighting sum, for whichever model the pipeline was built for:
//   L = ka·La + Σj attj·spotj·Lj ⊙ (diffuse lobe + specular lobe)
// with att = 1 / (k0 + k1·d + k2·d²) for point and spot lights (1 for directional
// ones) and spot = (cos γ)^exponent inside a spot light's cone, 0 outside. The lobes
// come from brdf.glsl. A mirror reflects the environment instead of the lights.
#ifndef LIGHTING_GLSL
#define LIGHTING_GLSL

#include "scene.glsl"
#include "variant.glsl"
#include "brdf.glsl"
#include "environment.glsl"

// A point being lit: position, unit normal, unit tangent and bitangent, texture coordinates.
struct Surface {
    vec3 position;
    vec3 normal;
    vec3 tangent;
    vec3 bitangent;
    vec2 uv;
};

// A surface from interpolated or per-vertex attributes: the normal renormalised, the
// tangent made orthogonal to it, the bitangent w·(n × t).
Surface make_surface(vec3 position, vec3 normal, vec4 tangent, vec2 uv) {
    vec3 n = normalize(normal);
    vec3 t = tangent.xyz - n * dot(n, tangent.xyz);
    float t_length = length(t);
    // A tangent parallel to the normal gives no direction: take any orthogonal one.
    t = t_length > 1e-6 ? t / t_length
                        : normalize(abs(n.x) < 0.9 ? cross(n, vec3(1, 0, 0)) : cross(n, vec3(0, 1, 0)));
    vec3 b = (tangent.w < 0.0 ? -1.0 : 1.0) * cross(n, t);
    return Surface(position, n, t, b, uv);
}

// Direction towards `light` from `p`, and the light's attenuation times its spot factor.
void light_incidence(Light light, vec3 p, out vec3 s, out float weight) {
    if (light.kind == LIGHT_DIRECTIONAL) {
        s = -light.direction;
        weight = 1.0;
        return;
    }
    vec3 to_light = light.position - p;
    float d = length(to_light);
    s = to_light / d;
    vec3 k = light.attenuation;
    weight = 1.0 / (k.x + k.y * d + k.z * d * d);
    if (light.kind == LIGHT_SPOT) {
        float cos_gamma = dot(-s, light.direction);
        weight *= cos_gamma >= light.spot_cos_cutoff ? power(max(cos_gamma, 0.0), light.spot_exponent) : 0.0;
    }
}

// The reflection of the pipeline's model for one light.
Lobes model_lobes(Material m, Surface surface, vec3 s, vec3 v) {
    vec3 n = surface.normal;
    switch (MODEL) {
        case MODEL_LAMBERT: return lambert(m, n, s);
        case MODEL_PHONG: return phong(m, n, s, v);
        case MODEL_BLINN_PHONG: return blinn_phong(m, n, s, v);
        case MODEL_PHONG_NORMALIZED: return phong_normalized(m, n, s, v);
        case MODEL_BLINN_PHONG_NORMALIZED: return blinn_phong_normalized(m, n, s, v);
        case MODEL_OREN_NAYAR: return oren_nayar(m, n, s, v);
        case MODEL_COOK_TORRANCE: return cook_torrance_ggx(m, n, s, v);
        case MODEL_COOK_TORRANCE_BECKMANN: return cook_torrance_beckmann(m, n, s, v);
        case MODEL_ANISO_GGX: return aniso_ggx(m, n, surface.tangent, surface.bitangent, s, v);
        case MODEL_WARD: return ward(m, n, surface.tangent, surface.bitangent, s, v);
        default: return Lobes(vec3(0.0), vec3(0.0));
    }
}

// What the pipeline's COMPONENT shows at `surface` seen along `v` (unit, towards the
// eye): linear radiance scaled by the exposure, or a debug view of the inputs.
vec3 shade(Material m, Surface surface, vec3 v) {
    switch (COMPONENT) {
        case COMPONENT_NORMAL: return 0.5 + 0.5 * surface.normal;
        case COMPONENT_UV: return vec3(surface.uv, 0.0);
        case COMPONENT_DEPTH: {
            float depth = dot(surface.position - frame.camera_position, frame.camera_forward);
            return vec3(clamp(1.0 - (depth - frame.near) / (frame.far - frame.near), 0.0, 1.0));
        }
        default: break;
    }
    vec3 ambient = m.ambient * frame.ambient_light;
    Lobes total = Lobes(vec3(0.0), vec3(0.0));
    if (MODEL == MODEL_MIRROR) {
        vec3 reflected = reflect(-v, surface.normal);
        total.specular = m.specular * environment(reflected);
    } else {
        for (uint j = 0u; j < frame.light_count; ++j) {
            vec3 s;
            float weight;
            light_incidence(frame.lights[j], surface.position, s, weight);
            Lobes lobes = model_lobes(m, surface, s, v);
            vec3 incident = weight * frame.lights[j].radiance;
            total.diffuse += incident * lobes.diffuse;
            total.specular += incident * lobes.specular;
        }
    }
    vec3 radiance;
    switch (COMPONENT) {
        case COMPONENT_AMBIENT: radiance = ambient; break;
        case COMPONENT_DIFFUSE: radiance = total.diffuse; break;
        case COMPONENT_SPECULAR: radiance = total.specular; break;
        default: radiance = ambient + total.diffuse + total.specular; break;
    }
    return radiance * frame.exposure;
}

#endif

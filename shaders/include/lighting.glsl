// The lecture's discrete lighting sum, for whichever model the pipeline was built for:
//   L = ka·La + Σj attj·spotj·shadowj·Lj ⊙ (diffuse lobe + specular lobe)
// with att = 1 / (k0 + k1·d + k2·d²) for point and spot lights (1 for directional
// ones), spot = (cos γ)^exponent inside a spot light's cone and 0 outside, and shadow
// the lit fraction from the light's shadow map (1 without one). The lobes come from
// brdf.glsl. A mirror and glass see the environment instead of the lights. Then the
// texture: the lecture's Cf = F2(Cm, Ct).
//
// Every choice a pipeline fixes — the lights' number, kinds and shadows, the texture
// maps, the blend mode, the component, the model — is a specialization constant
// (variant.glsl), so a variant's compiled shader holds only the code it runs.
//
// A shader that includes this in its fragment stage defines FRAGMENT_STAGE first:
// textures are then sampled with the level of detail the derivatives give, and at
// level 0 in the vertex stage, which has none.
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

// The lighting at a point before texturing: the ambient and diffuse light (what an
// albedo texture colours), and the specular light.
struct Shaded {
    vec3 base;
    vec3 specular;
};

// A surface from interpolated or per-vertex attributes: the normal renormalised, the
// tangent made orthogonal to it, the bitangent w·(n × t). The tangent frame only for
// the models that read it.
// `t` made orthogonal to the unit normal `n` and unit; a tangent parallel to the
// normal gives no direction: any orthogonal one then.
vec3 orthogonal_tangent(vec3 n, vec3 t) {
    t -= n * dot(n, t);
    float t_length = length(t);
    return t_length > 1e-6 ? t / t_length
                           : normalize(abs(n.x) < 0.9 ? cross(n, vec3(1, 0, 0)) : cross(n, vec3(0, 1, 0)));
}

Surface make_surface(vec3 position, vec3 normal, vec4 tangent, vec2 uv) {
    vec3 n = normalize(normal);
    if (!USES_TANGENT) {
        return Surface(position, n, vec3(0.0), vec3(0.0), uv);
    }
    vec3 t = orthogonal_tangent(n, tangent.xyz);
    vec3 b = (tangent.w < 0.0 ? -1.0 : 1.0) * cross(n, t);
    return Surface(position, n, t, b, uv);
}

// `map` at `uv`.
vec4 sample_map(sampler2D map, vec2 uv) {
#ifdef FRAGMENT_STAGE
    return texture(map, uv);
#else
    return textureLod(map, uv, 0.0);
#endif
}

// The surface with its normal bent by the material's tangent-space normal map:
// c = 2·texel − 1 with its x and y scaled by normal_scale, n' = normalize(cx·t − cy·b +
// cz·n). Red is along the tangent (increasing u); green is up the image, as glTF's and
// OpenGL's maps have it, which is against the bitangent (increasing v, down the image
// in Vulkan's convention). The tangent is made orthogonal to n' again and the
// bitangent n' × t' with the frame's handedness, for the models that read them. A
// texel that gives no direction leaves the normal as it was.
Surface bend_normal(Surface s, float scale) {
    vec3 c = sample_map(normal_map, s.uv).xyz * 2.0 - 1.0;
    c.xy *= scale;
    vec3 bent = c.x * s.tangent - c.y * s.bitangent + c.z * s.normal;
    float bent_length = length(bent);
    if (bent_length < 1e-6) {
        return s;
    }
    vec3 n = bent / bent_length;
    float handedness = dot(cross(s.normal, s.tangent), s.bitangent) < 0.0 ? -1.0 : 1.0;
    vec3 t = orthogonal_tangent(n, s.tangent);
    return Surface(s.position, n, t, handedness * cross(n, t), s.uv);
}

// Percentage-closer filtering of the map in atlas tile `tile` around `uv`: 3×3 taps
// one texel apart, each a depth comparison filtered bilinearly as a LINEAR comparison
// sampler does (the four texels around the tap each compared, lit where `reference`
// <= the stored depth, and blended by the tap's position between their centres),
// averaged; texels clamped at the tile's edges. The nine taps cover the 4×4 texels
// around `uv` alone, and every tap shares the fraction t of the texel grid, so the
// tap one texel over weights its four texels (1 − t, t) one texel over: summed over
// the taps, the four columns weigh 1 − t.x, 1, 1 and t.x, and the rows likewise. So
// each of the 16 texels is fetched and compared once, where each tap on its own
// fetched four (36), with the same weights. Done by hand with texelFetch rather than
// with a comparison sampler: the same code in the vertex and fragment stages and
// exact weights, as the CPU reference's.
float shadow_filter(int tile, vec2 uv, float reference) {
    int size = int(frame.shadow_map_size);
    int columns = int(frame.shadow_atlas_columns);
    ivec2 origin = ivec2(tile % columns, tile / columns) * size;
    vec2 at = uv * frame.shadow_map_size - 0.5;
    vec2 corner = floor(at);
    vec2 t = at - corner;
    ivec2 first = ivec2(corner) - 1;
    float lit = 0.0;
    for (int j = 0; j < 4; ++j) {
        float row = 0.0;
        for (int i = 0; i < 4; ++i) {
            ivec2 texel = clamp(first + ivec2(i, j), ivec2(0), ivec2(size - 1));
            float across = i == 0 ? 1.0 - t.x : (i == 3 ? t.x : 1.0);
            row += reference <= texelFetch(shadow_atlas, origin + texel, 0).r ? across : 0.0;
        }
        lit += (j == 0 ? 1.0 - t.y : (j == 3 ? t.y : 1.0)) * row;
    }
    return lit / 9.0;
}

// The fraction of `light` that reaches `p` (normal `n`, light direction `s`) past
// the shadow casters, from its shadow map, filtered by `shadow_filter`. The point is
// moved off the surface towards the light by 1.5 shadow-map texels (a normal offset),
// and compared 1e-4 of the depth range nearer, so a surface does not shadow itself.
// Seen from the light, outside the map is lit. `lit_fraction` in src/reference/mod.rs
// is the same.
float shadow_factor(Light light, vec3 p, vec3 n, vec3 s) {
    mat4 m = light.shadow_matrix;
    vec4 clip = m * vec4(p, 1.0);
    // World size of a texel at this point: the map spans 2·w/|row 0| across.
    float texel = 2.0 * clip.w / (length(vec3(m[0][0], m[1][0], m[2][0])) * frame.shadow_map_size);
    vec3 lifted = p + (dot(n, s) >= 0.0 ? n : -n) * (1.5 * texel);
    clip = m * vec4(lifted, 1.0);
    vec3 ndc = clip.xyz / clip.w;
    vec2 uv = ndc.xy * 0.5 + 0.5;
    if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0))) || ndc.z < 0.0 || ndc.z > 1.0) {
        return 1.0;
    }
    return shadow_filter(light.shadow_tile, uv, ndc.z - 1e-4);
}

// Direction towards `light` (of kind `kind`, `attenuated` or not) from `p`, and the
// light's attenuation times its spot factor. The distance is d = d²·(1/√d²): one
// reciprocal square root, and no division but the attenuation's.
void light_incidence(Light light, uint kind, bool attenuated, vec3 p, out vec3 s, out float weight) {
    if (kind == LIGHT_DIRECTIONAL) {
        s = -light.direction;
        weight = 1.0;
        return;
    }
    vec3 to_light = light.position - p;
    float d2 = dot(to_light, to_light);
    float inverse_d = inversesqrt(d2);
    s = to_light * inverse_d;
    weight = 1.0;
    if (attenuated) {
        vec3 k = light.attenuation;
        float d = d2 * inverse_d;
        weight = 1.0 / (k.x + k.y * d + k.z * d2);
    }
    if (kind == LIGHT_SPOT) {
        float cos_gamma = dot(-s, light.direction);
        weight *= cos_gamma >= light.spot_cos_cutoff ? power(max(cos_gamma, 0.0), light.spot_exponent) : 0.0;
    }
}

// The reflection of the pipeline's model for one light.
Lobes model_lobes(Material m, Surface surface, vec3 s, vec3 v) {
    return brdf_lobes(MODEL, m, surface.normal, surface.tangent, surface.bitangent, s, v);
}

// Adds light j's reflection at `surface` to `total`. Called with a literal j for each
// light slot below LIGHT_COUNT, so the light's kind and shadows are constants and the
// uniform is read at a fixed offset: no loop, no branch on what the light is.
void add_light(inout Lobes total, uint j, Material m, Surface surface, vec3 v) {
    Light light = scene_light(j);
    vec3 s;
    float weight;
    light_incidence(light, light_kind(j), attenuated(j), surface.position, s, weight);
    Lobes lobes = model_lobes(m, surface, s, v);
    // A light behind the surface adds nothing, even where an attenuation's weight is
    // not finite (at d = 0 with k0 = 0); an unattenuated light's weight always is.
    if (attenuated(j) && lobes.diffuse == vec3(0.0) && lobes.specular == vec3(0.0)) {
        return;
    }
    if (casts_shadows(j)) {
        weight *= shadow_factor(light, surface.position, surface.normal, s);
    }
    vec3 incident = weight * light.radiance;
    total.diffuse += incident * lobes.diffuse;
    total.specular += incident * lobes.specular;
}

#define ADD_LIGHT(j) if (j < LIGHT_COUNT) { add_light(total, j, m, surface, v); }

// The light slots this module has: build.rs compiles the mesh shaders with a few bounds
// (LIGHT_SLOT_BOUNDS in src/shader_interface.rs) and a pipeline takes the one with the
// fewest slots that hold its lights. Every slot folds away past LIGHT_COUNT, but the
// driver inlines the model into each slot first, and that costs compile time.
#ifndef LIGHT_SLOTS
#error "build.rs defines LIGHT_SLOTS for each compiled pair of the mesh shaders"
#endif

// What the pipeline's COMPONENT shows at `surface` seen along `v` (unit, towards the
// eye), before texturing: linear radiance scaled by the exposure, or a debug view of
// the inputs (in `base`). The lights' radiance and the ambient term come scaled by
// the exposure from the host (src/render/gpu_types.rs).
Shaded shade(Material m, Surface surface, vec3 v) {
    switch (COMPONENT) {
        case COMPONENT_NORMAL: return Shaded(0.5 + 0.5 * surface.normal, vec3(0.0));
        case COMPONENT_UV: return Shaded(vec3(surface.uv, 0.0), vec3(0.0));
        case COMPONENT_DEPTH: {
            float depth = dot(surface.position - frame.camera_position, frame.camera_forward);
            return Shaded(vec3(clamp(1.0 - (depth - frame.near) / (frame.far - frame.near), 0.0, 1.0)), vec3(0.0));
        }
        default: break;
    }
    if (SPECULAR_MAP) {
        m.specular *= sample_map(specular_map, surface.uv).rgb;
    }
    // Folded on the host, as the lights' radiance is already scaled by the exposure:
    // on lavapipe every uniform a fragment reads costs a load per block it shades.
    vec3 ambient = m.ambient_term;
    if (BASE_COLOR_MAP) {
        // The base colour, and with it what the ambient light reflects.
        vec3 base = sample_map(diffuse_map, surface.uv).rgb;
        m.diffuse *= base;
        ambient *= base;
    }
    if (METALLIC_ROUGHNESS_MAP) {
        vec4 mr = sample_map(metallic_roughness_map, surface.uv);
        m.roughness *= mr.g;
        m.metallic *= mr.b;
    }
    if (OCCLUSION_MAP) {
        float occlusion = sample_map(occlusion_map, surface.uv).r;
        ambient *= 1.0 + m.occlusion_strength * (occlusion - 1.0);
    }
    vec3 n = surface.normal;
    Lobes total = Lobes(vec3(0.0), vec3(0.0));
    if (MODEL == MODEL_MIRROR) {
        // The environment is not exposed on the host: scaled here.
        total.specular = m.specular * (environment(reflect(-v, n)) * scene_exposure());
    } else if (MODEL == MODEL_GLASS) {
        // Snell's law at the front face (the object is treated as solid glass of
        // unbounded depth: the exit is not traced), weighted by the Fresnel equation.
        float eta = m.ior;
        float f0 = (eta - 1.0) * (eta - 1.0) / ((eta + 1.0) * (eta + 1.0));
        float f = fresnel_dielectric(vec3(f0), max(dot(n, v), 0.0)).x;
        vec3 reflected = environment(reflect(-v, n));
        vec3 refracted = environment(refract(-v, n, 1.0 / eta));
        total.specular = m.specular * ((f * reflected + (1.0 - f) * refracted) * scene_exposure());
    } else {
        // LIGHT_SLOTS of the MAX_LIGHTS (src/shader_interface.rs) slots.
        ADD_LIGHT(0u)
#if LIGHT_SLOTS > 1
        ADD_LIGHT(1u)
#endif
#if LIGHT_SLOTS > 2
        ADD_LIGHT(2u)
#endif
#if LIGHT_SLOTS > 3
        ADD_LIGHT(3u)
#endif
#if LIGHT_SLOTS > 4
        ADD_LIGHT(4u)
#endif
#if LIGHT_SLOTS > 5
        ADD_LIGHT(5u)
#endif
#if LIGHT_SLOTS > 6
        ADD_LIGHT(6u)
#endif
#if LIGHT_SLOTS > 7
        ADD_LIGHT(7u)
#endif
    }
    Shaded shaded;
    switch (COMPONENT) {
        case COMPONENT_AMBIENT: shaded = Shaded(ambient, vec3(0.0)); break;
        case COMPONENT_DIFFUSE: shaded = Shaded(total.diffuse, vec3(0.0)); break;
        case COMPONENT_SPECULAR: shaded = Shaded(vec3(0.0), total.specular); break;
        default: shaded = Shaded(ambient + total.diffuse, total.specular); break;
    }
    return shaded;
}

// The lecture's Cf = F2(Cm, Ct): the lit colour joined with the material's diffuse
// texture as its blend mode says (OpenGL's texture environment modes), and the
// fragment's alpha. A debug view ignores the texture.
vec4 compose_texture(Material m, Shaded lit, vec2 uv) {
    vec3 cm = lit.base + lit.specular;
    // An opaque material's opacity is 1 (and so is its texture's alpha, or the blend
    // ignores it): not read. A cutout reads it.
    float opacity = TRANSPARENT || ALPHA_MODE == ALPHA_MASK ? m.opacity : 1.0;
    if (!DIFFUSE_MAP || COMPONENT >= COMPONENT_NORMAL) {
        return vec4(cm, opacity);
    }
    vec4 t = sample_map(diffuse_map, uv);
    switch (BLEND) {
        case TEXTURE_BLEND_REPLACE: return vec4(t.rgb * scene_exposure(), t.a);
        case TEXTURE_BLEND_DECAL: return vec4(mix(cm, t.rgb * scene_exposure(), t.a), opacity);
        case TEXTURE_BLEND_ALBEDO: return vec4(lit.base * t.rgb + lit.specular, opacity * t.a);
        // The colour went into the model (shade): only its alpha is left.
        case TEXTURE_BLEND_BASE_COLOR: return vec4(cm, opacity * t.a);
        default: return vec4(cm * t.rgb, opacity * t.a);
    }
}

// compose_texture, and the light the surface gives off itself (in the full picture
// only, scaled by the exposure as the lights are).
vec4 compose(Material m, Shaded lit, vec2 uv) {
    vec4 c = compose_texture(m, lit, uv);
    if (EMISSIVE && COMPONENT == COMPONENT_ALL) {
        vec3 emitted = m.emissive;
        if (EMISSIVE_MAP) {
            emitted *= sample_map(emissive_map, uv).rgb;
        }
        c.rgb += emitted * scene_exposure();
    }
    return c;
}

#if MAX_LIGHTS != 8
#error "shade() has an ADD_LIGHT for each of the MAX_LIGHTS slots: keep them in step"
#endif

#endif

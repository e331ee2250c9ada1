// Every reflection model, one function each. The formulas are written out in
// docs/models/ (a page per model); the CPU reference writes them again in src/reference/brdf.rs.
//
// Each function returns the light reflected towards the viewer per unit of incident
// radiance Lj, split into a diffuse and a specular lobe, with the cosine of incidence
// already applied: the classic models return kd·max(n·s,0) and ks·spec, the physically
// based ones f_r·max(n·s,0). The caller multiplies by att·Lj and sums over the lights.
//
// The vectors follow the lecture: n unit normal, s unit vector towards the light,
// v unit vector towards the viewer, h = normalize(s + v); t and b are the unit tangent
// and bitangent of the anisotropic models.
#ifndef BRDF_GLSL
#define BRDF_GLSL

#include "material.glsl"
#include "variant.glsl"

// MODEL_* ids: src/shader_interface.rs, defined for every shader by build.rs.

const float PI = 3.14159265358979;
// The smallest microfacet α (MIN_ALPHA in src/scene/material.rs).
const float MIN_ALPHA = 1e-3;
// n·v is kept above this: interpolated normals can face slightly away from the eye.
const float MIN_COS_VIEW = 1e-4;

struct Lobes {
    vec3 diffuse;
    vec3 specular;
};

// x^p with 0^0 = 1 (GLSL leaves pow(0, 0) undefined).
float power(float x, float p) {
    return p <= 0.0 ? 1.0 : pow(x, p);
}

// Whole specular exponents below 2^POWER_SQUARINGS are multiplied out where they are fixed.
const uint POWER_SQUARINGS = 10u;

// power(x, p) for the material's specular exponent p. Where the pipeline fixes the
// material (FIXED_MATERIAL: p is then a constant of it) and p is a whole number below
// 2^POWER_SQUARINGS, in the fragment stage, x^p is multiplied out by repeated squaring
// instead: the bits of p fold away and at most 18 multiplications are left, where
// llvmpipe evaluates pow as exp2(p·log2 x), two polynomials and a division, the
// largest single cost of a Blinn-Phong fragment (docs/benchmarks.md). Written out
// step by step, without branches, and kept out of the vertex stage because the driver
// inlines a copy for every light slot and model before the constants fold, and each
// copy costs compile time (a loop over the bits, or an `if` per bit, cost more); a
// vertex is lit far less often than a fragment.
float shininess_power(float x, float p) {
#ifdef FRAGMENT_STAGE
    bool squared = all(bvec4(FIXED_MATERIAL, p > 0.0, p == floor(p), p < float(1u << POWER_SQUARINGS)));
    uint exponent = squared ? uint(p) : 0u;
    float result = (exponent & 1u) != 0u ? x : 1.0;
    float square = x; // x^(2^k) before the test of bit k
    square *= square; result *= (exponent & 2u) != 0u ? square : 1.0;
    square *= square; result *= (exponent & 4u) != 0u ? square : 1.0;
    square *= square; result *= (exponent & 8u) != 0u ? square : 1.0;
    square *= square; result *= (exponent & 16u) != 0u ? square : 1.0;
    square *= square; result *= (exponent & 32u) != 0u ? square : 1.0;
    square *= square; result *= (exponent & 64u) != 0u ? square : 1.0;
    square *= square; result *= (exponent & 128u) != 0u ? square : 1.0;
    square *= square; result *= (exponent & 256u) != 0u ? square : 1.0;
    square *= square; result *= (exponent & 512u) != 0u ? square : 1.0;
    return squared ? result : power(x, p);
#else
    return power(x, p);
#endif
}

// Lambert: f = ρ/π.
Lobes lambert(Material m, vec3 n, vec3 s) {
    return Lobes(m.diffuse / PI * max(dot(n, s), 0.0), vec3(0.0));
}

// Classic Phong: kd·max(n·s,0) + ks·max(r·v,0)^p with r = reflect(−s, n), the specular
// term only where n·s > 0. Where r·v ≤ 0 the highlight ends abruptly: the lecture's cut-off.
Lobes phong(Material m, vec3 n, vec3 s, vec3 v) {
    float n_dot_s = dot(n, s);
    if (n_dot_s <= 0.0) {
        return Lobes(vec3(0.0), vec3(0.0));
    }
    vec3 r = 2.0 * n_dot_s * n - s;
    return Lobes(m.diffuse * n_dot_s, m.specular * shininess_power(max(dot(r, v), 0.0), m.shininess));
}

// Classic Blinn-Phong: kd·max(n·s,0) + ks·max(n·h,0)^p, the specular term only where
// n·s > 0, as in OpenGL's fixed function.
Lobes blinn_phong(Material m, vec3 n, vec3 s, vec3 v) {
    float n_dot_s = dot(n, s);
    if (n_dot_s <= 0.0) {
        return Lobes(vec3(0.0), vec3(0.0));
    }
    vec3 h = normalize(s + v);
    return Lobes(m.diffuse * n_dot_s, m.specular * shininess_power(max(dot(n, h), 0.0), m.shininess));
}

// Energy-normalised Phong: f = kd/π + ks·(p+2)/(2π)·max(r·v,0)^p.
Lobes phong_normalized(Material m, vec3 n, vec3 s, vec3 v) {
    float n_dot_s = dot(n, s);
    if (n_dot_s <= 0.0) {
        return Lobes(vec3(0.0), vec3(0.0));
    }
    vec3 r = 2.0 * n_dot_s * n - s;
    float lobe = (m.shininess + 2.0) / (2.0 * PI) * shininess_power(max(dot(r, v), 0.0), m.shininess);
    return Lobes(m.diffuse / PI * n_dot_s, m.specular * lobe * n_dot_s);
}

// Energy-normalised Blinn-Phong: f = kd/π + ks·(p+8)/(8π)·max(n·h,0)^p.
Lobes blinn_phong_normalized(Material m, vec3 n, vec3 s, vec3 v) {
    float n_dot_s = dot(n, s);
    if (n_dot_s <= 0.0) {
        return Lobes(vec3(0.0), vec3(0.0));
    }
    vec3 h = normalize(s + v);
    float lobe = (m.shininess + 8.0) / (8.0 * PI) * shininess_power(max(dot(n, h), 0.0), m.shininess);
    return Lobes(m.diffuse / PI * n_dot_s, m.specular * lobe * n_dot_s);
}

// Oren-Nayar (the qualitative model): f = ρ/π·(A + B·max(0, cos(φi − φo))·sin α·tan β),
// A = 1 − 0.5σ²/(σ² + 0.33), B = 0.45σ²/(σ² + 0.09), α = max(θi, θo), β = min(θi, θo).
// At σ = 0, A = 1 and B = 0: Lambert.
Lobes oren_nayar(Material m, vec3 n, vec3 s, vec3 v) {
    float cos_i = dot(n, s);
    if (cos_i <= 0.0) {
        return Lobes(vec3(0.0), vec3(0.0));
    }
    float cos_o = max(dot(n, v), MIN_COS_VIEW);
    float sigma2 = m.sigma * m.sigma;
    float a = 1.0 - 0.5 * sigma2 / (sigma2 + 0.33);
    float b = 0.45 * sigma2 / (sigma2 + 0.09);
    // Azimuths: the cosine between s and v projected onto the tangent plane.
    vec3 s_plane = s - n * cos_i;
    vec3 v_plane = v - n * cos_o;
    float lengths = length(s_plane) * length(v_plane);
    float cos_phi = lengths > 1e-8 ? dot(s_plane, v_plane) / lengths : 0.0;
    // α is the larger angle (smaller cosine), β the smaller one.
    float cos_alpha = min(cos_i, cos_o);
    float cos_beta = max(cos_i, cos_o);
    float sin_alpha = sqrt(max(1.0 - cos_alpha * cos_alpha, 0.0));
    float tan_beta = sqrt(max(1.0 - cos_beta * cos_beta, 0.0)) / cos_beta;
    float f = (a + b * max(cos_phi, 0.0) * sin_alpha * tan_beta) / PI;
    return Lobes(m.diffuse * f * cos_i, vec3(0.0));
}

// Schlick's Fresnel: F = F0 + (1 − F0)·(1 − v·h)^5.
vec3 fresnel_schlick(vec3 f0, float v_dot_h) {
    return f0 + (1.0 - f0) * pow(1.0 - clamp(v_dot_h, 0.0, 1.0), 5.0);
}

// F0 of the metallic/roughness parameterisation: f0 for dielectrics, the base colour
// for metals, blended by metalness.
vec3 reflectance_at_normal(Material m) {
    return mix(vec3(m.f0), m.diffuse, m.metallic);
}

// The diffuse lobe under a microfacet specular one: (1 − F)·(1 − metallic)·base/π.
vec3 microfacet_diffuse(Material m, vec3 fresnel) {
    return (1.0 - fresnel) * (1.0 - m.metallic) * m.diffuse / PI;
}

// Cook-Torrance, modern form: f = D·G·F / (4·(n·s)(n·v)) + diffuse, with
// GGX (Trowbridge-Reitz) D = α² / (π·((n·h)²(α² − 1) + 1)²),
// the height-correlated Smith G for GGX (Heitz 2014), written as the visibility
// V = G / (4(n·s)(n·v)) = 0.5 / ((n·s)·√((n·v)²(1 − α²) + α²) + (n·v)·√((n·s)²(1 − α²) + α²)),
// Schlick's F, and α = roughness².
Lobes cook_torrance_ggx(Material m, vec3 n, vec3 s, vec3 v) {
    float n_dot_s = dot(n, s);
    if (n_dot_s <= 0.0) {
        return Lobes(vec3(0.0), vec3(0.0));
    }
    float n_dot_v = max(dot(n, v), MIN_COS_VIEW);
    vec3 h = normalize(s + v);
    float n_dot_h = max(dot(n, h), 0.0);
    float alpha = max(m.roughness * m.roughness, MIN_ALPHA);
    float a2 = alpha * alpha;
    float denom = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
    float d = a2 / (PI * denom * denom);
    float visibility = 0.5 / (n_dot_s * sqrt(n_dot_v * n_dot_v * (1.0 - a2) + a2)
                            + n_dot_v * sqrt(n_dot_s * n_dot_s * (1.0 - a2) + a2));
    vec3 f = fresnel_schlick(reflectance_at_normal(m), dot(v, h));
    return Lobes(microfacet_diffuse(m, f) * n_dot_s, d * visibility * f * n_dot_s);
}

// The Fresnel equation for unpolarised light on a dielectric of relative index η,
// with η taken from F0 = ((η − 1)/(η + 1))² per channel, as Cook and Torrance did:
// F = ½·(g − c)²/(g + c)²·(1 + ((c(g + c) − 1)/(c(g − c) + 1))²), c = v·h, g² = η² + c² − 1.
vec3 fresnel_dielectric(vec3 f0, float c) {
    vec3 result;
    for (int i = 0; i < 3; ++i) {
        if (f0[i] >= 1.0) {
            result[i] = 1.0;
            continue;
        }
        float root = sqrt(f0[i]);
        float eta = (1.0 + root) / (1.0 - root);
        float g = sqrt(max(eta * eta + c * c - 1.0, 0.0));
        float ratio = (g - c) / (g + c);
        float tail = (c * (g + c) - 1.0) / (c * (g - c) + 1.0);
        result[i] = 0.5 * ratio * ratio * (1.0 + tail * tail);
    }
    return result;
}

// Cook-Torrance, original form (1982): f = D·G·F / (4·(n·s)(n·v)) + diffuse, with
// Beckmann D = exp(((n·h)² − 1)/(m²(n·h)²)) / (π·m²·(n·h)⁴) where m = α = roughness²,
// the V-cavity G = min(1, 2(n·h)(n·v)/(v·h), 2(n·h)(n·s)/(v·h)) and the Fresnel equation.
Lobes cook_torrance_beckmann(Material m, vec3 n, vec3 s, vec3 v) {
    float n_dot_s = dot(n, s);
    if (n_dot_s <= 0.0) {
        return Lobes(vec3(0.0), vec3(0.0));
    }
    float n_dot_v = max(dot(n, v), MIN_COS_VIEW);
    vec3 h = normalize(s + v);
    float n_dot_h = max(dot(n, h), 1e-6);
    float v_dot_h = max(dot(v, h), 1e-6);
    float m2 = max(m.roughness * m.roughness, MIN_ALPHA);
    m2 *= m2;
    float n_dot_h2 = n_dot_h * n_dot_h;
    float d = exp((n_dot_h2 - 1.0) / (m2 * n_dot_h2)) / (PI * m2 * n_dot_h2 * n_dot_h2);
    float g = min(1.0, min(2.0 * n_dot_h * n_dot_v / v_dot_h, 2.0 * n_dot_h * n_dot_s / v_dot_h));
    vec3 f = fresnel_dielectric(reflectance_at_normal(m), v_dot_h);
    vec3 specular = d * g * f / (4.0 * n_dot_s * n_dot_v);
    return Lobes(microfacet_diffuse(m, f) * n_dot_s, specular * n_dot_s);
}

// Anisotropic GGX: D = 1 / (π·αx·αy·((h·t/αx)² + (h·b/αy)² + (n·h)²)²), the
// anisotropic height-correlated Smith visibility
// V = 0.5 / ((n·s)·√((αx t·v)² + (αy b·v)² + (n·v)²) + (n·v)·√((αx t·s)² + (αy b·s)² + (n·s)²)),
// Schlick's F and the diffuse lobe of cook_torrance_ggx.
Lobes aniso_ggx(Material m, vec3 n, vec3 t, vec3 b, vec3 s, vec3 v) {
    float n_dot_s = dot(n, s);
    if (n_dot_s <= 0.0) {
        return Lobes(vec3(0.0), vec3(0.0));
    }
    float n_dot_v = max(dot(n, v), MIN_COS_VIEW);
    vec3 h = normalize(s + v);
    float ax = max(m.alpha_x, MIN_ALPHA);
    float ay = max(m.alpha_y, MIN_ALPHA);
    vec3 hs = vec3(dot(h, t) / ax, dot(h, b) / ay, dot(n, h));
    float q = dot(hs, hs);
    float d = 1.0 / (PI * ax * ay * q * q);
    float lambda_v = n_dot_s * length(vec3(ax * dot(t, v), ay * dot(b, v), n_dot_v));
    float lambda_s = n_dot_v * length(vec3(ax * dot(t, s), ay * dot(b, s), n_dot_s));
    float visibility = 0.5 / (lambda_v + lambda_s);
    vec3 f = fresnel_schlick(reflectance_at_normal(m), dot(v, h));
    return Lobes(microfacet_diffuse(m, f) * n_dot_s, d * visibility * f * n_dot_s);
}

// Ward (1992): f = ρd/π + ρs·exp(−((h·t/αx)² + (h·b/αy)²)/(n·h)²) / (4π·αx·αy·√((n·s)(n·v))).
Lobes ward(Material m, vec3 n, vec3 t, vec3 b, vec3 s, vec3 v) {
    float n_dot_s = dot(n, s);
    if (n_dot_s <= 0.0) {
        return Lobes(vec3(0.0), vec3(0.0));
    }
    float n_dot_v = max(dot(n, v), MIN_COS_VIEW);
    vec3 h = normalize(s + v);
    float ax = max(m.alpha_x, MIN_ALPHA);
    float ay = max(m.alpha_y, MIN_ALPHA);
    float n_dot_h = max(dot(n, h), 1e-6);
    float tx = dot(h, t) / ax;
    float ty = dot(h, b) / ay;
    float lobe = exp(-(tx * tx + ty * ty) / (n_dot_h * n_dot_h))
               / (4.0 * PI * ax * ay * sqrt(n_dot_s * n_dot_v));
    return Lobes(m.diffuse / PI * n_dot_s, m.specular * lobe * n_dot_s);
}

// The reflection of `model` (MODEL_*) at a surface with unit normal n, tangent t
// and bitangent b. With a specialization constant for `model` the switch folds away.
// Mirror and glass reflect no light source: they see the environment (lighting.glsl).
Lobes brdf_lobes(uint model, Material m, vec3 n, vec3 t, vec3 b, vec3 s, vec3 v) {
    switch (model) {
        case MODEL_LAMBERT: return lambert(m, n, s);
        case MODEL_PHONG: return phong(m, n, s, v);
        case MODEL_BLINN_PHONG: return blinn_phong(m, n, s, v);
        case MODEL_PHONG_NORMALIZED: return phong_normalized(m, n, s, v);
        case MODEL_BLINN_PHONG_NORMALIZED: return blinn_phong_normalized(m, n, s, v);
        case MODEL_OREN_NAYAR: return oren_nayar(m, n, s, v);
        case MODEL_COOK_TORRANCE: return cook_torrance_ggx(m, n, s, v);
        case MODEL_COOK_TORRANCE_BECKMANN: return cook_torrance_beckmann(m, n, s, v);
        case MODEL_ANISO_GGX: return aniso_ggx(m, n, t, b, s, v);
        case MODEL_WARD: return ward(m, n, t, b, s, v);
        default: return Lobes(vec3(0.0), vec3(0.0));
    }
}

#endif

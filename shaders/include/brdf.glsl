// Every reflection model, one function each. The formulas are written out in
// docs/lighting.md; the names of the vectors follow the lecture:
//   n  unit surface normal        s  unit vector towards the light
//   v  unit vector to the viewer  h  half vector normalize(s + v)
#ifndef BRDF_GLSL
#define BRDF_GLSL

// Lambert's ideal diffuse term of the classic equation: kd · max(n·s, 0).
vec3 lambert_classic(vec3 kd, vec3 n, vec3 s) {
    return kd * max(dot(n, s), 0.0);
}

// Blinn-Phong specular term of the classic equation: ks · max(n·h, 0)^p, and zero
// where the light is behind the surface (n·s <= 0), as in OpenGL's fixed function.
vec3 blinn_phong_specular(vec3 ks, float p, vec3 n, vec3 s, vec3 v) {
    if (dot(n, s) <= 0.0) {
        return vec3(0.0);
    }
    vec3 h = normalize(s + v);
    return ks * pow(max(dot(n, h), 0.0), p);
}

#endif

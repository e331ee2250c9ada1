// The environment: what the background shows and what a mirror reflects.
// The same function in Rust: Background::radiance in src/scene/environment.rs.
#ifndef ENVIRONMENT_GLSL
#define ENVIRONMENT_GLSL

#include "scene.glsl"
#include "variant.glsl"

const float ENVIRONMENT_PI = 3.14159265358979;

// Where direction `d` lands in an equirectangular image: u = 0.5 + atan2(x, −z)/2π,
// v = acos(y)/π (equirect_uv in src/scene/environment.rs).
vec2 equirect_uv(vec3 d) {
    d = normalize(d);
    return vec2(0.5 + atan(d.x, -d.z) / (2.0 * ENVIRONMENT_PI), acos(clamp(d.y, -1.0, 1.0)) / ENVIRONMENT_PI);
}

// Linear radiance arriving from `direction` (any non-zero length). A sky depends on
// elevation only: with y the up component of the unit direction,
// horizon + (zenith − horizon)·y above the horizon, horizon + (ground − horizon)·(−y) below.
// Which one is the pipeline's BACKGROUND.
// (The end the sky blends towards is chosen first and blended once, by |y|: the same
// arithmetic as either blend, on the same values, for half the work where both sides
// of the choice are computed.)
vec3 environment(vec3 direction) {
    Environment env = scene_environment();
    if (BACKGROUND == BACKGROUND_COLOR) {
        return env.background_color;
    }
    if (BACKGROUND == BACKGROUND_MAP) {
        return textureLod(environment_map, equirect_uv(direction), 0.0).rgb * env.environment_intensity;
    }
    float y = normalize(direction).y;
    return mix(env.sky_horizon, y >= 0.0 ? env.sky_zenith : env.sky_ground, abs(y));
}

#endif

// The environment: what the background shows and what a mirror reflects.
// The same function in Rust: Background::radiance in src/scene/environment.rs.
#ifndef ENVIRONMENT_GLSL
#define ENVIRONMENT_GLSL

#include "scene.glsl"

// Linear radiance arriving from `direction` (any non-zero length). A sky depends on
// elevation only: with y the up component of the unit direction,
// horizon + (zenith − horizon)·y above the horizon, horizon + (ground − horizon)·(−y) below.
vec3 environment(vec3 direction) {
    if (frame.background_kind == BACKGROUND_COLOR) {
        return frame.background_color;
    }
    float y = normalize(direction).y;
    return y >= 0.0 ? mix(frame.sky_horizon, frame.sky_zenith, y)
                    : mix(frame.sky_horizon, frame.sky_ground, -y);
}

#endif

//! The Rust side of the shader interface in `shaders/include/scene.glsl`: std140 and
//! std430 layouts written out with explicit padding, so each struct is plain bytes.

use bytemuck::{Pod, Zeroable};
use glam::{Mat3, Mat4, Vec3};

use crate::scene::{Light, LightKind, MAX_LIGHTS, Material};

/// `Light` in scene.glsl (std140, 64 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct GpuLight {
    position: [f32; 3],
    kind: u32,
    direction: [f32; 3],
    _pad0: f32,
    radiance: [f32; 3],
    _pad1: f32,
    attenuation: [f32; 3],
    _pad2: f32,
}

const LIGHT_POINT: u32 = 0;
const LIGHT_DIRECTIONAL: u32 = 1;

impl From<&Light> for GpuLight {
    fn from(light: &Light) -> Self {
        let (kind, position, direction) = match light.kind {
            LightKind::Point { position } => (LIGHT_POINT, position, Vec3::ZERO),
            LightKind::Directional { direction } => {
                (LIGHT_DIRECTIONAL, Vec3::ZERO, direction.normalize())
            }
        };
        let a = light.attenuation;
        GpuLight {
            position: position.to_array(),
            kind,
            direction: direction.to_array(),
            radiance: light.radiance().to_array(),
            attenuation: [a.k0, a.k1, a.k2],
            ..GpuLight::zeroed()
        }
    }
}

/// `FrameUniforms` in scene.glsl (std140).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct FrameUniforms {
    view_proj: [f32; 16],
    camera_position: [f32; 3],
    exposure: f32,
    ambient_light: [f32; 3],
    light_count: u32,
    lights: [GpuLight; MAX_LIGHTS],
}

impl FrameUniforms {
    /// Uniforms for one frame; at most [`MAX_LIGHTS`] lights are taken.
    pub fn new(
        view_proj: Mat4,
        camera_position: Vec3,
        exposure: f32,
        ambient_light: Vec3,
        lights: &[Light],
    ) -> Self {
        let mut uniforms = FrameUniforms {
            view_proj: view_proj.to_cols_array(),
            camera_position: camera_position.to_array(),
            exposure,
            ambient_light: ambient_light.to_array(),
            light_count: lights.len().min(MAX_LIGHTS) as u32,
            lights: [GpuLight::zeroed(); MAX_LIGHTS],
        };
        for (slot, light) in uniforms.lights.iter_mut().zip(lights) {
            *slot = GpuLight::from(light);
        }
        uniforms
    }
}

/// `Object` in scene.glsl (std430, 128 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct GpuObject {
    model: [f32; 16],
    normal_matrix: [f32; 16],
}

impl GpuObject {
    /// The model matrix and its normal matrix (inverse transpose of the 3×3 part).
    pub fn new(model: Mat4) -> Self {
        let normal = Mat3::from_mat4(model).inverse().transpose();
        GpuObject {
            model: model.to_cols_array(),
            normal_matrix: Mat4::from_mat3(normal).to_cols_array(),
        }
    }
}

/// `Material` in scene.glsl (std430, 48 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct GpuMaterial {
    ambient: [f32; 3],
    shininess: f32,
    diffuse: [f32; 3],
    _pad0: f32,
    specular: [f32; 3],
    _pad1: f32,
}

impl From<&Material> for GpuMaterial {
    fn from(m: &Material) -> Self {
        GpuMaterial {
            ambient: m.ambient.to_array(),
            shininess: m.shininess,
            diffuse: m.diffuse.to_array(),
            specular: m.specular.to_array(),
            ..GpuMaterial::zeroed()
        }
    }
}

/// `DrawConstants` in scene.glsl: the push constants of one draw.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct DrawConstants {
    /// Index into the objects buffer.
    pub object_index: u32,
    /// Index into the materials buffer.
    pub material_index: u32,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_match_the_glsl_layouts() {
        assert_eq!(std::mem::size_of::<GpuLight>(), 64);
        assert_eq!(
            std::mem::size_of::<FrameUniforms>(),
            64 + 16 + 16 + 64 * MAX_LIGHTS
        );
        assert_eq!(std::mem::size_of::<GpuObject>(), 128);
        assert_eq!(std::mem::size_of::<GpuMaterial>(), 48);
        assert_eq!(std::mem::size_of::<DrawConstants>(), 8);
    }
}

//! The Rust side of the shader interface in `shaders/include/scene.glsl`: std140 and
//! std430 layouts written out with explicit padding, so each struct is plain bytes.
//! What the pipeline fixes instead (the lights' kinds, the background, the texture
//! maps) is in the variant key, `super::variant`.

use bytemuck::{Pod, Zeroable};
use glam::{Mat3, Mat4, Vec3};

use super::shadows::{ShadowLayout, ShadowSlot};
use crate::scene::{Background, Camera, Light, LightKind, MAX_LIGHTS, Material, Scene};
use crate::shader_interface as si;

// A fixed light's and material's constants are their blocks' words.
const _: () = assert!(size_of::<GpuLight>() == 4 * si::LIGHT_WORDS as usize);
const _: () = assert!(size_of::<GpuMaterial>() == 4 * si::MATERIAL_WORDS as usize);

/// `Light` in scene.glsl (std140, 128 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct GpuLight {
    position: [f32; 3],
    kind: u32,
    direction: [f32; 3],
    spot_cos_cutoff: f32,
    radiance: [f32; 3],
    spot_exponent: f32,
    attenuation: [f32; 3],
    shadow_tile: i32,
    shadow_matrix: [f32; 16],
}

impl GpuLight {
    /// The light as the shaders see it, with its shadow map if it has one, its
    /// radiance scaled by the image's `exposure` (one product a frame here rather than
    /// one a fragment there).
    pub fn new(light: &Light, shadow: Option<ShadowSlot>, exposure: f32) -> Self {
        let a = light.attenuation;
        let mut gpu = GpuLight {
            radiance: (light.radiance() * exposure).to_array(),
            attenuation: [a.k0, a.k1, a.k2],
            shadow_tile: shadow.map_or(-1, |s| s.tile as i32),
            shadow_matrix: shadow
                .map_or(Mat4::IDENTITY, |s| s.view_projection)
                .to_cols_array(),
            kind: super::variant::light_kind_id(&light.kind),
            ..GpuLight::zeroed()
        };
        match light.kind {
            LightKind::Point { position } => {
                gpu.position = position.to_array();
            }
            LightKind::Directional { direction } => {
                gpu.direction = direction.normalize().to_array();
            }
            LightKind::Spot {
                position,
                direction,
                cutoff_degrees,
                exponent,
            } => {
                gpu.position = position.to_array();
                gpu.direction = direction.normalize().to_array();
                gpu.spot_cos_cutoff = cutoff_degrees.to_radians().cos();
                gpu.spot_exponent = exponent;
            }
        }
        gpu
    }
}

/// `FrameUniforms` in scene.glsl (std140).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct FrameUniforms {
    view_proj: [f32; 16],
    inverse_view_proj: [f32; 16],
    camera_position: [f32; 3],
    exposure: f32,
    camera_forward: [f32; 3],
    near: f32,
    background_color: [f32; 3],
    far: f32,
    sky_zenith: [f32; 3],
    environment_intensity: f32,
    sky_horizon: [f32; 3],
    shadow_map_size: f32,
    sky_ground: [f32; 3],
    shadow_atlas_columns: u32,
    lights: [GpuLight; MAX_LIGHTS],
}

impl FrameUniforms {
    /// The uniforms of one frame of `scene` seen by `camera` under `lights` (at most
    /// [`MAX_LIGHTS`] are taken) with their shadow maps.
    pub fn new(scene: &Scene, camera: &Camera, lights: &[Light], shadows: &ShadowLayout) -> Self {
        let settings = &scene.image;
        let mut uniforms = FrameUniforms {
            exposure: settings.exposure,
            environment_intensity: 1.0,
            shadow_map_size: shadows.tile_size as f32,
            shadow_atlas_columns: shadows.columns,
            ..FrameUniforms::zeroed()
        };
        match &settings.background {
            Background::Color(c) => {
                uniforms.background_color = c.to_array();
            }
            Background::Sky(sky) => {
                uniforms.sky_zenith = sky.zenith.to_array();
                uniforms.sky_horizon = sky.horizon.to_array();
                uniforms.sky_ground = sky.ground.to_array();
            }
            Background::Map(map) => {
                uniforms.environment_intensity = map.intensity;
            }
        }
        for (i, (slot, light)) in uniforms.lights.iter_mut().zip(lights).enumerate() {
            *slot = GpuLight::new(
                light,
                shadows.slots.get(i).copied().flatten(),
                settings.exposure,
            );
        }
        uniforms.set_camera(camera, settings.aspect());
        uniforms
    }

    /// The lights' blocks as words, as a pipeline that fixes them holds them
    /// (`SPEC_LIGHT_WORDS`); the slots past the scene's lights are zero.
    pub fn light_words(&self) -> [[u32; si::LIGHT_WORDS as usize]; MAX_LIGHTS] {
        bytemuck::cast(self.lights)
    }

    /// The fields no frame of a prepared scene changes — the exposure, the background
    /// colour, the sky's zenith, horizon and ground, the environment map's intensity —
    /// as words, in the order `environment_from_words` of
    /// shaders/include/fixed_values.glsl reads them (`SPEC_ENVIRONMENT_WORDS`).
    pub fn environment_words(&self) -> [u32; si::ENVIRONMENT_WORDS as usize] {
        let ([b0, b1, b2], [z0, z1, z2]) = (self.background_color, self.sky_zenith);
        let ([h0, h1, h2], [g0, g1, g2]) = (self.sky_horizon, self.sky_ground);
        // As many values as words, or this does not compile.
        [
            self.exposure,
            b0,
            b1,
            b2,
            z0,
            z1,
            z2,
            h0,
            h1,
            h2,
            g0,
            g1,
            g2,
            self.environment_intensity,
        ]
        .map(f32::to_bits)
    }

    /// The camera's view and projection, as the shaders have it.
    pub fn view_projection(&self) -> Mat4 {
        Mat4::from_cols_array(&self.view_proj)
    }

    /// Moves the eye: `camera` looking into an image of `aspect` (width / height).
    pub fn set_camera(&mut self, camera: &Camera, aspect: f32) {
        let view_proj = camera.projection(aspect) * camera.view();
        self.view_proj = view_proj.to_cols_array();
        self.inverse_view_proj = view_proj.inverse().to_cols_array();
        self.camera_position = camera.position.to_array();
        self.camera_forward = (camera.target - camera.position).normalize().to_array();
        self.near = camera.near;
        self.far = camera.far;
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

/// `Material` in material.glsl (std430, 80 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct GpuMaterial {
    ambient_term: [f32; 3],
    shininess: f32,
    diffuse: [f32; 3],
    sigma: f32,
    specular: [f32; 3],
    roughness: f32,
    metallic: f32,
    f0: f32,
    alpha_x: f32,
    alpha_y: f32,
    ior: f32,
    opacity: f32,
    _pad0: [f32; 2],
    emissive: [f32; 3],
    normal_scale: f32,
    occlusion_strength: f32,
    alpha_cutoff: f32,
    _pad1: [f32; 2],
}

impl GpuMaterial {
    /// Material `m` of `scene`, lit by the scene's ambient light scaled by its exposure:
    /// what its uniform block holds.
    pub fn in_scene(m: &Material, scene: &Scene) -> Self {
        GpuMaterial::new(m, scene.ambient_light * scene.image.exposure)
    }

    /// The block as words, as a pipeline that fixes it holds them
    /// (`SPEC_MATERIAL_WORDS`).
    pub fn words(&self) -> [u32; si::MATERIAL_WORDS as usize] {
        bytemuck::cast(*self)
    }

    /// The material's parameters (its texture maps are bound apart, per material),
    /// lit by the ambient light `ambient_light` (La scaled by the exposure): the block
    /// holds the ambient term ka ⊙ La whole, so a fragment reads one vec3 for it.
    pub fn new(m: &Material, ambient_light: Vec3) -> Self {
        GpuMaterial {
            ambient_term: (m.ambient * ambient_light).to_array(),
            shininess: m.shininess,
            diffuse: m.diffuse.to_array(),
            sigma: m.sigma,
            specular: m.specular.to_array(),
            roughness: m.roughness,
            metallic: m.metallic,
            f0: m.f0,
            alpha_x: m.alpha_x,
            alpha_y: m.alpha_y,
            ior: m.ior,
            opacity: m.opacity,
            _pad0: [0.0; 2],
            emissive: m.emissive.to_array(),
            normal_scale: m.normal_map.as_ref().map_or(1.0, |n| n.scale),
            occlusion_strength: m.occlusion_map.as_ref().map_or(0.0, |o| o.strength),
            alpha_cutoff: match m.alpha_mode {
                crate::scene::AlphaMode::Mask { cutoff } => cutoff,
                _ => 0.0,
            },
            _pad1: [0.0; 2],
        }
    }
}

/// `DrawConstants` in scene.glsl: the push constants of one draw.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq, Eq)]
pub struct DrawConstants {
    /// Index into the objects buffer.
    pub object_index: u32,
    /// Index into the materials buffer.
    pub material_index: u32,
    /// The light whose shadow map a shadow pass draws.
    pub shadow_light: u32,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_match_the_glsl_layouts() {
        assert_eq!(std::mem::size_of::<GpuLight>(), 128);
        assert_eq!(
            std::mem::size_of::<FrameUniforms>(),
            2 * 64 + 6 * 16 + 128 * MAX_LIGHTS
        );
        assert_eq!(std::mem::size_of::<GpuObject>(), 128);
        assert_eq!(std::mem::size_of::<GpuMaterial>(), 112);
        assert_eq!(std::mem::size_of::<DrawConstants>(), 12);
    }
}

//! The variant key: everything a mesh pipeline fixes when it is built, so that the
//! driver compiles only the code the variant runs. A SIMD driver such as llvmpipe runs
//! both sides of every branch whose condition is not a compile-time constant: a light
//! that casts no shadow still pays for the shadow-map taps, and a material without a
//! texture for the sampling, unless the pipeline knows. Each field becomes a
//! specialization constant of `shaders/include/variant.glsl` (ids in
//! [`crate::shader_interface`]), or a piece of fixed-function state. The values no
//! frame of a prepared scene changes — the lights, a material drawn alone with its
//! variant, the environment and the exposure — are constants too ([`FixedLights`],
//! [`FixedMaterial`], [`FixedEnvironment`],
//! `shaders/include/fixed_values.glsl`), so the driver folds them instead of loading
//! them for every fragment.

use crate::scene::{
    Attenuation, Background, Brdf, Component, Light, LightKind, MAX_LIGHTS, Material, Shading,
    TextureBlend,
};
use crate::shader_interface as si;

/// The lights' uniform blocks, word by word (`GpuLight`s cast), fixed in a pipeline
/// as specialization constants: every frame of a prepared scene has the same lights.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct FixedLights(pub [[u32; si::LIGHT_WORDS as usize]; MAX_LIGHTS]);

/// A material's uniform block, word by word (a `GpuMaterial` cast), fixed in a
/// pipeline as specialization constants.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct FixedMaterial(pub [u32; si::MATERIAL_WORDS as usize]);

/// The environment and the exposure (`FrameUniforms::environment_words`), fixed in a
/// pipeline as specialization constants: every frame of a prepared scene sees the same
/// background and stores through the same exposure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct FixedEnvironment(pub [u32; si::ENVIRONMENT_WORDS as usize]);

impl FixedEnvironment {
    /// The specialization constants that hold it, with the flag that says they do.
    pub fn constants(&self) -> impl Iterator<Item = (u32, u32)> + '_ {
        let words = (si::SPEC_ENVIRONMENT_WORDS..).zip(self.0.iter().copied());
        std::iter::once((si::SPEC_FIXED_ENVIRONMENT, 1)).chain(words)
    }
}

impl FixedLights {
    /// The specialization constants that hold the first `count` lights.
    pub fn constants(&self, count: usize) -> impl Iterator<Item = (u32, u32)> + '_ {
        let words = self.0[..count.min(MAX_LIGHTS)].iter().flatten().copied();
        (si::SPEC_LIGHT_WORDS..).zip(words)
    }
}

impl FixedMaterial {
    /// The specialization constants that hold the material.
    pub fn constants(&self) -> impl Iterator<Item = (u32, u32)> + '_ {
        (si::SPEC_MATERIAL_WORDS..).zip(self.0.iter().copied())
    }
}

// Hundreds of words: a pipeline's debug line says only that they are fixed.
impl std::fmt::Debug for FixedLights {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("FixedLights(..)")
    }
}

impl std::fmt::Debug for FixedMaterial {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("FixedMaterial(..)")
    }
}

/// What every mesh of one prepared scene shares: the lights, the environment, the
/// component shown and the target's colour clamping.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct SceneVariant {
    /// Lights summed (at most [`MAX_LIGHTS`]).
    pub light_count: u32,
    /// Light j's `LIGHT_*` in bits `2j..2j+2`.
    pub light_kinds: u32,
    /// Bit j: light j casts shadows.
    pub shadow_mask: u32,
    /// Bit j: light j is attenuated (not k = (1, 0, 0)).
    pub attenuation_mask: u32,
    /// The environment mirrors and glass see, `BACKGROUND_COLOR`, `_SKY` or `_MAP`.
    pub environment: u32,
    /// What the picture shows.
    pub component: Component,
    /// Whether per-vertex colours are clamped to [0, 1] (an 8-bit target).
    pub clamp_vertex_color: bool,
    /// The lights' values, where the pipeline fixes them (`FIXED_LIGHTS`).
    pub fixed_lights: Option<FixedLights>,
    /// The environment's values and the exposure, where the pipeline fixes them
    /// (`FIXED_ENVIRONMENT`).
    pub fixed_environment: Option<FixedEnvironment>,
}

impl SceneVariant {
    /// The variant of a scene lit by `lights` (those past [`MAX_LIGHTS`] are not
    /// drawn), `shadowed[j]` saying whether light j has a shadow map.
    pub fn new(
        lights: &[Light],
        shadowed: impl Fn(usize) -> bool,
        background: &Background,
        component: Component,
        clamp_vertex_color: bool,
    ) -> Self {
        let lights = &lights[..lights.len().min(MAX_LIGHTS)];
        let mut variant = SceneVariant {
            light_count: lights.len() as u32,
            light_kinds: 0,
            shadow_mask: 0,
            attenuation_mask: 0,
            environment: environment_id(background),
            component,
            clamp_vertex_color,
            fixed_lights: None,
            fixed_environment: None,
        };
        for (j, light) in lights.iter().enumerate() {
            variant.light_kinds |= light_kind_id(&light.kind) << (si::LIGHT_KIND_BITS * j as u32);
            variant.shadow_mask |= u32::from(shadowed(j)) << j;
            variant.attenuation_mask |= u32::from(light.attenuation != Attenuation::NONE) << j;
        }
        variant
    }
}

/// What one draw's material and mesh fix.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct DrawVariant {
    /// Whether the material lets what is behind show through (blending on, depth
    /// writes off, drawn after the opaque objects and the background, back to front).
    pub transparent: bool,
    /// The reflection model (`MODEL`).
    pub brdf: Brdf,
    /// Where it is evaluated (`SHADING`).
    pub shading: Shading,
    /// Whether the material has a diffuse map.
    pub diffuse_map: bool,
    /// Whether the material has a specular map.
    pub specular_map: bool,
    /// How the diffuse map joins the lit colour (`Modulate` without one).
    pub blend: TextureBlend,
    /// How the alpha is used (`ALPHA_*`).
    pub alpha_mode: u32,
    /// Whether the material has a normal map (read in Phong shading only).
    pub normal_map: bool,
    /// Whether the material gives off light.
    pub emissive: bool,
    /// Whether that light has a map.
    pub emissive_map: bool,
    /// Whether the material has an ambient-occlusion map.
    pub occlusion_map: bool,
    /// Whether the material has a metallic-roughness map.
    pub metallic_roughness_map: bool,
    /// Whether back faces are culled: see [`culls_back_faces`].
    pub cull_back_faces: bool,
}

impl DrawVariant {
    /// Whether its shaders read the environment or the exposure
    /// (`scene_environment()` of fixed_values.glsl): a mirror or glass sees the
    /// environment and scales it by the exposure, a diffuse map laid on unlit
    /// (replace, decal) and emitted light are scaled by it. Only such a variant's
    /// pipeline fixes them, so scenes that differ in their background alone share the
    /// others.
    pub fn reads_environment(&self) -> bool {
        matches!(self.brdf, Brdf::Mirror | Brdf::Glass)
            || (self.diffuse_map
                && matches!(self.blend, TextureBlend::Replace | TextureBlend::Decal))
            || self.emissive
    }

    /// The variant a draw with `material` under a transform whose 3×3 part has
    /// determinant `determinant` needs, of a mesh that `closed` says (when asked) is
    /// closed and faces outwards
    /// ([`crate::scene::Mesh::is_closed_outward`]).
    pub fn new(material: &Material, determinant: f32, closed: impl FnOnce() -> bool) -> Self {
        let diffuse_map = material.diffuse_map.is_some();
        DrawVariant {
            transparent: material.is_transparent(),
            brdf: material.brdf,
            shading: material.shading,
            diffuse_map,
            specular_map: material.specular_map.is_some(),
            blend: if diffuse_map {
                material.blend
            } else {
                TextureBlend::Modulate
            },
            alpha_mode: material.alpha_mode.id(),
            // A normal map bends the normal where the model is evaluated per fragment.
            normal_map: material.normal_map.is_some() && material.shading == Shading::Phong,
            emissive: material.emissive != glam::Vec3::ZERO,
            emissive_map: material.emissive_map.is_some() && material.emissive != glam::Vec3::ZERO,
            occlusion_map: material.occlusion_map.is_some(),
            metallic_roughness_map: material.metallic_roughness_map.is_some(),
            cull_back_faces: culls_back_faces(material, determinant, closed),
        }
    }
}

/// Whether a draw may cull its back faces without changing the picture: the mesh is
/// closed and its triangles face outwards (every back face is then hidden behind a
/// front face of the same mesh, from any eye outside it), the material is opaque (a
/// transparent one shows its far side through its near side) and not marked
/// `double_sided`, and the transform keeps the triangles' winding (a mirroring one
/// turns it round). `closed` is asked last, only where the rest allow culling.
pub fn culls_back_faces(
    material: &Material,
    determinant: f32,
    closed: impl FnOnce() -> bool,
) -> bool {
    !material.double_sided && !material.is_transparent() && determinant > 0.0 && closed()
}

/// A mesh pipeline's whole key, besides the target's format and samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct MeshVariant {
    /// What the scene fixes.
    pub scene: SceneVariant,
    /// What the draw fixes.
    pub draw: DrawVariant,
    /// The material's values, where the pipeline fixes them (`FIXED_MATERIAL`): only
    /// where one material alone draws with this variant in the scene, so that fixing
    /// them adds no pipeline.
    pub fixed_material: Option<FixedMaterial>,
}

impl MeshVariant {
    /// Whether anything samples the material's maps or shows the texture coordinates
    /// (`USES_UV`).
    pub fn uses_uv(&self) -> bool {
        let draw = &self.draw;
        draw.diffuse_map
            || draw.specular_map
            || draw.normal_map
            || draw.emissive_map
            || draw.occlusion_map
            || draw.metallic_roughness_map
            || self.scene.component == Component::Uv
    }

    /// Whether the tangent frame is read (`USES_TANGENT`): by the anisotropic models,
    /// or by a normal map bending the normal within it.
    pub fn uses_tangent(&self) -> bool {
        matches!(self.draw.brdf, Brdf::AnisoGgx | Brdf::Ward) || self.draw.normal_map
    }

    /// Whether the specular light travels apart from the ambient and diffuse light
    /// (`SEPARATE_SPECULAR`): only an albedo map colours the one and not the other.
    pub fn separate_specular(&self) -> bool {
        self.draw.diffuse_map && self.draw.blend == TextureBlend::Albedo
    }

    /// The varyings the variant's fragment shader reads (`VARYING_*` bits), which
    /// choose the pair of mesh shader modules it is built from: one of
    /// [`si::MESH_VARYING_SETS`].
    pub fn varyings(&self) -> u32 {
        let when = |read: bool, varying: u32| if read { varying } else { 0 };
        let uv = when(self.uses_uv(), si::VARYING_UV);
        let specular = self.separate_specular();
        match self.draw.shading {
            Shading::Phong => {
                si::VARYING_WORLD_POSITION
                    | si::VARYING_WORLD_NORMAL
                    | si::VARYING_TO_EYE
                    | uv
                    | when(self.uses_tangent(), si::VARYING_WORLD_TANGENT)
            }
            Shading::Gouraud => {
                si::VARYING_VERTEX_BASE | uv | when(specular, si::VARYING_VERTEX_SPECULAR)
            }
            Shading::Flat => si::VARYING_FACE_BASE | uv | when(specular, si::VARYING_FACE_SPECULAR),
        }
    }

    /// The light slots of the pair of mesh shader modules the variant is built from:
    /// the fewest of [`si::LIGHT_SLOT_BOUNDS`] that hold its lights.
    pub fn light_slots(&self) -> u32 {
        si::light_slots_for(self.scene.light_count)
    }

    /// The specialization constants of `shaders/include/variant.glsl` and, where values
    /// are fixed, of `fixed_values.glsl`.
    pub fn specialization(&self) -> Vec<(u32, u32)> {
        let (scene, draw) = (&self.scene, &self.draw);
        let mut constants = vec![
            (
                si::SPEC_FIXED_LIGHTS,
                u32::from(scene.fixed_lights.is_some()),
            ),
            (
                si::SPEC_FIXED_MATERIAL,
                u32::from(self.fixed_material.is_some()),
            ),
            (si::SPEC_USES_UV, u32::from(self.uses_uv())),
            (si::SPEC_USES_TANGENT, u32::from(self.uses_tangent())),
            (
                si::SPEC_SEPARATE_SPECULAR,
                u32::from(self.separate_specular()),
            ),
            (si::SPEC_MODEL, draw.brdf.id()),
            (si::SPEC_SHADING, draw.shading.id()),
            (si::SPEC_COMPONENT, scene.component.id()),
            (si::SPEC_LIGHT_COUNT, scene.light_count),
            (si::SPEC_LIGHT_KINDS, scene.light_kinds),
            (si::SPEC_SHADOW_MASK, scene.shadow_mask),
            (si::SPEC_ATTENUATION_MASK, scene.attenuation_mask),
            (si::SPEC_TRANSPARENT, u32::from(draw.transparent)),
            (si::SPEC_DIFFUSE_MAP, u32::from(draw.diffuse_map)),
            (si::SPEC_SPECULAR_MAP, u32::from(draw.specular_map)),
            (si::SPEC_BLEND, draw.blend as u32),
            (si::SPEC_ALPHA_MODE, draw.alpha_mode),
            (si::SPEC_NORMAL_MAP, u32::from(draw.normal_map)),
            (si::SPEC_EMISSIVE, u32::from(draw.emissive)),
            (si::SPEC_EMISSIVE_MAP, u32::from(draw.emissive_map)),
            (si::SPEC_OCCLUSION_MAP, u32::from(draw.occlusion_map)),
            (
                si::SPEC_METALLIC_ROUGHNESS_MAP,
                u32::from(draw.metallic_roughness_map),
            ),
            (si::SPEC_BACKGROUND, scene.environment),
            (
                si::SPEC_CLAMP_VERTEX_COLOR,
                u32::from(scene.clamp_vertex_color),
            ),
            (si::SPEC_BACK_FACES_CULLED, u32::from(draw.cull_back_faces)),
        ];
        if let Some(lights) = &scene.fixed_lights {
            // The slots past the lights summed are never read.
            constants.extend(lights.constants(scene.light_count as usize));
        }
        if let Some(material) = &self.fixed_material {
            constants.extend(material.constants());
        }
        if let Some(environment) = &scene.fixed_environment {
            constants.extend(environment.constants());
        }
        constants
    }
}

/// What the background pass draws: `BACKGROUND_SKY`, `_MAP` or `_BACKDROP`.
pub fn background_pass_id(background: &Background, backdrop: bool) -> u32 {
    if backdrop {
        si::BACKGROUND_BACKDROP
    } else {
        environment_id(background)
    }
}

/// The `BACKGROUND_*` of the environment.
pub fn environment_id(background: &Background) -> u32 {
    match background {
        Background::Color(_) => si::BACKGROUND_COLOR,
        Background::Sky(_) => si::BACKGROUND_SKY,
        Background::Map(_) => si::BACKGROUND_MAP,
    }
}

/// The `LIGHT_*` of a light.
pub fn light_kind_id(kind: &LightKind) -> u32 {
    match kind {
        LightKind::Point { .. } => si::LIGHT_POINT,
        LightKind::Directional { .. } => si::LIGHT_DIRECTIONAL,
        LightKind::Spot { .. } => si::LIGHT_SPOT,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn lights_pack_their_kinds_and_shadows() {
        let point = Light::new(LightKind::Point {
            position: Vec3::ONE,
        });
        let spot = Light::new(LightKind::Spot {
            position: Vec3::ONE,
            direction: -Vec3::Y,
            cutoff_degrees: 30.0,
            exponent: 1.0,
        });
        let sun = Light::new(LightKind::Directional {
            direction: -Vec3::Y,
        });
        let v = SceneVariant::new(
            &[point, spot, sun],
            |j| j == 1,
            &Background::Color(Vec3::ZERO),
            Component::All,
            true,
        );
        assert_eq!(v.light_count, 3);
        assert_eq!(
            v.light_kinds,
            si::LIGHT_POINT | si::LIGHT_SPOT << 2 | si::LIGHT_DIRECTIONAL << 4
        );
        assert_eq!(v.shadow_mask, 0b010);
        let many = vec![point; MAX_LIGHTS + 3];
        assert_eq!(
            SceneVariant::new(
                &many,
                |_| true,
                &Background::Color(Vec3::ZERO),
                Component::All,
                false
            )
            .shadow_mask,
            (1 << MAX_LIGHTS) - 1
        );
    }

    /// Every variant a scene can make finds its pair of mesh shaders: its varyings are
    /// one of the compiled sets, and they hold what its specialization says is read.
    #[test]
    fn every_variant_has_a_compiled_set_of_varyings() {
        let scene = SceneVariant::new(
            &[],
            |_| false,
            &Background::Color(Vec3::ZERO),
            Component::All,
            false,
        );
        let mut seen = std::collections::BTreeSet::new();
        for brdf in Brdf::ALL {
            for shading in Shading::ALL {
                for component in Component::ALL {
                    for blend in TextureBlend::ALL {
                        for maps in 0u32..64 {
                            let map = |bit: u32| maps & (1 << bit) != 0;
                            let variant = MeshVariant {
                                scene: SceneVariant { component, ..scene },
                                draw: DrawVariant {
                                    transparent: false,
                                    brdf,
                                    shading,
                                    diffuse_map: map(0),
                                    specular_map: map(1),
                                    blend,
                                    alpha_mode: si::ALPHA_OPAQUE,
                                    normal_map: map(2) && shading == Shading::Phong,
                                    emissive: map(3),
                                    emissive_map: map(3),
                                    occlusion_map: map(4),
                                    metallic_roughness_map: map(5),
                                    cull_back_faces: true,
                                },
                                fixed_material: None,
                            };
                            let varyings = variant.varyings();
                            assert!(
                                si::MESH_VARYING_SETS.contains(&varyings),
                                "{variant:?}: varyings {varyings:#b} not compiled"
                            );
                            let reads = |bit| varyings & bit != 0;
                            assert_eq!(reads(si::VARYING_UV), variant.uses_uv());
                            if shading == Shading::Phong {
                                assert_eq!(
                                    reads(si::VARYING_WORLD_TANGENT),
                                    variant.uses_tangent()
                                );
                            }
                            let specular = si::VARYING_VERTEX_SPECULAR | si::VARYING_FACE_SPECULAR;
                            assert_eq!(
                                reads(specular),
                                shading != Shading::Phong && variant.separate_specular()
                            );
                            seen.insert(varyings);
                        }
                    }
                }
            }
        }
        let compiled: std::collections::BTreeSet<u32> =
            si::MESH_VARYING_SETS.iter().copied().collect();
        assert_eq!(seen, compiled, "a compiled set no variant asks for");
        for &set in si::MESH_VARYING_SETS {
            for &slots in si::LIGHT_SLOT_BOUNDS {
                assert!(crate::shaders::mesh_modules(set, slots).is_some());
            }
        }
    }

    /// Every light count finds a pair of modules with a slot for each of its lights,
    /// and the one with the fewest such slots.
    #[test]
    fn every_light_count_finds_the_fewest_slots_that_hold_it() {
        for lights in 0..=MAX_LIGHTS as u32 + 1 {
            let slots = si::light_slots_for(lights);
            assert!(si::LIGHT_SLOT_BOUNDS.contains(&slots), "{lights} lights");
            assert!(
                slots >= lights.min(MAX_LIGHTS as u32),
                "{lights} lights: {slots}"
            );
            assert!(
                si::LIGHT_SLOT_BOUNDS
                    .iter()
                    .all(|&fewer| fewer >= slots || fewer < lights),
                "{lights} lights: {slots} slots, not the fewest"
            );
        }
        assert_eq!(si::LIGHT_SLOT_BOUNDS.last(), Some(&(MAX_LIGHTS as u32)));
    }
}

//! Changes to a loaded scene, as `shadelab render`'s flags and the gallery's figure
//! lines ask for them: another mesh, recomputed normals, the image's size, samples,
//! exposure and component, every material's model, shading, parameters and texture,
//! shadows and the surroundings. One type, so that every command edits a scene the
//! same way and the library's users can too.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::error::{Result, SceneError};
use super::shapes::SHAPE_NAMES;
use super::{
    Background, Brdf, ColorSpace, Component, EnvironmentMap, Filter, LightKind, Normals,
    ParamValue, Sampling, Scene, Shading, Texture, TextureBlend, TextureMap,
};

/// What to change in a scene; `None` (or `false`, or empty) leaves it as it is.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Overrides {
    /// Draw this instead of the scene's meshes: an OBJ or glTF file, or a shape spec
    /// (`sphere:stacks=16`), as [`Scene::with_mesh_file`] places them.
    pub mesh: Option<String>,
    /// Recompute every mesh's vertex normals this way.
    pub normals: Option<Normals>,
    /// The image's width and height.
    pub size: Option<(u32, u32)>,
    /// Samples per pixel.
    pub msaa: Option<u32>,
    /// Scale of linear radiance before it is stored.
    pub exposure: Option<f32>,
    /// The lighting term or view the picture shows.
    pub component: Option<Component>,
    /// Every material's reflection model.
    pub brdf: Option<Brdf>,
    /// Every material's shading mode.
    pub shading: Option<Shading>,
    /// Parameters set on every material, in order (each must be its model's).
    pub params: Vec<(String, ParamValue)>,
    /// A colour texture (sRGB) on every material.
    pub texture: Option<PathBuf>,
    /// How every material's texture joins the lit colour.
    pub blend: Option<TextureBlend>,
    /// How every material's colour texture is filtered.
    pub texture_filter: Option<Filter>,
    /// Draw the triangles' edges over the picture.
    pub wireframe: bool,
    /// Make every directional and spot light cast shadows.
    pub shadows: bool,
    /// An equirectangular image as the surroundings (background and reflections).
    pub environment: Option<PathBuf>,
    /// An image behind the objects, stretched over the frame.
    pub backdrop: Option<PathBuf>,
}

impl Overrides {
    /// Applies every change to `scene`, in the order the fields are listed, and checks
    /// the result. On an error `scene` may be partly changed.
    pub fn apply(&self, scene: &mut Scene) -> Result<()> {
        if let Some(spec) = &self.mesh {
            let original = std::mem::take(scene);
            *scene = original.with_mesh_file(spec).map_err(|error| match error {
                // Neither a shape nor a file: say what it could have been. Any other
                // error is about the file, and says so itself.
                SceneError::Io { ref path, .. } if path == Path::new(spec) => {
                    SceneError::MeshSpec {
                        spec: spec.clone(),
                        shapes: SHAPE_NAMES.join(", "),
                        error: Box::new(error),
                    }
                }
                error => error,
            })?;
        }
        if let Some(mode) = self.normals {
            for object in &mut scene.objects {
                Arc::make_mut(&mut object.mesh).recompute_normals(mode);
            }
        }
        let image = &mut scene.image;
        if let Some((width, height)) = self.size {
            image.width = width;
            image.height = height;
        }
        if let Some(msaa) = self.msaa {
            image.msaa = msaa;
        }
        if let Some(exposure) = self.exposure {
            image.exposure = exposure;
        }
        if let Some(component) = self.component {
            image.component = component;
        }
        self.apply_to_materials(scene)?;
        self.apply_to_surroundings(scene)?;
        scene.check()
    }

    /// `brdf`, `shading`, `params`, `texture`, `blend` and `texture_filter`, on every
    /// material.
    fn apply_to_materials(&self, scene: &mut Scene) -> Result<()> {
        let texture = match &self.texture {
            Some(file) => Some(Arc::new(Texture::load(file, ColorSpace::Srgb)?)),
            None => None,
        };
        for material in &mut scene.materials {
            if let Some(brdf) = self.brdf {
                material.brdf = brdf;
            }
            if let Some(shading) = self.shading {
                material.shading = shading;
            }
            for (key, value) in &self.params {
                material
                    .set(key, *value)
                    .map_err(|e| SceneError::InvalidSetting(e.0))?;
            }
            if let Some(texture) = &texture {
                material.diffuse_map = Some(TextureMap {
                    texture: Arc::clone(texture),
                    sampling: Sampling::default(),
                });
            }
            if let Some(blend) = self.blend {
                material.blend = blend;
            }
            if let (Some(filter), Some(map)) = (self.texture_filter, material.diffuse_map.as_mut())
            {
                map.sampling.filter = filter;
            }
        }
        Ok(())
    }

    /// `wireframe`, `shadows`, `environment` and `backdrop`.
    fn apply_to_surroundings(&self, scene: &mut Scene) -> Result<()> {
        scene.image.wireframe |= self.wireframe;
        if self.shadows {
            for light in scene.lights.iter_mut().flatten() {
                light.shadows |= !matches!(light.kind, LightKind::Point { .. });
            }
        }
        if let Some(file) = &self.environment {
            let texture = Arc::new(Texture::load(file, ColorSpace::Srgb)?);
            scene.image.background = Background::Map(EnvironmentMap::new(texture, 1.0));
        }
        if let Some(file) = &self.backdrop {
            scene.image.backdrop = Some(Arc::new(Texture::load(file, ColorSpace::Srgb)?));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_overrides_leave_the_scene_as_it_was() {
        let mut scene = Scene::default_scene().unwrap();
        let before = format!("{scene:?}");
        Overrides::default().apply(&mut scene).unwrap();
        assert_eq!(format!("{scene:?}"), before);
    }

    #[test]
    fn each_override_reaches_every_material_and_the_image() {
        let mut scene = Scene::default_scene().unwrap();
        let overrides = Overrides {
            mesh: Some("sphere:stacks=8,slices=8".into()),
            size: Some((64, 48)),
            msaa: Some(1),
            exposure: Some(1.5),
            component: Some(Component::Specular),
            brdf: Some(Brdf::CookTorrance),
            shading: Some(Shading::Gouraud),
            params: vec![("roughness".into(), ParamValue::Scalar(0.25))],
            wireframe: true,
            ..Overrides::default()
        };
        overrides.apply(&mut scene).unwrap();
        let image = &scene.image;
        assert_eq!((image.width, image.height, image.msaa), (64, 48, 1));
        assert_eq!(
            (image.exposure, image.component),
            (1.5, Component::Specular)
        );
        assert!(image.wireframe);
        assert_eq!(scene.objects.len(), 1);
        assert!(!scene.materials.is_empty());
        for m in &scene.materials {
            assert_eq!(
                (m.brdf, m.shading, m.roughness),
                (Brdf::CookTorrance, Shading::Gouraud, 0.25)
            );
        }
    }

    #[test]
    fn a_bad_mesh_is_named_with_the_shapes_there_are() {
        let mut scene = Scene::default_scene().unwrap();
        let overrides = Overrides {
            mesh: Some("no-such-file.obj".into()),
            ..Overrides::default()
        };
        let error = overrides.apply(&mut scene).unwrap_err();
        let message = error.to_string();
        assert!(
            message.starts_with("cannot load mesh `no-such-file.obj`"),
            "{message}"
        );
        assert!(message.contains("torus"), "{message}");
    }

    #[test]
    fn a_parameter_the_model_does_not_take_is_refused() {
        let mut scene = Scene::default_scene().unwrap();
        let overrides = Overrides {
            brdf: Some(Brdf::Lambert),
            params: vec![("roughness".into(), ParamValue::Scalar(0.5))],
            ..Overrides::default()
        };
        let error = overrides.apply(&mut scene).unwrap_err();
        assert!(
            error.to_string().contains("is not a parameter of lambert"),
            "{error}"
        );
    }
}

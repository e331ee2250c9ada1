//! What is rendered: meshes with transforms and materials, lights, a camera and the
//! image settings. Built from a scene file, from a single mesh, or from the embedded
//! default scene.

/// Gives a fieldless enum its names: `ALL`, `name()`, `FromStr` (with an error that
/// lists the names) and `Display`.
macro_rules! named {
    ($type:ident, $what:literal, $($variant:ident => $name:literal),+ $(,)?) => {
        impl $type {
            /// Every value, for parsing and listing.
            pub const ALL: [$type; [$($name),+].len()] = [$($type::$variant),+];

            /// The name in scene files and on the command line.
            pub fn name(self) -> &'static str {
                match self { $($type::$variant => $name),+ }
            }
        }

        impl ::std::str::FromStr for $type {
            type Err = String;

            fn from_str(s: &str) -> std::result::Result<Self, String> {
                $crate::scene::material::by_name(&$type::ALL, $type::name, s, $what)
            }
        }

        impl ::std::fmt::Display for $type {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.write_str(self.name())
            }
        }
    };
}

pub mod camera;
pub mod clusters;
mod crease;
pub mod environment;
pub mod error;
mod file;
pub mod gltf;
pub mod input;
pub mod light;
pub mod material;
pub mod mesh;
mod mtl;
pub mod normals;
pub mod obj;
mod obj_syntax;
pub mod overrides;
pub mod shapes;
pub mod texture;
mod topology;
pub mod vertex_order;

use std::cell::RefCell;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{Mat4, Vec3};

pub use camera::Camera;
pub use environment::{Background, EnvironmentMap, Sky};
pub use error::{InvalidValue, Number, SceneError};

/// The largest coordinate an object may reach in the world, a thousandth of the
/// camera's [`camera::MAX_COORDINATE`]: the camera that frames it stays within that.
pub const MAX_WORLD_COORDINATE: f32 = camera::MAX_COORDINATE / 1000.0;
use file::{MeshFile, MeshPart, MeshRef, Sources};
pub use light::{Attenuation, Light, LightKind, MAX_LIGHTS};
pub use material::{
    AlphaMode, Brdf, Family, Material, NormalMap, OcclusionMap, Param, ParamRange, ParamValue,
    Shading, TextureBlend,
};
pub use mesh::{Aabb, Mesh, MeshError, Vertex};
pub use normals::Normals;
pub use overrides::Overrides;
pub use shapes::Shape;
pub use texture::{ColorSpace, Filter, Sampling, Texture, TextureMap, Wrap};

use error::Result;

/// The scene `shadelab render` draws with no arguments (`assets/scenes/default.toml`).
pub const DEFAULT_SCENE_TOML: &str = include_str!("../../assets/scenes/default.toml");
const DEFAULT_SCENE_NAME: &str = "<embedded default scene>";
/// The Stanford bunny (`assets/bunny.obj`), embedded so the default scene needs no files.
pub const BUNNY_OBJ: &[u8] = include_bytes!("../../assets/bunny.obj");

/// The most pixels of the output image, so a typo cannot ask for terabytes.
pub const MAX_PIXELS: u64 = 1 << 28;

/// What a picture shows: the full lighting, one of its terms, or what the lighting
/// computation receives. The discriminant is the `COMPONENT` specialization constant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
#[repr(u32)]
pub enum Component {
    /// Everything: ambient + diffuse + specular.
    #[default]
    All = crate::shader_interface::COMPONENT_ALL,
    /// ka·La alone.
    Ambient = crate::shader_interface::COMPONENT_AMBIENT,
    /// The diffuse lobe alone (summed over lights).
    Diffuse = crate::shader_interface::COMPONENT_DIFFUSE,
    /// The specular lobe alone (summed over lights; a mirror's reflection).
    Specular = crate::shader_interface::COMPONENT_SPECULAR,
    /// The unit normal the model receives, as 0.5 + 0.5·n (world space).
    Normal = crate::shader_interface::COMPONENT_NORMAL,
    /// View depth from the near (white) to the far plane (black).
    Depth = crate::shader_interface::COMPONENT_DEPTH,
    /// The texture coordinates as (u, v, 0).
    Uv = crate::shader_interface::COMPONENT_UV,
}

named!(Component, "component",
    All => "all",
    Ambient => "ambient",
    Diffuse => "diffuse",
    Specular => "specular",
    Normal => "normal",
    Depth => "depth",
    Uv => "uv",
);

impl Component {
    /// The `COMPONENT` specialization constant.
    pub fn id(self) -> u32 {
        self as u32
    }

    /// True for the views of shader inputs (normal, depth, uv): they show no lighting,
    /// and the background behind them is black.
    pub fn is_debug_view(self) -> bool {
        matches!(self, Component::Normal | Component::Depth | Component::Uv)
    }
}

/// Size, background, antialiasing, exposure and content of the rendered image.
#[derive(Debug, Clone, PartialEq)]
pub struct ImageSettings {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// What is behind the objects, and what mirrors reflect.
    pub background: Background,
    /// Samples per pixel: 1, 2, 4 or 8; capped at what the device supports.
    pub msaa: u32,
    /// Scale applied to linear radiance before it is stored.
    pub exposure: f32,
    /// The full picture, one lighting term, or a debug view.
    pub component: Component,
    /// An image shown behind the objects instead of the environment, stretched over
    /// the frame (mirrors still reflect the environment).
    pub backdrop: Option<Arc<Texture>>,
    /// Whether the triangles' edges are drawn over the picture.
    pub wireframe: bool,
    /// Width and height of each light's shadow map, in texels.
    pub shadow_map_size: u32,
}

impl Default for ImageSettings {
    fn default() -> Self {
        ImageSettings {
            width: 1280,
            height: 720,
            background: Background::Color(Vec3::new(0.02, 0.022, 0.03)),
            msaa: 4,
            exposure: 1.0,
            component: Component::All,
            backdrop: None,
            wireframe: false,
            shadow_map_size: 2048,
        }
    }
}

impl ImageSettings {
    /// Width over height.
    pub fn aspect(&self) -> f32 {
        self.width as f32 / self.height as f32
    }
}

/// A mesh placed in the world with a material.
#[derive(Debug, Clone)]
pub struct SceneObject {
    /// Where the mesh came from, for messages.
    pub name: String,
    /// The mesh, shared between objects that use the same one.
    pub mesh: Arc<Mesh>,
    /// Object-to-world transform.
    pub transform: Mat4,
    /// Index into [`Scene::materials`].
    pub material: usize,
}

impl SceneObject {
    /// The centre of the mesh's bounds in the world (the origin for an empty mesh):
    /// what transparent objects are sorted by, far to near, on the GPU and on the CPU.
    pub fn world_centre(&self) -> Vec3 {
        self.mesh
            .bounds()
            .map_or(Vec3::ZERO, |b| self.transform.transform_point3(b.center()))
    }
}

/// Everything needed to render one image. The default is empty: nothing to draw,
/// default image settings, framing camera, the key light, no ambient light.
#[derive(Debug, Clone, Default)]
pub struct Scene {
    /// Size, background, MSAA, exposure.
    pub image: ImageSettings,
    /// The camera, or `None` to frame all objects from the front.
    pub camera: Option<Camera>,
    /// La, the ambient light.
    pub ambient_light: Vec3,
    /// The lights, or `None` for one key light placed relative to the camera
    /// ([`Light::key_light`]). `Some(vec![])` is a scene lit by ambient light alone.
    pub lights: Option<Vec<Light>>,
    /// The materials objects refer to.
    pub materials: Vec<Material>,
    /// The objects.
    pub objects: Vec<SceneObject>,
}

impl Scene {
    /// The embedded default scene: the lecture's metallic bunny (the Stanford bunny in
    /// gold, Cook-Torrance, per fragment) under three lights, 1280×720.
    pub fn default_scene() -> Result<Scene> {
        let read_mesh = |source: &MeshRef<'_>| match source {
            // The file names the bunny as it lies in the repository, next to scenes/.
            MeshRef::File("../bunny.obj") => Ok(MeshFile::from(vec![MeshPart::unplaced(
                "bunny".into(),
                obj::parse_obj(BUNNY_OBJ, Path::new("bunny.obj"))?,
                None,
            )])),
            other => Err(SceneError::Invalid(format!(
                "the default scene names `{other}`, which is not embedded"
            ))),
        };
        let read_texture = |name: &str, _| -> Result<Arc<Texture>> {
            Err(SceneError::Invalid(format!(
                "the default scene names the image `{name}`, which is not embedded"
            )))
        };
        let sources = Sources {
            read_mesh: &read_mesh,
            read_texture: &read_texture,
        };
        file::parse_scene(DEFAULT_SCENE_TOML, Path::new(DEFAULT_SCENE_NAME), &sources)
    }

    /// Reads a scene file; mesh and image files are found relative to it.
    pub fn load(path: impl AsRef<Path>) -> Result<Scene> {
        let path = path.as_ref();
        let bytes = input::read_file(path, input::MAX_SCENE_FILE_BYTES)
            .map_err(|e| SceneError::io(path, e))?;
        let text = String::from_utf8(bytes)
            .map_err(|_| SceneError::io(path, std::io::Error::other("not UTF-8 text")))?;
        Scene::from_toml(&text, path)
    }

    /// Parses scene-file text as if read from `path`, which names it in errors and
    /// anchors relative mesh and image paths.
    pub fn from_toml(text: &str, path: impl AsRef<Path>) -> Result<Scene> {
        let path = path.as_ref();
        let base = path.parent().unwrap_or(Path::new("."));
        // A file the scene names that cannot be read is the scene file's error too.
        let named_here = |e: SceneError| match e {
            SceneError::Io { path: file, reason } => SceneError::File {
                path: path.to_owned(),
                message: format!("{}: {reason}", file.display()),
            },
            other => other,
        };
        let read_mesh = |source: &MeshRef<'_>| match source {
            MeshRef::File(file) => mesh_parts(&base.join(file)).map_err(named_here),
            MeshRef::Shape(spec) => Ok(MeshFile::from(vec![MeshPart::unplaced(
                spec.to_string(),
                shape_mesh(spec).map_err(|e| match e {
                    SceneError::InvalidSetting(message) => SceneError::File {
                        path: path.to_owned(),
                        message,
                    },
                    other => other,
                })?,
                None,
            )])),
        };
        // A file named twice is loaded once.
        let textures: RefCell<HashMap<(PathBuf, ColorSpace), Arc<Texture>>> = RefCell::default();
        let read_texture = |name: &str, space: ColorSpace| -> Result<Arc<Texture>> {
            let file = base.join(name);
            if let Some(t) = textures.borrow().get(&(file.clone(), space)) {
                return Ok(Arc::clone(t));
            }
            let texture = Arc::new(Texture::load(&file, space).map_err(named_here)?);
            textures
                .borrow_mut()
                .insert((file, space), Arc::clone(&texture));
            Ok(texture)
        };
        let sources = Sources {
            read_mesh: &read_mesh,
            read_texture: &read_texture,
        };
        file::parse_scene(text, path, &sources)
    }

    /// This scene with its objects replaced by what `spec` names: a shape, in the
    /// scene's first material, an OBJ file's objects, in the materials of its MTL
    /// library (the scene's first where it has none), or a glTF file's primitives, in
    /// its materials and placed by its nodes. A glTF file's lights are used when the
    /// scene has none (`lights` is `None`: the key light), its camera when the scene
    /// sets none; otherwise the scene is framed anew unless it sets a camera.
    pub fn with_mesh_file(self, spec: &str) -> Result<Scene> {
        if Shape::parse(spec)
            .map_err(|e| SceneError::InvalidSetting(e.0))?
            .is_some()
        {
            return Ok(self.with_mesh(spec, load_mesh(spec)?));
        }
        let file = mesh_parts(Path::new(spec))?;
        let mut scene = self.with_mesh(spec, Mesh::default());
        scene.objects.clear();
        // Parts that share a material (a glTF file's primitives, whose materials' names
        // are unique in the file) share it here.
        let mut added: HashMap<String, usize> = HashMap::new();
        for part in file.parts {
            let material = match part.material {
                Some(m) => *added.entry(m.name.clone()).or_insert_with(|| {
                    scene.materials.push(m);
                    scene.materials.len() - 1
                }),
                None => 0,
            };
            scene.objects.push(SceneObject {
                name: part.name,
                mesh: part.mesh,
                transform: part.transform,
                material,
            });
        }
        if scene.lights.is_none() && !file.lights.is_empty() {
            scene.lights = Some(file.lights);
        }
        if let (None, Some(camera)) = (scene.camera, file.camera) {
            scene.camera = Some(scene.camera_from_gltf(&camera));
        }
        Ok(scene)
    }

    /// The camera a glTF file places, looking at the scene's middle where its view
    /// passes it, with the far plane from the scene's bounds where the file gives none.
    fn camera_from_gltf(&self, camera: &gltf::GltfCamera) -> Camera {
        camera.camera(self.bounds_or_unit_box().center(), |eye| {
            self.depth_range_from(eye).1
        })
    }

    /// This scene with its objects replaced by `mesh` alone, in the first material,
    /// framed anew unless the scene sets a camera.
    pub fn with_mesh(mut self, name: impl Into<String>, mesh: Mesh) -> Scene {
        if self.materials.is_empty() {
            self.materials.push(Material::default());
        }
        self.objects = vec![SceneObject {
            name: name.into(),
            mesh: Arc::new(mesh),
            transform: Mat4::IDENTITY,
            material: 0,
        }];
        self
    }

    /// The world-space bounding box of every object.
    pub fn bounds(&self) -> Option<Aabb> {
        self.objects
            .iter()
            .filter_map(|o| o.mesh.bounds().map(|b| b.transformed(&o.transform)))
            .reduce(Aabb::union)
    }

    /// [`Scene::bounds`], or the box from −1 to 1 for a scene with nothing in it: what
    /// the camera frames and the shadow maps cover.
    pub fn bounds_or_unit_box(&self) -> Aabb {
        self.bounds().unwrap_or(Aabb {
            min: Vec3::splat(-1.0),
            max: Vec3::splat(1.0),
        })
    }

    /// The camera to render with: the scene's, or one framing every object.
    pub fn resolved_camera(&self) -> Camera {
        self.camera
            .unwrap_or_else(|| Camera::framing(&self.bounds_or_unit_box(), self.image.aspect()))
    }

    /// The lights to render with: the scene's, or the key light for `camera`.
    pub fn resolved_lights(&self, camera: &Camera) -> Vec<Light> {
        match &self.lights {
            Some(lights) => lights.clone(),
            None => vec![Light::key_light(camera)],
        }
    }

    /// Near and far planes that enclose every object seen from `eye`.
    fn depth_range_from(&self, eye: Vec3) -> (f32, f32) {
        match self.bounds() {
            Some(b) => {
                let distance = (b.center() - eye).length();
                let radius = b.radius();
                let far = (distance + radius) * 1.5;
                (((distance - radius) * 0.5).max(far * 1e-4), far)
            }
            None => (0.01, 100.0),
        }
    }

    /// Checks everything the renderer relies on that types cannot express.
    pub fn check(&self) -> Result<()> {
        let invalid = |m: String| Err(SceneError::Invalid(m));
        let ImageSettings {
            width,
            height,
            ref background,
            msaa,
            exposure,
            shadow_map_size,
            ..
        } = self.image;
        if !(16..=8192).contains(&shadow_map_size) {
            return invalid(format!(
                "shadow_map_size must be in 16..=8192, not {shadow_map_size}"
            ));
        }
        if width == 0 || height == 0 {
            return Err(SceneError::ImageSize {
                width,
                height,
                reason: "width and height must be at least 1".into(),
            });
        }
        if u64::from(width) * u64::from(height) > MAX_PIXELS {
            return Err(SceneError::ImageSize {
                width,
                height,
                reason: format!("more than {MAX_PIXELS} pixels"),
            });
        }
        if ![1, 2, 4, 8].contains(&msaa) {
            return invalid(format!("msaa must be 1, 2, 4 or 8, not {msaa}"));
        }
        if !(exposure.is_finite() && exposure > 0.0) {
            return invalid(format!(
                "exposure must be a finite number > 0, not {exposure}"
            ));
        }
        background.check().or_else(|e| invalid(e.0))?;
        if !self.ambient_light.is_finite() || self.ambient_light.min_element() < 0.0 {
            return invalid("ambient must be finite and not negative".into());
        }
        if let Some(camera) = &self.camera {
            camera.check().or_else(|e| invalid(e.0))?;
        }
        if let Some(lights) = &self.lights {
            if lights.len() > MAX_LIGHTS {
                return invalid(format!(
                    "{} lights; at most {MAX_LIGHTS} are supported",
                    lights.len()
                ));
            }
            for (i, light) in lights.iter().enumerate() {
                light
                    .check()
                    .or_else(|m| invalid(format!("light {}: {m}", i + 1)))?;
            }
        }
        for material in &self.materials {
            material.check().or_else(|e| invalid(e.0))?;
        }
        let mut samplings: Vec<(&Arc<Texture>, Sampling)> = Vec::new();
        for map in self
            .materials
            .iter()
            .flat_map(|m| m.maps())
            .filter_map(|(_, map)| map)
        {
            if !samplings
                .iter()
                .any(|(t, s)| Arc::ptr_eq(t, &map.texture) && *s == map.sampling)
            {
                samplings.push((&map.texture, map.sampling));
            }
        }
        if samplings.len() > texture::MAX_TEXTURES {
            return invalid(format!(
                "the materials use {} textures (or samplings of one); at most {} are \
                 supported in one scene",
                samplings.len(),
                texture::MAX_TEXTURES
            ));
        }
        if self.objects.is_empty() {
            return invalid("the scene has no objects".into());
        }
        for object in &self.objects {
            if object.material >= self.materials.len() {
                return invalid(format!(
                    "object `{}` refers to a missing material",
                    object.name
                ));
            }
            if !object.transform.is_finite() || object.transform.determinant() == 0.0 {
                return invalid(format!(
                    "object `{}` has a degenerate transform",
                    object.name
                ));
            }
            object.mesh.validate().map_err(|error| SceneError::Mesh {
                source_name: object.name.clone(),
                error,
            })?;
            let world = object
                .mesh
                .bounds()
                .map(|b| b.transformed(&object.transform));
            let reach = world.map_or(0.0, |b| b.min.abs().max(b.max.abs()).max_element());
            // Finite vertices and a finite transform may still overflow (inf, NaN).
            if reach.is_nan() || reach > MAX_WORLD_COORDINATE {
                return invalid(format!(
                    "object `{}` reaches {} after its transform: objects must stay within \
                     ±{}, so that the camera framing them stays within single precision",
                    object.name,
                    Number::from(reach),
                    Number::from(MAX_WORLD_COORDINATE)
                ));
            }
        }
        Ok(())
    }
}

/// Loads what `--mesh` or a scene's `shape` names: a procedural shape
/// (`sphere:stacks=32`), an OBJ file (all its objects merged, without materials) or a
/// glTF file (every primitive placed by its nodes and merged, without materials).
pub fn load_mesh(spec: &str) -> Result<Mesh> {
    match Shape::parse(spec) {
        Ok(Some(shape)) => Ok(shape.build(spec)?),
        Ok(None) if gltf::is_gltf_path(Path::new(spec)) => {
            Ok(gltf::load_gltf(Path::new(spec))?.merged_mesh())
        }
        Ok(None) => obj::load_obj(&PathBuf::from(spec)),
        Err(e) => Err(SceneError::InvalidSetting(e.0)),
    }
}

/// What a mesh file brings: an OBJ file's objects, each with the material its MTL
/// library gives it; a glTF file's primitives with their materials and placements,
/// and its lights and camera.
fn mesh_parts(file: &Path) -> Result<MeshFile> {
    if gltf::is_gltf_path(file) {
        let model = gltf::load_gltf(file)?;
        return Ok(MeshFile {
            parts: model
                .objects
                .into_iter()
                .map(|object| MeshPart {
                    name: object.name,
                    mesh: object.mesh,
                    transform: object.transform,
                    material: Some(model.materials[object.material].clone()),
                })
                .collect(),
            lights: model.lights,
            camera: model.camera,
        });
    }
    let model = obj::load_obj_model(file)?;
    Ok(MeshFile::from(
        model
            .parts
            .into_iter()
            .map(|part| {
                MeshPart::unplaced(
                    format!("{}/{}", file.display(), part.name),
                    part.mesh,
                    part.material.map(|i| model.materials[i].clone()),
                )
            })
            .collect::<Vec<_>>(),
    ))
}

fn shape_mesh(spec: &str) -> Result<Mesh> {
    match Shape::parse(spec).map_err(|e| SceneError::InvalidSetting(e.0))? {
        Some(shape) => Ok(shape.build(spec)?),
        None => Err(SceneError::InvalidSetting(format!(
            "unknown shape `{spec}`; shapes are: {}",
            shapes::SHAPE_NAMES.join(", ")
        ))),
    }
}

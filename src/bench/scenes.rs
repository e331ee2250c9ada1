//! The benchmark's scenes, named and configured as vkmark's are:
//! `NAME[:KEY=VALUE]...`, e.g. `shading:shading=gouraud:brdf=cook-torrance`; and a
//! user's scene file, `scene:FILE.toml[:KEY=VALUE]...` (`--scene FILE.toml`).

use std::fmt;
use std::path::PathBuf;
use std::str::FromStr;
use std::sync::Arc;
use std::time::Duration;

use glam::{Mat4, Vec3};

use crate::error::{Error, Result};
use crate::scene::{
    Background, Brdf, Camera, ColorSpace, Filter, Light, LightKind, Material, Overrides, Sampling,
    Scene, SceneObject, Shading, Shape, Sky, Texture, TextureBlend, TextureMap, Wrap,
};

/// A scene name with its options, as written on the command line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SceneSpec {
    /// Which scene.
    pub name: String,
    /// `KEY=VALUE` options in the order given.
    pub options: Vec<(String, String)>,
    /// The scene file of the `scene` scene (none for the others).
    pub file: Option<PathBuf>,
}

/// The name of the scene that measures a user's scene file.
pub const SCENE_FILE: &str = "scene";

impl FromStr for SceneSpec {
    type Err = Error;

    /// `NAME[:KEY=VALUE]...`, or `scene:FILE.toml[:KEY=VALUE]...`.
    fn from_str(text: &str) -> Result<Self> {
        if let Some(file) = text
            .strip_prefix(SCENE_FILE)
            .and_then(|t| t.strip_prefix(':'))
        {
            return SceneSpec::scene_file(file);
        }
        let (name, parts) = crate::spec::split(text)?;
        let name = name.to_owned();
        let kind = kind(&name)?;
        if kind.name == SCENE_FILE {
            return Err(Error::InvalidSetting(format!(
                "`{text}`: the scene `{SCENE_FILE}` needs a file: scene:FILE.toml, or --scene FILE.toml"
            )));
        }
        let mut options = Vec::new();
        for (key, value) in parts {
            check_option(kind, key)?;
            options.push((key.to_owned(), value.to_owned()));
        }
        Ok(SceneSpec {
            name,
            options,
            file: None,
        })
    }
}

/// Refuses an option the scene `kind` does not take, naming those it does.
fn check_option(kind: &SceneKind, key: &str) -> Result<()> {
    if kind.options.iter().chain(COMMON).any(|o| o.key == key) {
        return Ok(());
    }
    Err(Error::InvalidSetting(format!(
        "scene `{}` has no option `{key}`; it takes {}",
        kind.name,
        kind.options
            .iter()
            .chain(COMMON)
            .map(|o| o.key)
            .collect::<Vec<_>>()
            .join(", ")
    )))
}

impl fmt::Display for SceneSpec {
    /// The spec as it parses back: `name:key=value:...`, or `scene:FILE:key=value:...`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name)?;
        if let Some(file) = &self.file {
            write!(f, ":{}", file.display())?;
        }
        for (key, value) in &self.options {
            write!(f, ":{key}={value}")?;
        }
        Ok(())
    }
}

impl SceneSpec {
    /// `FILE.toml[:KEY=VALUE]...`, what `--scene` takes: a scene file and the options
    /// of the `scene` scene. The options are the trailing `:KEY=VALUE` parts; the file
    /// is everything before them, so a path may itself hold a colon.
    pub fn scene_file(text: &str) -> Result<Self> {
        let kind = kind(SCENE_FILE)?;
        let mut file = text;
        let mut options = Vec::new();
        while let Some((head, part)) = file.rsplit_once(':') {
            // A path's last part holds no `=`, or a `/` after it: `dir:x/a=b.toml`.
            let Some((key, value)) = part.split_once('=').filter(|_| !part.contains('/')) else {
                break;
            };
            let key = key.trim();
            check_option(kind, key)?;
            if options.iter().any(|(k, _)| k == key) {
                return Err(crate::spec::SpecError::GivenTwice {
                    key: key.to_owned(),
                    spec: text.to_owned(),
                }
                .into());
            }
            options.push((key.to_owned(), value.trim().to_owned()));
            file = head;
        }
        options.reverse();
        let file = file.trim();
        if file.is_empty() {
            return Err(Error::InvalidSetting(format!(
                "`{text}` names no scene file; write FILE.toml[:orbit=false][:frames=N]"
            )));
        }
        Ok(SceneSpec {
            name: SCENE_FILE.to_owned(),
            options,
            file: Some(PathBuf::from(file)),
        })
    }

    fn option(&self, key: &str) -> Option<&str> {
        // Each key is there once: both parsers refuse a second.
        self.options
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    fn parsed<T: FromStr>(&self, key: &str, default: T) -> Result<T>
    where
        T::Err: fmt::Display,
    {
        match self.option(key) {
            None => Ok(default),
            Some(v) => v
                .parse()
                .map_err(|e| Error::InvalidSetting(format!("{self}: option `{key}={v}`: {e}"))),
        }
    }

    /// The scene's own `duration` (seconds), if set.
    pub fn duration(&self) -> Result<Option<Duration>> {
        self.option("duration")
            .map(|v| {
                v.parse::<f64>()
                    .ok()
                    .filter(|s| *s > 0.0)
                    .and_then(|s| Duration::try_from_secs_f64(s).ok())
                    .ok_or_else(|| {
                        Error::InvalidSetting(format!("{self}: duration must be seconds > 0"))
                    })
            })
            .transpose()
    }

    /// The scene's own `frames`, if set.
    pub fn frames(&self) -> Result<Option<u32>> {
        self.option("frames")
            .map(|v| {
                v.parse::<u32>().ok().filter(|&n| n > 0).ok_or_else(|| {
                    Error::InvalidSetting(format!("{self}: frames must be a whole number > 0"))
                })
            })
            .transpose()
    }
}

/// One option of a scene.
#[derive(Debug, Clone, Copy)]
pub struct SceneOption {
    /// Its key.
    pub key: &'static str,
    /// Its value when not given.
    pub default: &'static str,
    /// What it changes.
    pub meaning: &'static str,
}

/// A scene of the benchmark.
#[derive(Debug, Clone, Copy)]
pub struct SceneKind {
    /// Its name.
    pub name: &'static str,
    /// What it measures.
    pub summary: &'static str,
    /// Its options.
    pub options: &'static [SceneOption],
}

const fn opt(key: &'static str, default: &'static str, meaning: &'static str) -> SceneOption {
    SceneOption {
        key,
        default,
        meaning,
    }
}

/// Options every scene takes.
pub const COMMON: &[SceneOption] = &[
    opt("duration", "--duration", "seconds to measure this scene"),
    opt(
        "frames",
        "--frames",
        "frames to measure (instead of a duration)",
    ),
];

/// Every scene, in the order `--list-scenes` shows them.
pub const SCENES: &[SceneKind] = &[
    SceneKind {
        name: "shading",
        summary: "the default mesh (or --mesh) under the default scene's three lights, one model and shading mode",
        options: &[
            opt("shading", "phong", "flat, gouraud or phong"),
            opt(
                "brdf",
                "blinn-phong",
                "any reflection model of `shadelab render --brdf list`",
            ),
        ],
    },
    SceneKind {
        name: "vertex",
        summary: "vertex throughput: a finely tessellated sphere in a small viewport",
        options: &[
            opt(
                "triangles",
                "1000000",
                "triangles of the sphere (k and M suffixes allowed)",
            ),
            opt("viewport", "256x256", "image size, instead of --size"),
            opt("shading", "gouraud", "flat, gouraud or phong"),
            opt("brdf", "blinn-phong", "reflection model"),
        ],
    },
    SceneKind {
        name: "fragment",
        summary: "fragment throughput: full-screen squares of a few triangles each",
        options: &[
            opt(
                "layers",
                "1",
                "squares drawn over each other, farthest first (overdraw)",
            ),
            opt("shading", "phong", "flat, gouraud or phong"),
            opt("brdf", "blinn-phong", "reflection model"),
        ],
    },
    SceneKind {
        name: "texture",
        summary: "texture sampling: a checkered floor seen at a grazing angle, filling the view",
        options: &[
            opt("filter", "trilinear", "nearest, linear or trilinear"),
            opt("anisotropy", "1", "maximum anisotropy, 1 (off) to 16"),
        ],
    },
    SceneKind {
        name: "shadows",
        summary: "shadow mapping: the default mesh on a floor under shadow-casting lights",
        options: &[
            opt(
                "lights",
                "1",
                "shadow-casting lights, 1 to 8 (directional and spot in turn)",
            ),
            opt("map", "2048", "shadow map size in texels"),
        ],
    },
    SceneKind {
        name: "offscreen",
        summary: "offscreen output: the default scene rendered only, read back, or read back and written as PNG files",
        options: &[opt(
            "output",
            "readback",
            "none (render only), readback (copy to the host), or png (and encode to files on worker threads)",
        )],
    },
    SceneKind {
        name: SCENE_FILE,
        summary: "a scene file, `--scene FILE.toml[:orbit=false]` (or -b scene:FILE.toml), at its own size and MSAA unless -s or --msaa is given; not in the default suite",
        options: &[opt(
            "orbit",
            "true",
            "whether the camera steps round the scene (false: the file's view, still)",
        )],
    },
    SceneKind {
        name: "sphere-blinn",
        summary: "the wgpu-offscreen peer's exact workload: a 224x224 UV sphere, one point light, classic Blinn-Phong, black background, no MSAA, still camera; not in the default suite",
        options: &[
            opt(
                "shading",
                "phong",
                "phong (per fragment) or gouraud (per vertex)",
            ),
            opt(
                "output",
                "none",
                "none (render only) or readback (copy each frame to the host)",
            ),
            opt("stacks", "224", "bands of latitude, 2 to 4096"),
            opt("slices", "224", "segments of longitude, 3 to 4096"),
        ],
    },
];

/// Scenes that run only when named: a user's file, and a peer's workload. The default
/// suite leaves them out so that its score stays comparable from run to run.
pub const NOT_IN_SUITE: &[&str] = &[SCENE_FILE, "sphere-blinn"];

fn kind(name: &str) -> Result<&'static SceneKind> {
    SCENES.iter().find(|k| k.name == name).ok_or_else(|| {
        Error::InvalidSetting(format!(
            "no benchmark scene `{name}`; there are {} (--list-scenes)",
            SCENES.iter().map(|k| k.name).collect::<Vec<_>>().join(", ")
        ))
    })
}

/// The default suite: every shading mode × model on the default mesh, then one run of
/// each other scene, with the texture filters and output modes side by side.
pub fn default_suite() -> Vec<SceneSpec> {
    let mut suite: Vec<String> = Vec::new();
    for shading in Shading::ALL {
        for brdf in Brdf::ALL {
            suite.push(format!("shading:shading={shading}:brdf={brdf}"));
        }
    }
    suite.extend(
        [
            "vertex",
            "fragment",
            "fragment:layers=4",
            "texture:filter=nearest",
            "texture:filter=linear",
            "texture:filter=trilinear",
            "texture:filter=trilinear:anisotropy=16",
            "shadows:lights=1",
            "shadows:lights=4",
            "offscreen:output=none",
            "offscreen:output=readback",
            "offscreen:output=png",
        ]
        .map(String::from),
    );
    suite
        .iter()
        .map(|s| s.parse().expect("the suite's specs parse"))
        .collect()
}

/// What the frame loop does with each frame of a scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Output {
    /// Nothing: the picture stays on the GPU.
    None,
    /// Copied into host memory.
    Readback,
    /// Copied back and written as PNG files by encoder threads.
    Png,
}

/// A benchmark scene made concrete.
#[derive(Debug, Clone)]
pub struct BuiltScene {
    /// What is drawn.
    pub scene: Scene,
    /// What happens to each frame.
    pub output: Output,
    /// Whether the camera circles the scene from frame to frame (objects seen from
    /// all round); views built for one direction (full-screen layers, a floor at a
    /// grazing angle) keep it still.
    pub orbit: bool,
}

/// What scenes are built from: the benchmark's mesh scene (the default scene, or the
/// default scene with `--mesh`), the image size and the samples per pixel.
#[derive(Debug, Clone)]
pub struct SceneInputs {
    /// The scene of the `shading`, `shadows` and `offscreen` scenes.
    pub base: Scene,
    /// Image width and height.
    pub size: (u32, u32),
    /// Samples per pixel.
    pub msaa: u32,
    /// Whether `size` was asked for (`-s`) rather than the default: a scene file keeps
    /// its own size unless it was.
    pub size_given: bool,
    /// Whether `msaa` was asked for (`--msaa`) rather than the default: a scene file
    /// keeps its own samples per pixel, and `sphere-blinn` the peer's one, unless it was.
    pub msaa_given: bool,
}

impl SceneInputs {
    /// Inputs of `base` at `size` and `msaa`, neither of them asked for.
    pub fn new(base: Scene, size: (u32, u32), msaa: u32) -> SceneInputs {
        SceneInputs {
            base,
            size,
            msaa,
            size_given: false,
            msaa_given: false,
        }
    }
}

/// Builds the scene `spec` describes.
pub fn build(spec: &SceneSpec, inputs: &SceneInputs) -> Result<BuiltScene> {
    let shading = |default: Shading| spec.parsed("shading", default);
    let brdf = || spec.parsed("brdf", Brdf::BlinnPhong);
    let mut output = Output::None;
    let mut scene = match spec.name.as_str() {
        "shading" => {
            let mut scene = inputs.base.clone();
            Overrides {
                brdf: Some(brdf()?),
                shading: Some(shading(Shading::Phong)?),
                ..Overrides::default()
            }
            .apply(&mut scene)?;
            scene
        }
        "vertex" => {
            let triangles = parse_count(spec.option("triangles").unwrap_or("1000000"))
                .map_err(|e| Error::InvalidSetting(format!("{spec}: {e}")))?;
            check_vertex_triangles(triangles)
                .map_err(|e| Error::InvalidSetting(format!("{spec}: {e}")))?;
            let mut scene = sphere_of(triangles, brdf()?, shading(Shading::Gouraud)?)?;
            let (w, h) = match spec.option("viewport") {
                Some(v) => {
                    parse_size(v).map_err(|e| Error::InvalidSetting(format!("{spec}: {e}")))?
                }
                None => (256, 256),
            };
            scene.image.width = w;
            scene.image.height = h;
            return finish(scene, inputs.msaa, Output::None, true);
        }
        "fragment" => {
            let layers: u32 = spec.parsed("layers", 1)?;
            if !(1..=64).contains(&layers) {
                return Err(Error::InvalidSetting(format!(
                    "{spec}: layers must be 1 to 64"
                )));
            }
            full_screen_layers(layers, brdf()?, shading(Shading::Phong)?)
        }
        "texture" => {
            let filter: Filter = spec.parsed("filter", Filter::Trilinear)?;
            let anisotropy: f32 = spec.parsed("anisotropy", 1.0)?;
            if !(1.0..=16.0).contains(&anisotropy) {
                return Err(Error::InvalidSetting(format!(
                    "{spec}: anisotropy must be 1 to 16"
                )));
            }
            textured_floor(filter, anisotropy)?
        }
        "shadows" => {
            let lights: usize = spec.parsed("lights", 1)?;
            let map: u32 = spec.parsed("map", 2048)?;
            if !(1..=8).contains(&lights) {
                return Err(Error::InvalidSetting(format!(
                    "{spec}: lights must be 1 to 8"
                )));
            }
            let mut scene = shadowed(&inputs.base, lights);
            scene.image.shadow_map_size = map;
            scene
        }
        SCENE_FILE => {
            let file = spec.file.as_ref().ok_or_else(|| {
                Error::InvalidSetting(format!("{spec}: the scene `{SCENE_FILE}` needs a file"))
            })?;
            let mut scene = Scene::load(file)?;
            if inputs.size_given {
                (scene.image.width, scene.image.height) = inputs.size;
            }
            let msaa = if inputs.msaa_given {
                inputs.msaa
            } else {
                scene.image.msaa
            };
            let orbit = spec.parsed("orbit", true)?;
            return finish(scene, msaa, Output::None, orbit);
        }
        "sphere-blinn" => {
            let output = match spec.option("output").unwrap_or("none") {
                "none" => Output::None,
                "readback" => Output::Readback,
                other => {
                    return Err(Error::InvalidSetting(format!(
                        "{spec}: output `{other}` is none or readback"
                    )));
                }
            };
            let shading = shading(Shading::Phong)?;
            if shading == Shading::Flat {
                return Err(Error::InvalidSetting(format!(
                    "{spec}: the peer shades phong or gouraud"
                )));
            }
            let (stacks, slices) = (spec.parsed("stacks", 224)?, spec.parsed("slices", 224)?);
            if !(2..=4096).contains(&stacks) || !(3..=4096).contains(&slices) {
                return Err(Error::InvalidSetting(format!(
                    "{spec}: stacks must be 2 to 4096 and slices 3 to 4096"
                )));
            }
            // The peer's sphere has Shape::Sphere's counts of vertices and triangles.
            crate::memory::reserve(
                || format!("the sphere of `{spec}`"),
                Shape::Sphere { stacks, slices }.bytes(),
            )?;
            let mut scene = sphere_blinn(stacks, slices, shading);
            scene.image.width = inputs.size.0;
            scene.image.height = inputs.size.1;
            // The peer draws without MSAA; --msaa, when given, is obeyed (and the
            // workload is then no longer the peer's).
            let msaa = if inputs.msaa_given { inputs.msaa } else { 1 };
            return finish(scene, msaa, output, false);
        }
        "offscreen" => {
            output = match spec.option("output").unwrap_or("readback") {
                "none" => Output::None,
                "readback" => Output::Readback,
                "png" => Output::Png,
                other => {
                    return Err(Error::InvalidSetting(format!(
                        "{spec}: output `{other}` is none, readback or png"
                    )));
                }
            };
            inputs.base.clone()
        }
        // SceneSpec::from_str accepts known names only; a spec made by hand may not.
        other => {
            return Err(Error::InvalidSetting(format!(
                "`{other}` is no benchmark scene; `shadelab bench --list-scenes` shows them"
            )));
        }
    };
    scene.image.width = inputs.size.0;
    scene.image.height = inputs.size.1;
    let orbit = !matches!(spec.name.as_str(), "fragment" | "texture");
    finish(scene, inputs.msaa, output, orbit)
}

fn finish(mut scene: Scene, msaa: u32, output: Output, orbit: bool) -> Result<BuiltScene> {
    scene.image.msaa = msaa;
    // The orbit needs a fixed camera: the framing of the scene as it is.
    scene.camera = Some(scene.resolved_camera());
    scene.check()?;
    Ok(BuiltScene {
        scene,
        output,
        orbit,
    })
}

/// `1000`, `1k`, `1.5M`.
pub fn parse_count(text: &str) -> std::result::Result<u64, String> {
    let t = text.trim();
    let (number, scale) = match t.chars().last() {
        Some('k' | 'K') => (&t[..t.len() - 1], 1e3),
        Some('m' | 'M') => (&t[..t.len() - 1], 1e6),
        _ => (t, 1.0),
    };
    let value: f64 = number
        .parse()
        .map_err(|_| format!("`{text}` is not a count such as 5000, 20k or 1M"))?;
    let count = (value * scale).round();
    if !(1.0..=1e9).contains(&count) {
        return Err(format!("`{text}` must be between 1 and 1e9"));
    }
    Ok(count as u64)
}

fn parse_size(text: &str) -> std::result::Result<(u32, u32), String> {
    let bad = || format!("`{text}` is not WIDTHxHEIGHT, e.g. 256x256");
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h): (u32, u32) = (w.parse().map_err(|_| bad())?, h.parse().map_err(|_| bad())?);
    if w == 0 || h == 0 {
        return Err(bad());
    }
    Ok((w, h))
}

/// A plain material of `brdf`, evaluated as `shading` says.
fn plain(brdf: Brdf, shading: Shading) -> Material {
    Material {
        shading,
        ..Material::new(brdf.name(), brdf)
    }
}

/// Three lights as the default scene has: warm key, cool fill, directional rim.
fn three_lights() -> Vec<Light> {
    vec![
        Light {
            color: Vec3::new(1.0, 0.96, 0.9),
            intensity: 2.2,
            ..Light::new(LightKind::Point {
                position: Vec3::new(9.0, 14.0, 16.0),
            })
        },
        Light {
            color: Vec3::new(0.55, 0.65, 0.9),
            intensity: 0.9,
            ..Light::new(LightKind::Point {
                position: Vec3::new(-14.0, 5.0, 9.0),
            })
        },
        Light {
            intensity: 1.2,
            ..Light::new(LightKind::Directional {
                direction: Vec3::new(0.3, -0.6, 1.0),
            })
        },
    ]
}

fn object(name: &str, mesh: crate::scene::Mesh, transform: Mat4, material: usize) -> SceneObject {
    SceneObject {
        name: name.into(),
        mesh: Arc::new(mesh),
        transform,
        material,
    }
}

/// The stacks of the `vertex` scene's sphere: 2 to 4096 (its shape's limit).
const MIN_STACKS: u64 = 2;
const MAX_STACKS: u64 = 4096;

/// Whether the `vertex` scene's sphere can have about `triangles` triangles; the
/// range it can have when not. Measured as asked or not at all: a clamped count
/// would be mislabelled.
pub(crate) fn check_vertex_triangles(triangles: u64) -> std::result::Result<(), String> {
    if (MIN_STACKS..=MAX_STACKS).contains(&sphere_stacks(triangles)) {
        return Ok(());
    }
    Err(format!(
        "the sphere of the vertex scene has {} to {} triangles, not {triangles}",
        4 * MIN_STACKS * MIN_STACKS,
        4 * MAX_STACKS * MAX_STACKS
    ))
}

/// The stacks of a UV sphere of about `triangles` triangles (2·stacks·slices, with
/// slices = 2·stacks), before any limit.
fn sphere_stacks(triangles: u64) -> u64 {
    (triangles as f64 / 4.0).sqrt().round() as u64
}

/// A UV sphere of about `triangles` triangles: 2·stacks·slices with slices = 2·stacks.
/// Refused up front where the machine's memory (or `--max-memory`) cannot hold it.
fn sphere_of(triangles: u64, brdf: Brdf, shading: Shading) -> Result<Scene> {
    let stacks = sphere_stacks(triangles).clamp(MIN_STACKS, MAX_STACKS) as u32;
    let shape = Shape::Sphere {
        stacks,
        slices: 2 * stacks,
    };
    crate::memory::reserve(
        || format!("the sphere of `vertex:triangles={triangles}`"),
        shape.bytes(),
    )?;
    let mesh = shape.mesh();
    Ok(Scene {
        materials: vec![plain(brdf, shading)],
        objects: vec![object("sphere", mesh, Mat4::IDENTITY, 0)],
        lights: Some(three_lights()),
        ambient_light: Vec3::splat(0.05),
        ..Scene::default()
    })
}

/// The workload of the wgpu-offscreen peer (its README, "Workload (exact)"): the UV
/// sphere of [`peer_uv_sphere`] at the origin seen from (0, 0, 3) with a 45° vertical
/// field of view, near 0.1 and far 100; one white point light at (2, 2, 3) with no
/// attenuation; classic Blinn-Phong with kd = (0.8, 0.3, 0.2), ks = 0.5, p = 64 and
/// ambient La = 0.05 reflected with ka = kd (the peer computes La·kd); black behind.
pub fn sphere_blinn(stacks: u32, slices: u32, shading: Shading) -> Scene {
    let kd = Vec3::new(0.8, 0.3, 0.2);
    let material = Material {
        shading,
        ambient: kd,
        diffuse: kd,
        specular: Vec3::splat(0.5),
        shininess: 64.0,
        ..Material::new("peer", Brdf::BlinnPhong)
    };
    let mut scene = Scene {
        camera: Some(Camera {
            position: Vec3::new(0.0, 0.0, 3.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y_degrees: 45.0,
            near: 0.1,
            far: 100.0,
        }),
        materials: vec![material],
        objects: vec![object(
            "sphere",
            peer_uv_sphere(stacks, slices),
            Mat4::IDENTITY,
            0,
        )],
        lights: Some(vec![Light::new(LightKind::Point {
            position: Vec3::new(2.0, 2.0, 3.0),
        })]),
        ambient_light: Vec3::splat(0.05),
        ..Scene::default()
    };
    scene.image.background = Background::Color(Vec3::ZERO);
    scene.image.msaa = 1;
    scene
}

/// The peer's UV sphere, vertex for vertex and triangle for triangle (its
/// `uv_sphere`): vertex (i, j) for i in 0..=stacks, j in 0..=slices at θ = π·i/stacks,
/// φ = 2π·j/slices, position = normal = (sin θ cos φ, cos θ, −sin θ sin φ), computed in
/// f64 and rounded to f32 as the peer does, the seam column kept twice; quad (i, j)
/// with a = (i, j), b = (i+1, j), c = (i+1, j+1), d = (i, j+1) gives (a, b, d) unless
/// i = 0 and (b, c, d) unless i = stacks − 1: 2·slices·(stacks − 1) triangles,
/// counter-clockwise seen from outside. It is not `Shape::Sphere`, whose longitude
/// starts a quarter turn round and whose quads are split along the other diagonal.
/// Texture coordinates are (j/slices, i/stacks) and tangents point along increasing φ:
/// the peer has neither, and neither changes what Blinn-Phong computes (shadelab's
/// vertex carries them all the same). The peer asks for stacks ≥ 2 and slices ≥ 3.
pub fn peer_uv_sphere(stacks: u32, slices: u32) -> crate::scene::Mesh {
    use std::f64::consts::PI;
    let mut vertices = Vec::with_capacity(((stacks + 1) * (slices + 1)) as usize);
    for i in 0..=stacks {
        let theta = PI * f64::from(i) / f64::from(stacks);
        for j in 0..=slices {
            let phi = 2.0 * PI * f64::from(j) / f64::from(slices);
            let p = [
                (theta.sin() * phi.cos()) as f32,
                theta.cos() as f32,
                (-theta.sin() * phi.sin()) as f32,
            ];
            vertices.push(crate::scene::Vertex {
                position: p,
                normal: p,
                uv: [
                    (f64::from(j) / f64::from(slices)) as f32,
                    (f64::from(i) / f64::from(stacks)) as f32,
                ],
                // ∂p/∂φ normalised; v grows southwards, against n × t: handedness −1.
                tangent: [-phi.sin() as f32, 0.0, -phi.cos() as f32, -1.0],
            });
        }
    }
    let row = slices + 1;
    let mut indices = Vec::with_capacity((6 * slices * stacks.saturating_sub(1)) as usize);
    for i in 0..stacks {
        for j in 0..slices {
            let (a, b, c, d) = (
                i * row + j,
                (i + 1) * row + j,
                (i + 1) * row + j + 1,
                i * row + j + 1,
            );
            if i != 0 {
                indices.extend_from_slice(&[a, b, d]);
            }
            if i != stacks - 1 {
                indices.extend_from_slice(&[b, c, d]);
            }
        }
    }
    crate::scene::Mesh { vertices, indices }
}

/// `layers` squares facing the camera, each filling the whole view, farthest first so
/// each is shaded in full (no early depth rejection).
fn full_screen_layers(layers: u32, brdf: Brdf, shading: Shading) -> Scene {
    let camera = Camera {
        position: Vec3::new(0.0, 0.0, 2.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        fov_y_degrees: 60.0,
        near: 0.1,
        far: 100.0,
    };
    let objects = (0..layers)
        .map(|i| {
            // Layer i at z = −i·0.1, scaled so it still covers the view there.
            let z = -((layers - 1 - i) as f32) * 0.1;
            let scale = (2.0 - z) / 2.0;
            let mesh = Shape::Plane {
                size: 6.0,
                segments: 2,
            }
            .mesh();
            let transform = Mat4::from_translation(Vec3::new(0.0, 0.0, z))
                * Mat4::from_scale(Vec3::splat(scale))
                * Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2);
            object("square", mesh, transform, 0)
        })
        .collect();
    Scene {
        camera: Some(camera),
        materials: vec![plain(brdf, shading)],
        objects,
        lights: Some(three_lights()),
        ambient_light: Vec3::splat(0.05),
        ..Scene::default()
    }
}

/// A 1024² checker repeated 32 times across a large floor seen at a grazing angle,
/// under a sky: every texture level from the finest to the coarsest is sampled.
fn textured_floor(filter: Filter, anisotropy: f32) -> Result<Scene> {
    let size = 1024u32;
    let mut texels = Vec::with_capacity((size * size * 4) as usize);
    for y in 0..size {
        for x in 0..size {
            let v = if ((x / 64) + (y / 64)) % 2 == 0 {
                230
            } else {
                40
            };
            texels.extend_from_slice(&[v, v, v, 255]);
        }
    }
    let texture = Arc::new(Texture::from_rgba8(
        "bench checker",
        size,
        size,
        texels,
        ColorSpace::Srgb,
    )?);
    let mut mesh = Shape::Plane {
        size: 200.0,
        segments: 8,
    }
    .mesh();
    for v in &mut mesh.vertices {
        v.uv = [v.uv[0] * 32.0, v.uv[1] * 32.0];
    }
    let material = Material {
        diffuse_map: Some(TextureMap {
            texture,
            sampling: Sampling {
                filter,
                wrap: Wrap::Repeat,
                anisotropy,
            },
        }),
        blend: TextureBlend::Albedo,
        ..plain(Brdf::Lambert, Shading::Phong)
    };
    let mut scene = Scene {
        camera: Some(Camera {
            position: Vec3::new(0.0, 1.0, 0.0),
            target: Vec3::new(0.0, 0.6, -10.0),
            up: Vec3::Y,
            fov_y_degrees: 60.0,
            near: 0.05,
            far: 300.0,
        }),
        materials: vec![material],
        objects: vec![object("floor", mesh, Mat4::IDENTITY, 0)],
        lights: Some(three_lights()),
        ambient_light: Vec3::splat(0.1),
        ..Scene::default()
    };
    scene.image.background = Background::Sky(Sky::default());
    Ok(scene)
}

/// `base`'s meshes standing on a floor under `lights` shadow-casting lights, from
/// different sides, directional and spot in turn.
fn shadowed(base: &Scene, lights: usize) -> Scene {
    let mut scene = base.clone();
    let bounds = scene.bounds_or_unit_box();
    let (centre, radius) = (bounds.center(), bounds.radius().max(1e-3));
    let floor_material = scene.materials.len();
    scene.materials.push(plain(Brdf::Lambert, Shading::Phong));
    let floor = Shape::Plane {
        size: 8.0 * radius,
        segments: 1,
    }
    .mesh();
    scene.objects.push(object(
        "floor",
        floor,
        Mat4::from_translation(Vec3::new(centre.x, bounds.min.y, centre.z)),
        floor_material,
    ));
    scene.lights = Some(
        (0..lights)
            .map(|i| {
                let angle = i as f32 / lights as f32 * std::f32::consts::TAU;
                let from = Vec3::new(angle.cos(), 1.6, angle.sin()).normalize();
                let kind = if i % 2 == 0 {
                    LightKind::Directional { direction: -from }
                } else {
                    LightKind::Spot {
                        position: centre + from * 4.0 * radius,
                        direction: -from,
                        cutoff_degrees: 30.0,
                        exponent: 2.0,
                    }
                };
                Light {
                    intensity: 1.5 / lights as f32,
                    shadows: true,
                    ..Light::new(kind)
                }
            })
            .collect(),
    );
    scene.camera = None;
    scene
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn specs_parse_and_print_back() {
        let spec: SceneSpec = "shading:shading=gouraud:brdf=cook-torrance"
            .parse()
            .unwrap();
        assert_eq!(spec.name, "shading");
        assert_eq!(
            spec.to_string(),
            "shading:shading=gouraud:brdf=cook-torrance"
        );
        assert!("nosuch".parse::<SceneSpec>().is_err());
        let e = "shading:colour=red"
            .parse::<SceneSpec>()
            .unwrap_err()
            .to_string();
        assert!(e.contains("colour") && e.contains("brdf"), "{e}");
        assert!("shading:phong".parse::<SceneSpec>().is_err());
        let timed: SceneSpec = "fragment:duration=0.5:frames=9".parse().unwrap();
        assert_eq!(timed.duration().unwrap(), Some(Duration::from_millis(500)));
        assert_eq!(timed.frames().unwrap(), Some(9));
    }

    #[test]
    fn counts_take_suffixes() {
        assert_eq!(parse_count("1k"), Ok(1000));
        assert_eq!(parse_count("1.5M"), Ok(1_500_000));
        assert_eq!(parse_count("250"), Ok(250));
        assert!(parse_count("lots").is_err() && parse_count("0").is_err());
    }

    #[test]
    fn the_suite_covers_every_model_and_shading_mode() {
        let suite = default_suite();
        let shading = suite.iter().filter(|s| s.name == "shading").count();
        assert_eq!(shading, Brdf::ALL.len() * Shading::ALL.len());
        for kind in SCENES {
            let in_suite = suite.iter().any(|s| s.name == kind.name);
            assert_eq!(
                in_suite,
                !NOT_IN_SUITE.contains(&kind.name),
                "{}",
                kind.name
            );
        }
    }

    #[test]
    fn scene_files_parse_with_trailing_options() {
        let spec: SceneSpec = "scene:dir:with:colons/a.toml:orbit=false:frames=2"
            .parse()
            .unwrap();
        assert_eq!(spec.name, SCENE_FILE);
        assert_eq!(
            spec.file.as_deref(),
            Some(std::path::Path::new("dir:with:colons/a.toml"))
        );
        assert_eq!(
            spec.options,
            [
                ("orbit".into(), "false".into()),
                ("frames".into(), "2".into())
            ]
        );
        // The id prints back to the same spec.
        assert_eq!(spec.to_string().parse::<SceneSpec>().unwrap(), spec);
        assert_eq!(
            SceneSpec::scene_file("a.toml").unwrap().to_string(),
            "scene:a.toml"
        );
        let e = SceneSpec::scene_file("a.toml:colour=red")
            .unwrap_err()
            .to_string();
        assert!(e.contains("colour") && e.contains("orbit"), "{e}");
        assert!(SceneSpec::scene_file(":frames=2").is_err());
        assert!("scene".parse::<SceneSpec>().is_err());
    }

    #[test]
    fn a_scene_file_keeps_its_size_and_msaa_unless_asked() {
        let file = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes/spheres.toml");
        let spec = SceneSpec::scene_file(&format!("{file}:orbit=false")).unwrap();
        let mut inputs = SceneInputs::new(Scene::default_scene().unwrap(), (64, 48), 1);
        let own = build(&spec, &inputs).unwrap();
        let image = &own.scene.image;
        assert_eq!((image.width, image.height, image.msaa), (960, 400, 4));
        assert!(!own.orbit);
        inputs.size_given = true;
        inputs.msaa_given = true;
        let asked = build(&spec, &inputs).unwrap();
        let image = &asked.scene.image;
        assert_eq!((image.width, image.height, image.msaa), (64, 48, 1));
        assert!(
            build(&SceneSpec::scene_file(file).unwrap(), &inputs)
                .unwrap()
                .orbit
        );
        let twice = SceneSpec::scene_file(&format!("{file}:frames=2:frames=3")).unwrap_err();
        assert!(
            twice.to_string().contains("`frames` is given twice"),
            "{twice}"
        );
        let bad = SceneSpec::scene_file(&format!("{file}:orbit=sometimes")).unwrap();
        assert!(build(&bad, &inputs).is_err());
        let missing = SceneSpec::scene_file("no/such/scene.toml").unwrap();
        let e = build(&missing, &inputs).unwrap_err().to_string();
        assert!(e.contains("no/such/scene.toml"), "{e}");
    }

    /// The peer's own test (`sphere_counts_and_winding`), and its first triangles.
    #[test]
    fn the_peer_sphere_is_the_peers() {
        let mesh = peer_uv_sphere(224, 224);
        assert_eq!(mesh.vertices.len(), 225 * 225);
        assert_eq!(mesh.triangle_count(), 2 * 224 * 223);
        assert_eq!(mesh.triangle_count(), 99_904);
        // Quad (0, 0) gives (b, c, d) only; quad (1, 0) gives (a, b, d) then (b, c, d).
        assert_eq!(mesh.indices[..3], [225, 226, 1]);
        let second_row = 3 * 224;
        assert_eq!(
            mesh.indices[second_row..second_row + 6],
            [225, 450, 226, 450, 451, 226]
        );
        // Vertex (1, 1) at θ = π/224, φ = 2π/224.
        let (theta, phi) = (std::f64::consts::PI / 224.0, std::f64::consts::TAU / 224.0);
        let v = mesh.vertices[226];
        let expected = [
            (theta.sin() * phi.cos()) as f32,
            theta.cos() as f32,
            (-theta.sin() * phi.sin()) as f32,
        ];
        assert_eq!((v.position, v.normal), (expected, expected));
        for t in mesh.indices.chunks_exact(3) {
            let p = |i: u32| Vec3::from(mesh.vertices[i as usize].position);
            let (a, b, c) = (p(t[0]), p(t[1]), p(t[2]));
            let outward = (b - a).cross(c - a).dot(a + b + c);
            assert!(outward > 0.0, "clockwise triangle {t:?}");
        }
        mesh.validate().unwrap();
        // Shape::Sphere has the same counts, not the same triangles.
        let shape = Shape::Sphere {
            stacks: 224,
            slices: 224,
        }
        .mesh();
        assert_eq!(shape.triangle_count(), mesh.triangle_count());
        assert_ne!(shape.indices, mesh.indices);
        // What assets/scenes/sphere-blinn.toml says of it: the same positions, the
        // peer's vertex (i, j) the shape's (i, j + 56 mod 224), to f32 rounding.
        for i in 0..=224 {
            for j in 0..=224 {
                let peer = Vec3::from(mesh.vertices[i * 225 + j].position);
                let shape = Vec3::from(shape.vertices[i * 225 + (j + 56) % 224].position);
                assert!((peer - shape).length() < 1e-6, "({i}, {j}): {peer} {shape}");
            }
        }
    }

    #[test]
    fn sphere_blinn_is_the_peers_scene() {
        let inputs = SceneInputs::new(Scene::default_scene().unwrap(), (64, 48), 4);
        let built = build(&"sphere-blinn".parse().unwrap(), &inputs).unwrap();
        assert_eq!((built.output, built.orbit), (Output::None, false));
        let scene = &built.scene;
        // No MSAA: the --msaa default is not asked for.
        assert_eq!(
            (scene.image.width, scene.image.height, scene.image.msaa),
            (64, 48, 1)
        );
        let m = &scene.materials[0];
        assert_eq!((m.brdf, m.shading), (Brdf::BlinnPhong, Shading::Phong));
        assert_eq!(
            (m.ambient, m.diffuse),
            (Vec3::new(0.8, 0.3, 0.2), m.ambient)
        );
        assert_eq!((m.specular, m.shininess), (Vec3::splat(0.5), 64.0));
        let gouraud = build(
            &"sphere-blinn:shading=gouraud:output=readback:stacks=8:slices=16"
                .parse()
                .unwrap(),
            &inputs,
        )
        .unwrap();
        assert_eq!(gouraud.scene.materials[0].shading, Shading::Gouraud);
        assert_eq!(gouraud.output, Output::Readback);
        assert_eq!(gouraud.scene.objects[0].mesh.triangle_count(), 2 * 16 * 7);
        for bad in [
            "sphere-blinn:shading=flat",
            "sphere-blinn:output=png",
            "sphere-blinn:stacks=1",
            "sphere-blinn:slices=5000",
        ] {
            assert!(build(&bad.parse().unwrap(), &inputs).is_err(), "{bad}");
        }
    }

    #[test]
    fn every_scene_builds_with_its_options() {
        let inputs = SceneInputs::new(Scene::default_scene().unwrap(), (64, 48), 1);
        for spec in default_suite() {
            let built = build(&spec, &inputs).unwrap_or_else(|e| panic!("{spec}: {e}"));
            assert!(built.scene.camera.is_some(), "{spec}");
        }
        let vertex = build(
            &"vertex:triangles=20k:viewport=32x16".parse().unwrap(),
            &inputs,
        )
        .unwrap();
        let triangles: usize = vertex
            .scene
            .objects
            .iter()
            .map(|o| o.mesh.indices.len() / 3)
            .sum();
        assert!((19_000..=21_000).contains(&triangles), "{triangles}");
        assert_eq!(
            (vertex.scene.image.width, vertex.scene.image.height),
            (32, 16)
        );
        let layers = build(&"fragment:layers=3".parse().unwrap(), &inputs).unwrap();
        assert_eq!(layers.scene.objects.len(), 3);
        let lit = build(&"shadows:lights=3".parse().unwrap(), &inputs).unwrap();
        assert!(lit.scene.lights.unwrap().iter().all(|l| l.shadows));
        assert!(build(&"shadows:lights=9".parse().unwrap(), &inputs).is_err());
        assert!(build(&"offscreen:output=tape".parse().unwrap(), &inputs).is_err());
    }
}

//! The CPU reference renderer: the oracle the GPU is tested against, and a backend
//! that needs no Vulkan at all (`shadelab render --backend cpu`).
//!
//! It runs the pipeline of the shaders step by step on the CPU: the shadow maps are
//! drawn first; the vertex stage transforms each vertex (and, for Gouraud and flat
//! shading, lights it); the lecture's scanline algorithm ([`raster`]) covers each
//! triangle row by row with perspective-correct attributes and a depth test; the
//! fragment stage lights each pixel (Phong shading) and applies the texture
//! ([`sampling`]); transparent objects follow the opaque ones, back to front, laid over
//! them by their alpha. The reflection models are written again in [`brdf`].
//! Antialiasing is by supersampling: `msaa` samples per pixel on a regular grid,
//! averaged in linear space. The wireframe overlay is not drawn.

pub mod brdf;
pub mod raster;
pub mod sampling;

use std::collections::HashMap;
use std::sync::Arc;

use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};

use crate::color;
use crate::error::{Result, SceneError};
use crate::image::{Image, PixelFormat, Pixels};
use crate::scene::texture::{MipLevel, Texture, TextureMap, Wrap};
use crate::scene::{
    Aabb, AlphaMode, Brdf, Camera, Component, Light, LightKind, Material, Mesh, Scene, Shading,
    TextureBlend,
};
use brdf::{Frame, Lobes};
use raster::{ClipVertex, Fragment, draw_triangle};
use sampling::TextureSampler;

/// Renders `scene` on the CPU into an image of `format`.
pub fn render(scene: &Scene, format: PixelFormat) -> Result<Image> {
    scene.check()?;
    if scene.image.wireframe {
        log::warn!("the CPU reference draws no wireframe");
    }
    let camera = scene.resolved_camera();
    camera.check().map_err(SceneError::from)?;
    let lights = scene.resolved_lights(&camera);
    let settings = &scene.image;
    let (grid_x, grid_y) = sample_grid(settings.msaa);
    // A colour (three floats) and a depth per sample, and the picture it resolves to.
    let samples = u64::from(settings.width * grid_x) * u64::from(settings.height * grid_y);
    let pixels = u64::from(settings.width) * u64::from(settings.height);
    crate::memory::reserve(
        || {
            format!(
                "a {}x{} picture at {} samples per pixel on the CPU",
                settings.width, settings.height, settings.msaa
            )
        },
        samples * 16 + pixels * 16,
    )?;
    let mut target = Target::new(settings.width * grid_x, settings.height * grid_y);
    let view_proj = camera.projection(settings.aspect()) * camera.view();
    let bounds = scene.bounds_or_unit_box();
    let context = ShadeContext {
        scene,
        camera: &camera,
        lights: &lights,
        shadows: lights
            .iter()
            .map(|l| ShadowMap::draw(scene, l, &bounds, settings.shadow_map_size))
            .collect(),
        textures: Textures::new(scene),
        // As on the GPU: per-vertex colours are clamped only for a fixed-point target.
        clamp_vertex_color: format == PixelFormat::Srgb8,
    };

    target.fill_background(&context, view_proj);
    // Opaque objects, then transparent ones from the farthest to the nearest, as the
    // GPU draws them.
    let mut order: Vec<(usize, bool, f32)> = scene
        .objects
        .iter()
        .enumerate()
        .map(|(i, o)| {
            (
                i,
                scene.materials[o.material].is_transparent(),
                (o.world_centre() - camera.position).length(),
            )
        })
        .collect();
    order.sort_by(|a, b| match (a.1, b.1) {
        (true, true) => b.2.total_cmp(&a.2),
        (x, y) => x.cmp(&y),
    });
    for (index, _, _) in order {
        let object = &scene.objects[index];
        let material = &scene.materials[object.material];
        let faceted;
        let mesh: &Mesh = if material.shading == Shading::Flat {
            faceted = object.mesh.faceted();
            &faceted
        } else {
            &object.mesh
        };
        let vertices = vertex_stage(mesh, object.transform, view_proj);
        let blend = material.is_transparent();
        match material.shading {
            Shading::Phong => draw_phong(&mut target, &context, material, mesh, &vertices, blend),
            Shading::Gouraud => {
                draw_gouraud(&mut target, &context, material, mesh, &vertices, blend)
            }
            Shading::Flat => draw_flat(&mut target, &context, material, mesh, &vertices, blend),
        }
    }
    target.resolve(settings.width, settings.height, grid_x, grid_y, format)
}

/// Supersampling grid for `msaa` samples per pixel.
fn sample_grid(msaa: u32) -> (u32, u32) {
    match msaa {
        8 => (4, 2),
        4 => (2, 2),
        2 => (2, 1),
        _ => (1, 1),
    }
}

/// Colour and depth buffers at the sampling resolution.
struct Target {
    width: u32,
    height: u32,
    color: Vec<Vec3>,
    depth: Vec<f32>,
}

impl Target {
    fn new(width: u32, height: u32) -> Self {
        let len = width as usize * height as usize;
        Target {
            width,
            height,
            color: vec![Vec3::ZERO; len],
            depth: vec![1.0; len],
        }
    }

    /// The background: black for debug views; the backdrop stretched over the frame;
    /// else the environment seen through each sample.
    fn fill_background(&mut self, context: &ShadeContext<'_>, view_proj: Mat4) {
        let settings = &context.scene.image;
        if settings.component.is_debug_view() {
            return;
        }
        let inverse = view_proj.inverse();
        let backdrop = settings.backdrop.as_ref().map(|t| level_zero(t));
        for y in 0..self.height {
            for x in 0..self.width {
                let ndc = Vec2::new(
                    (x as f32 + 0.5) / self.width as f32 * 2.0 - 1.0,
                    (y as f32 + 0.5) / self.height as f32 * 2.0 - 1.0,
                );
                let radiance = match &backdrop {
                    Some(level) => {
                        let [r, g, b, _] =
                            level.bilinear(ndc * 0.5 + 0.5, Wrap::ClampToEdge, Wrap::ClampToEdge);
                        Vec3::new(r, g, b)
                    }
                    None => {
                        let far = inverse.project_point3(ndc.extend(1.0));
                        settings.background.radiance(far - context.camera.position)
                    }
                };
                self.color[(y * self.width + x) as usize] = radiance * settings.exposure;
            }
        }
    }

    /// Writes `color` (with alpha) at the fragment if it passes the depth test (LESS):
    /// replacing what is there and its depth, or, when `blend`, laid over it by its
    /// alpha (the over operator) without writing depth.
    fn write<const N: usize>(
        &mut self,
        fragment: &Fragment<N>,
        blend: bool,
        color: impl FnOnce() -> Option<Vec4>,
    ) {
        let i = (fragment.y * self.width + fragment.x) as usize;
        if fragment.depth >= self.depth[i] {
            return;
        }
        // A cutout's fragment below its cutoff is discarded: no colour, no depth.
        let Some(c) = color() else {
            return;
        };
        if blend {
            self.color[i] = c.truncate() * c.w + self.color[i] * (1.0 - c.w);
        } else {
            self.depth[i] = fragment.depth;
            self.color[i] = c.truncate();
        }
    }

    /// Averages each pixel's samples and stores the result in `format`.
    fn resolve(
        &self,
        width: u32,
        height: u32,
        grid_x: u32,
        grid_y: u32,
        format: PixelFormat,
    ) -> Result<Image> {
        let samples = (grid_x * grid_y) as f32;
        let mut linear = Vec::with_capacity(width as usize * height as usize * 4);
        for y in 0..height {
            for x in 0..width {
                let mut sum = Vec3::ZERO;
                for sy in 0..grid_y {
                    for sx in 0..grid_x {
                        sum +=
                            self.color[((y * grid_y + sy) * self.width + x * grid_x + sx) as usize];
                    }
                }
                linear.extend((sum / samples).to_array());
                linear.push(1.0);
            }
        }
        let pixels = match format {
            PixelFormat::LinearF32 => Pixels::LinearF32(linear),
            PixelFormat::Srgb8 => Pixels::Srgb8(
                linear
                    .chunks_exact(4)
                    .flat_map(|p| {
                        [
                            color::linear_to_srgb8(p[0]),
                            color::linear_to_srgb8(p[1]),
                            color::linear_to_srgb8(p[2]),
                            255,
                        ]
                    })
                    .collect(),
            ),
        };
        Ok(Image::new(width, height, pixels)?)
    }
}

fn level_zero(texture: &Texture) -> MipLevel {
    texture.mip_chain().swap_remove(0)
}

/// A light's shadow map: the depth of the nearest surface seen from the light.
struct ShadowMap {
    size: u32,
    depth: Vec<f32>,
    matrix: Mat4,
}

impl ShadowMap {
    /// The map of `light`, drawn as the GPU's shadow pass draws it; `None` for lights
    /// that cast no shadows.
    fn draw(scene: &Scene, light: &Light, bounds: &Aabb, size: u32) -> Option<ShadowMap> {
        let matrix = light.shadow_view_projection(bounds)?;
        let mut depth = vec![1.0f32; (size * size) as usize];
        for object in &scene.objects {
            let clip: Vec<Vec4> = object
                .mesh
                .vertices
                .iter()
                .map(|v| {
                    matrix
                        * object
                            .transform
                            .transform_point3(Vec3::from(v.position))
                            .extend(1.0)
                })
                .collect();
            for t in object.mesh.indices.chunks_exact(3) {
                let corners = [t[0], t[1], t[2]].map(|i| ClipVertex {
                    clip: clip[i as usize],
                    attributes: [],
                });
                draw_triangle(corners, size, size, |f| {
                    let i = (f.y * size + f.x) as usize;
                    depth[i] = depth[i].min(f.depth);
                });
            }
        }
        Some(ShadowMap {
            size,
            depth,
            matrix,
        })
    }

    /// The lit fraction at `p` (normal `n`, unit vector `s` to the light), as
    /// `shadow_factor` in shaders/include/lighting.glsl computes it.
    fn lit_fraction(&self, p: Vec3, n: Vec3, s: Vec3) -> f32 {
        let m = self.matrix;
        let size = self.size as f32;
        let clip = m * p.extend(1.0);
        let row0 = Vec3::new(m.x_axis.x, m.y_axis.x, m.z_axis.x);
        let texel = 2.0 * clip.w / (row0.length() * size);
        let lifted = p + if n.dot(s) >= 0.0 { n } else { -n } * (1.5 * texel);
        let clip = m * lifted.extend(1.0);
        let ndc = clip.truncate() / clip.w;
        let uv = Vec2::new(ndc.x, ndc.y) * 0.5 + 0.5;
        if uv.x < 0.0 || uv.y < 0.0 || uv.x > 1.0 || uv.y > 1.0 || ndc.z < 0.0 || ndc.z > 1.0 {
            return 1.0;
        }
        self.filter(uv, ndc.z - 1e-4)
    }

    /// Percentage-closer filtering around `uv`, as `shadow_filter` in
    /// shaders/include/lighting.glsl: 3 × 3 taps one texel apart, each the bilinear
    /// blend of the four texels around it each compared (reference ≤ stored depth:
    /// lit), averaged. The taps cover the 4 × 4 texels around `uv`, whose columns
    /// their blends weigh 1 − tx, 1, 1, tx in all and whose rows 1 − ty, 1, 1, ty;
    /// clamped at the edges.
    fn filter(&self, uv: Vec2, reference: f32) -> f32 {
        let size = self.size as f32;
        let (x, y) = (uv.x * size - 0.5, uv.y * size - 0.5);
        let (x0, y0) = (x.floor(), y.floor());
        let (tx, ty) = (x - x0, y - y0);
        let across = [1.0 - tx, 1.0, 1.0, tx];
        let down = [1.0 - ty, 1.0, 1.0, ty];
        let last = i64::from(self.size) - 1;
        let compared = |x: i64, y: i64| {
            let (x, y) = (x.clamp(0, last), y.clamp(0, last));
            if reference <= self.depth[(y as u32 * self.size + x as u32) as usize] {
                1.0
            } else {
                0.0
            }
        };
        let (x0, y0) = (x0 as i64, y0 as i64);
        let lit: f32 = (0..4)
            .map(|j| {
                let row: f32 = (0..4)
                    .map(|i| across[i] * compared(x0 - 1 + i as i64, y0 - 1 + j as i64))
                    .sum();
                down[j] * row
            })
            .sum();
        lit / 9.0
    }
}

/// Every texture the scene's materials sample, with its mip chain.
struct Textures {
    chains: HashMap<*const Texture, Arc<Vec<MipLevel>>>,
}

impl Textures {
    fn new(scene: &Scene) -> Self {
        let mut chains = HashMap::new();
        for m in &scene.materials {
            for map in m.maps().into_iter().filter_map(|(_, map)| map) {
                chains
                    .entry(Arc::as_ptr(&map.texture))
                    .or_insert_with(|| TextureSampler::chain(&map.texture));
            }
        }
        Textures { chains }
    }

    fn sampler(&self, map: &TextureMap) -> TextureSampler {
        TextureSampler::new(
            Arc::clone(&self.chains[&Arc::as_ptr(&map.texture)]),
            map.sampling,
        )
    }
}

/// A vertex after the vertex stage, in world space.
#[derive(Debug, Clone, Copy)]
struct WorldVertex {
    clip: Vec4,
    position: Vec3,
    normal: Vec3,
    uv: Vec2,
    tangent: Vec4,
}

fn vertex_stage(mesh: &Mesh, model: Mat4, view_proj: Mat4) -> Vec<WorldVertex> {
    let normal_matrix = Mat3::from_mat4(model).inverse().transpose();
    let model3 = Mat3::from_mat4(model);
    mesh.vertices
        .iter()
        .map(|v| {
            let position = model.transform_point3(Vec3::from(v.position));
            let t = Vec3::new(v.tangent[0], v.tangent[1], v.tangent[2]);
            WorldVertex {
                clip: view_proj * position.extend(1.0),
                position,
                normal: normal_matrix * Vec3::from(v.normal),
                uv: Vec2::from(v.uv),
                tangent: (model3 * t).extend(v.tangent[3]),
            }
        })
        .collect()
}

fn triangles(mesh: &Mesh) -> impl Iterator<Item = [usize; 3]> + '_ {
    mesh.indices
        .chunks_exact(3)
        .map(|t| [t[0] as usize, t[1] as usize, t[2] as usize])
}

/// Phong shading: position, normal, uv and tangent are interpolated; every pixel is lit.
fn draw_phong(
    target: &mut Target,
    context: &ShadeContext<'_>,
    material: &Material,
    mesh: &Mesh,
    vertices: &[WorldVertex],
    blend: bool,
) {
    let (width, height) = (target.width, target.height);
    for triangle in triangles(mesh) {
        let corners = triangle.map(|i| {
            let v = &vertices[i];
            let mut a = [0.0; 12];
            a[0..3].copy_from_slice(&v.position.to_array());
            a[3..6].copy_from_slice(&v.normal.to_array());
            a[6..8].copy_from_slice(&v.uv.to_array());
            a[8..12].copy_from_slice(&v.tangent.to_array());
            ClipVertex {
                clip: v.clip,
                attributes: a,
            }
        });
        draw_triangle(corners, width, height, |f| {
            target.write(&f, blend, || {
                let a = f.attributes;
                let position = Vec3::new(a[0], a[1], a[2]);
                let normal = Vec3::new(a[3], a[4], a[5]);
                // Two-sided, as mesh.frag: a back face is lit with the flipped normal.
                let normal = if f.front_facing { normal } else { -normal };
                let uv = TexCoords::at(&f, 6);
                let tangent = Vec4::new(a[8], a[9], a[10], a[11]);
                let mut surface = Surface::new(position, normal, tangent, uv.uv);
                let derivatives = Some((uv.dx, uv.dy));
                if let Some(normal_map) = &material.normal_map {
                    let [x, y, z, _] = context.sample(&normal_map.map, surface.uv, derivatives);
                    surface.bend(Vec3::new(x, y, z), normal_map.scale);
                }
                let lit = context.shade(material, &surface, derivatives);
                context.compose(material, lit, &uv)
            })
        });
    }
}

/// Gouraud shading: every vertex is lit; the two parts of its light and the texture
/// coordinates are interpolated.
fn draw_gouraud(
    target: &mut Target,
    context: &ShadeContext<'_>,
    material: &Material,
    mesh: &Mesh,
    vertices: &[WorldVertex],
    blend: bool,
) {
    let lit: Vec<Shaded> = vertices
        .iter()
        .map(|v| context.shade_vertex(material, v))
        .collect();
    let (width, height) = (target.width, target.height);
    for triangle in triangles(mesh) {
        let corners = triangle.map(|i| {
            let mut a = [0.0; 8];
            a[0..3].copy_from_slice(&lit[i].base.to_array());
            a[3..6].copy_from_slice(&lit[i].specular.to_array());
            a[6..8].copy_from_slice(&vertices[i].uv.to_array());
            ClipVertex {
                clip: vertices[i].clip,
                attributes: a,
            }
        });
        draw_triangle(corners, width, height, |f| {
            target.write(&f, blend, || {
                let a = f.attributes;
                let shaded = Shaded {
                    base: Vec3::new(a[0], a[1], a[2]),
                    specular: Vec3::new(a[3], a[4], a[5]),
                };
                context.compose(material, shaded, &TexCoords::at(&f, 6))
            })
        });
    }
}

/// Flat shading: each triangle is lit once, at its first (provoking) vertex with the
/// face normal the faceted mesh carries there, and takes that light; the texture
/// coordinates are interpolated.
fn draw_flat(
    target: &mut Target,
    context: &ShadeContext<'_>,
    material: &Material,
    mesh: &Mesh,
    vertices: &[WorldVertex],
    blend: bool,
) {
    let (width, height) = (target.width, target.height);
    for triangle in triangles(mesh) {
        let lit = context.shade_vertex(material, &vertices[triangle[0]]);
        let corners = triangle.map(|i| ClipVertex {
            clip: vertices[i].clip,
            attributes: vertices[i].uv.to_array(),
        });
        draw_triangle(corners, width, height, |f| {
            target.write(&f, blend, || {
                context.compose(material, lit, &TexCoords::at(&f, 0))
            })
        });
    }
}

/// Texture coordinates at a fragment, with their derivatives per pixel for the level
/// of detail.
struct TexCoords {
    uv: Vec2,
    dx: Vec2,
    dy: Vec2,
}

impl TexCoords {
    /// From the fragment's attributes `k` and `k + 1`.
    fn at<const N: usize>(f: &Fragment<N>, k: usize) -> Self {
        TexCoords {
            uv: Vec2::new(f.attributes[k], f.attributes[k + 1]),
            dx: Vec2::new(f.dx[k], f.dx[k + 1]),
            dy: Vec2::new(f.dy[k], f.dy[k + 1]),
        }
    }
}

/// A point being lit, as `Surface` in shaders/include/lighting.glsl.
struct Surface {
    position: Vec3,
    frame: Frame,
    uv: Vec2,
}

impl Surface {
    /// The normal renormalised, the tangent made orthogonal to it (any orthogonal
    /// direction when it has none), the bitangent w·(n × t).
    fn new(position: Vec3, normal: Vec3, tangent: Vec4, uv: Vec2) -> Self {
        let n = normal.normalize();
        let t = orthogonal_tangent(n, tangent.truncate());
        let b = n.cross(t) * if tangent.w < 0.0 { -1.0 } else { 1.0 };
        Surface {
            position,
            frame: Frame { n, t, b },
            uv,
        }
    }

    /// Bends the normal by a tangent-space normal map's `texel` (`bend_normal` in
    /// shaders/include/lighting.glsl): c = 2·texel − 1 with x and y scaled by `scale`,
    /// n' = normalize(cx·t − cy·b + cz·n) — green is up the image, against the
    /// bitangent of increasing v; t made orthogonal to n' again, b = ±n' × t' with the
    /// frame's handedness. A texel that gives no direction changes nothing.
    fn bend(&mut self, texel: Vec3, scale: f32) {
        let c = texel * 2.0 - Vec3::ONE;
        let Frame { n, t, b } = self.frame;
        let bent = c.x * scale * t - c.y * scale * b + c.z * n;
        let length = bent.length();
        if length < 1e-6 {
            return;
        }
        let n2 = bent / length;
        let handedness = if n.cross(t).dot(b) < 0.0 { -1.0 } else { 1.0 };
        let t2 = orthogonal_tangent(n2, t);
        self.frame = Frame {
            n: n2,
            t: t2,
            b: handedness * n2.cross(t2),
        };
    }
}

/// `t` made orthogonal to the unit normal `n` and unit; any direction orthogonal to `n`
/// where `t` has none (`orthogonal_tangent` in shaders/include/lighting.glsl).
fn orthogonal_tangent(n: Vec3, t: Vec3) -> Vec3 {
    let t = t - n * n.dot(t);
    if t.length() > 1e-6 {
        t.normalize()
    } else if n.x.abs() < 0.9 {
        n.cross(Vec3::X).normalize()
    } else {
        n.cross(Vec3::Y).normalize()
    }
}

/// The light at a point before texturing: ambient and diffuse, and specular.
#[derive(Debug, Clone, Copy, Default)]
struct Shaded {
    base: Vec3,
    specular: Vec3,
}

/// What lighting a point needs besides the material.
struct ShadeContext<'a> {
    scene: &'a Scene,
    camera: &'a Camera,
    lights: &'a [Light],
    shadows: Vec<Option<ShadowMap>>,
    textures: Textures,
    clamp_vertex_color: bool,
}

impl ShadeContext<'_> {
    /// Lights a vertex (Gouraud and flat shading), clamping for a fixed-point target.
    fn shade_vertex(&self, material: &Material, v: &WorldVertex) -> Shaded {
        let lit = self.shade(
            material,
            &Surface::new(v.position, v.normal, v.tangent, v.uv),
            None,
        );
        let unit = |c: Vec3| c.clamp(Vec3::ZERO, Vec3::ONE);
        match (self.clamp_vertex_color, material.blend) {
            (false, _) => lit,
            // The primary and the secondary colour apart, as with
            // GL_SEPARATE_SPECULAR_COLOR, when an albedo texture keeps them apart.
            (true, TextureBlend::Albedo) if material.diffuse_map.is_some() => Shaded {
                base: unit(lit.base),
                specular: unit(lit.specular),
            },
            (true, _) => Shaded {
                base: unit(lit.base + lit.specular),
                specular: Vec3::ZERO,
            },
        }
    }

    /// The component the scene asks for at `surface`, before texturing: linear
    /// radiance times the exposure, or a debug view (in `base`). `derivatives` are the
    /// texture coordinates' (fragment stage); without them textures are read at level
    /// 0, as a vertex shader reads them.
    fn shade(
        &self,
        material: &Material,
        surface: &Surface,
        derivatives: Option<(Vec2, Vec2)>,
    ) -> Shaded {
        let settings = &self.scene.image;
        let n = surface.frame.n;
        let v = (self.camera.position - surface.position).normalize();
        let debug = |base: Vec3| Shaded {
            base,
            specular: Vec3::ZERO,
        };
        match settings.component {
            Component::Normal => return debug(Vec3::splat(0.5) + 0.5 * n),
            Component::Uv => return debug(surface.uv.extend(0.0)),
            Component::Depth => {
                let forward = (self.camera.target - self.camera.position).normalize();
                let depth = (surface.position - self.camera.position).dot(forward);
                let (near, far) = (self.camera.near, self.camera.far);
                return debug(Vec3::splat(
                    (1.0 - (depth - near) / (far - near)).clamp(0.0, 1.0),
                ));
            }
            _ => {}
        }
        let mut m = material.clone();
        let rgb = |map: &TextureMap| {
            let [r, g, b, _] = self.sample(map, surface.uv, derivatives);
            Vec3::new(r, g, b)
        };
        if let Some(map) = &material.specular_map {
            m.specular *= rgb(map);
        }
        let mut ambient = m.ambient * self.scene.ambient_light;
        if let Some(map) = material
            .diffuse_map
            .as_ref()
            .filter(|_| material.blend == TextureBlend::BaseColor)
        {
            // The base colour, and with it what the ambient light reflects.
            let base = rgb(map);
            m.diffuse *= base;
            ambient *= base;
        }
        if let Some(map) = &material.metallic_roughness_map {
            let mr = rgb(map);
            m.roughness *= mr.y;
            m.metallic *= mr.z;
        }
        if let Some(occlusion) = &material.occlusion_map {
            let ao = rgb(&occlusion.map).x;
            ambient *= 1.0 + occlusion.strength * (ao - 1.0);
        }
        let mut total = Lobes::default();
        let environment = |d: Vec3| settings.background.radiance(d);
        match m.brdf {
            Brdf::Mirror => total.specular = m.specular * environment((-v).reflect(n)),
            Brdf::Glass => {
                let eta = m.ior;
                let f0 = ((eta - 1.0) / (eta + 1.0)).powi(2);
                let f = brdf::fresnel_equation(f0, n.dot(v).max(0.0));
                let reflected = environment((-v).reflect(n));
                let refracted = environment(refract(-v, n, 1.0 / eta));
                total.specular = m.specular * (f * reflected + (1.0 - f) * refracted);
            }
            _ => {
                for (light, shadow) in self.lights.iter().zip(&self.shadows) {
                    let (s, weight) = incidence(light, surface.position);
                    let lobes = brdf::reflect_light(&m, &surface.frame, s, v);
                    if lobes == Lobes::default() {
                        continue;
                    }
                    let lit = shadow
                        .as_ref()
                        .map_or(1.0, |map| map.lit_fraction(surface.position, n, s));
                    let incident = light.radiance() * weight * lit;
                    total.diffuse += incident * lobes.diffuse;
                    total.specular += incident * lobes.specular;
                }
            }
        }
        let shaded = match settings.component {
            Component::Ambient => debug(ambient),
            Component::Diffuse => debug(total.diffuse),
            Component::Specular => Shaded {
                base: Vec3::ZERO,
                specular: total.specular,
            },
            _ => Shaded {
                base: ambient + total.diffuse,
                specular: total.specular,
            },
        };
        Shaded {
            base: shaded.base * settings.exposure,
            specular: shaded.specular * settings.exposure,
        }
    }

    /// `map` at `uv`: filtered by the derivatives of the fragment stage, or at level 0
    /// without them, as a vertex shader reads it.
    fn sample(&self, map: &TextureMap, uv: Vec2, derivatives: Option<(Vec2, Vec2)>) -> [f32; 4] {
        let sampler = self.textures.sampler(map);
        match derivatives {
            Some((dx, dy)) => sampler.sample(uv, dx, dy),
            None => sampler.sample_level_zero(uv),
        }
    }

    /// The fragment's colour and alpha (`compose` and the alpha test of
    /// shaders/mesh.frag): the texture joined, the light given off added, and the
    /// alpha used as the material's mode says; `None` for a cutout's fragment below its
    /// cutoff.
    fn compose(&self, m: &Material, lit: Shaded, uv: &TexCoords) -> Option<Vec4> {
        let mut c = self.compose_texture(m, lit, uv);
        let settings = &self.scene.image;
        if m.emissive != Vec3::ZERO && settings.component == Component::All {
            let mut emitted = m.emissive;
            if let Some(map) = &m.emissive_map {
                let [r, g, b, _] = self.sample(map, uv.uv, Some((uv.dx, uv.dy)));
                emitted *= Vec3::new(r, g, b);
            }
            c += (emitted * settings.exposure).extend(0.0);
        }
        match m.alpha_mode {
            AlphaMode::Blend => Some(c),
            AlphaMode::Opaque => Some(c.truncate().extend(1.0)),
            AlphaMode::Mask { cutoff } => (c.w >= cutoff).then(|| c.truncate().extend(1.0)),
        }
    }

    /// The lecture's Cf = F2(Cm, Ct) and the fragment's alpha, as `compose_texture` in
    /// shaders/include/lighting.glsl.
    fn compose_texture(&self, m: &Material, lit: Shaded, uv: &TexCoords) -> Vec4 {
        let cm = lit.base + lit.specular;
        let Some(map) = m
            .diffuse_map
            .as_ref()
            .filter(|_| !self.scene.image.component.is_debug_view())
        else {
            return cm.extend(m.opacity);
        };
        let [r, g, b, a] = self.textures.sampler(map).sample(uv.uv, uv.dx, uv.dy);
        let t = Vec3::new(r, g, b);
        let exposure = self.scene.image.exposure;
        match m.blend {
            TextureBlend::Modulate => (cm * t).extend(m.opacity * a),
            TextureBlend::Replace => (t * exposure).extend(a),
            TextureBlend::Decal => cm.lerp(t * exposure, a).extend(m.opacity),
            TextureBlend::Albedo => (lit.base * t + lit.specular).extend(m.opacity * a),
            // The colour went into the model (`shade`): only the alpha is left.
            TextureBlend::BaseColor => cm.extend(m.opacity * a),
        }
    }
}

/// GLSL's refract: the direction `i` takes through a surface of normal `n` with the
/// ratio of indices `eta`; zero at total internal reflection.
fn refract(i: Vec3, n: Vec3, eta: f32) -> Vec3 {
    let cos = n.dot(i);
    let k = 1.0 - eta * eta * (1.0 - cos * cos);
    if k < 0.0 {
        Vec3::ZERO
    } else {
        eta * i - (eta * cos + k.sqrt()) * n
    }
}

/// The unit direction towards `light` from `p`, and its attenuation times its spot
/// factor: att = 1/(k0 + k1·d + k2·d²); spot = (cos γ)^e inside the cone, 0 outside.
fn incidence(light: &Light, p: Vec3) -> (Vec3, f32) {
    match light.kind {
        LightKind::Directional { direction } => (-direction.normalize(), 1.0),
        LightKind::Point { position } => {
            let d = (position - p).length();
            ((position - p) / d, light.attenuation.at(d))
        }
        LightKind::Spot {
            position,
            direction,
            cutoff_degrees,
            exponent,
        } => {
            let d = (position - p).length();
            let s = (position - p) / d;
            let cos_gamma = (-s).dot(direction.normalize());
            let spot = if cos_gamma >= cutoff_degrees.to_radians().cos() {
                if exponent <= 0.0 {
                    1.0
                } else {
                    cos_gamma.max(0.0).powf(exponent)
                }
            } else {
                0.0
            };
            (s, light.attenuation.at(d) * spot)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 3 × 3 percentage-closer taps as the lecture's filter defines them: each the
    /// bilinear blend of the four comparisons around it, averaged.
    fn nine_taps(map: &ShadowMap, uv: Vec2, reference: f32) -> f32 {
        let size = map.size as f32;
        let last = i64::from(map.size) - 1;
        let lit = |x: i64, y: i64| {
            let (x, y) = (x.clamp(0, last), y.clamp(0, last));
            let stored = map.depth[(y as u32 * map.size + x as u32) as usize];
            if reference <= stored { 1.0 } else { 0.0 }
        };
        let mut sum = 0.0;
        for dy in -1..=1 {
            for dx in -1..=1 {
                let tap = uv + Vec2::new(dx as f32, dy as f32) / size;
                let (x, y) = (tap.x * size - 0.5, tap.y * size - 0.5);
                let (x0, y0) = (x.floor(), y.floor());
                let (tx, ty) = (x - x0, y - y0);
                let (x0, y0) = (x0 as i64, y0 as i64);
                let top = lit(x0, y0) * (1.0 - tx) + lit(x0 + 1, y0) * tx;
                let bottom = lit(x0, y0 + 1) * (1.0 - tx) + lit(x0 + 1, y0 + 1) * tx;
                sum += top * (1.0 - ty) + bottom * ty;
            }
        }
        sum / 9.0
    }

    #[test]
    fn the_filter_weighs_the_sixteen_texels_as_the_nine_taps_do() {
        // A map of scattered depths, read at points all over it and past its edges
        // (clamped), at references between its depths.
        let size = 8;
        let mut state = 0x2545_f491_u32;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            (state >> 8) as f32 / (1u32 << 24) as f32
        };
        let map = ShadowMap {
            size,
            depth: (0..size * size).map(|_| next()).collect(),
            matrix: Mat4::IDENTITY,
        };
        let mut partly_lit = 0;
        for _ in 0..20_000 {
            let uv = Vec2::new(next(), next()) * 1.2 - 0.1;
            let reference = next();
            let (filtered, tapped) = (map.filter(uv, reference), nine_taps(&map, uv, reference));
            assert!(
                (filtered - tapped).abs() < 1e-5,
                "at {uv}, reference {reference}: {filtered} against the taps' {tapped}"
            );
            partly_lit += usize::from(filtered > 0.01 && filtered < 0.99);
        }
        assert!(partly_lit > 10_000, "only {partly_lit} points partly lit");
    }
}

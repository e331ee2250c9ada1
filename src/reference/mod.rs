//! The CPU reference renderer: the oracle the GPU is tested against, and a backend
//! that needs no Vulkan at all (`shadelab render --backend cpu`).
//!
//! It runs the pipeline of the shaders step by step on the CPU: the vertex stage
//! transforms each vertex (and, for Gouraud and flat shading, lights it); the lecture's
//! scanline algorithm ([`raster`]) covers each triangle row by row with
//! perspective-correct attributes and a depth test; the fragment stage lights each
//! pixel (Phong shading). The reflection models are written again in [`brdf`].
//! Antialiasing is by supersampling: `msaa` samples per pixel on a regular grid,
//! averaged in linear space.

pub mod brdf;
pub mod raster;

use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};

use crate::color;
use crate::error::{Error, Result};
use crate::render::{Image, PixelFormat, Pixels};
use crate::scene::{
    Background, Camera, Component, Light, LightKind, Material, Mesh, Scene, Shading,
};
use brdf::{Frame, Lobes};
use raster::{ClipVertex, Fragment, draw_triangle};

/// Renders `scene` on the CPU into an image of `format`.
pub fn render(scene: &Scene, format: PixelFormat) -> Result<Image> {
    scene.check()?;
    let camera = scene.resolved_camera();
    camera.check().map_err(Error::InvalidScene)?;
    let lights = scene.resolved_lights(&camera);
    let settings = &scene.image;
    let (grid_x, grid_y) = sample_grid(settings.msaa);
    let mut target = Target::new(settings.width * grid_x, settings.height * grid_y);
    let view_proj = camera.projection(settings.aspect()) * camera.view();
    let context = ShadeContext {
        scene,
        camera: &camera,
        lights: &lights,
        // As on the GPU: per-vertex colours are clamped only for a fixed-point target.
        clamp_vertex_color: format == PixelFormat::Srgb8,
    };

    target.fill_background(&context, view_proj);
    for object in &scene.objects {
        let material = &scene.materials[object.material];
        let faceted;
        let mesh: &Mesh = if material.shading == Shading::Flat {
            faceted = object.mesh.faceted();
            &faceted
        } else {
            &object.mesh
        };
        let vertices = vertex_stage(mesh, object.transform, view_proj);
        match material.shading {
            Shading::Phong => draw_phong(&mut target, &context, material, mesh, &vertices),
            Shading::Gouraud => draw_gouraud(&mut target, &context, material, mesh, &vertices),
            Shading::Flat => draw_flat(&mut target, &context, material, mesh, &vertices),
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

    /// The background: black for debug views, the environment seen through each
    /// sample otherwise.
    fn fill_background(&mut self, context: &ShadeContext<'_>, view_proj: Mat4) {
        let settings = &context.scene.image;
        if settings.component.is_debug_view() {
            return;
        }
        let inverse = view_proj.inverse();
        for y in 0..self.height {
            for x in 0..self.width {
                let radiance = match settings.background {
                    Background::Color(c) => c,
                    Background::Sky(_) => {
                        let ndc = Vec2::new(
                            (x as f32 + 0.5) / self.width as f32 * 2.0 - 1.0,
                            (y as f32 + 0.5) / self.height as f32 * 2.0 - 1.0,
                        );
                        let far = inverse.project_point3(ndc.extend(1.0));
                        settings.background.radiance(far - context.camera.position)
                    }
                };
                self.color[(y * self.width + x) as usize] = radiance * settings.exposure;
            }
        }
    }

    /// Writes `color` at the fragment if it passes the depth test (LESS).
    fn write<const N: usize>(&mut self, fragment: &Fragment<N>, color: impl FnOnce() -> Vec3) {
        let i = (fragment.y * self.width + fragment.x) as usize;
        if fragment.depth < self.depth[i] {
            self.depth[i] = fragment.depth;
            self.color[i] = color();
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
        Image::new(width, height, pixels)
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
            target.write(&f, || {
                let a = f.attributes;
                let position = Vec3::new(a[0], a[1], a[2]);
                let normal = Vec3::new(a[3], a[4], a[5]);
                // Two-sided, as mesh.frag: a back face is lit with the flipped normal.
                let normal = if f.front_facing { normal } else { -normal };
                let surface = Surface::new(
                    position,
                    normal,
                    Vec4::new(a[8], a[9], a[10], a[11]),
                    Vec2::new(a[6], a[7]),
                );
                context.shade(material, &surface)
            })
        });
    }
}

/// Gouraud shading: every vertex is lit; the colours are interpolated.
fn draw_gouraud(
    target: &mut Target,
    context: &ShadeContext<'_>,
    material: &Material,
    mesh: &Mesh,
    vertices: &[WorldVertex],
) {
    let colors: Vec<Vec3> = vertices
        .iter()
        .map(|v| context.shade_vertex(material, v))
        .collect();
    let (width, height) = (target.width, target.height);
    for triangle in triangles(mesh) {
        let corners = triangle.map(|i| ClipVertex {
            clip: vertices[i].clip,
            attributes: colors[i].to_array(),
        });
        draw_triangle(corners, width, height, |f| {
            target.write(&f, || Vec3::from(f.attributes))
        });
    }
}

/// Flat shading: each triangle is lit once, at its first (provoking) vertex with the
/// face normal the faceted mesh carries there, and takes that one colour.
fn draw_flat(
    target: &mut Target,
    context: &ShadeContext<'_>,
    material: &Material,
    mesh: &Mesh,
    vertices: &[WorldVertex],
) {
    let (width, height) = (target.width, target.height);
    for triangle in triangles(mesh) {
        let color = context.shade_vertex(material, &vertices[triangle[0]]);
        let corners = triangle.map(|i| ClipVertex {
            clip: vertices[i].clip,
            attributes: [],
        });
        draw_triangle(corners, width, height, |f| target.write(&f, || color));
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
        let t = tangent.truncate() - n * n.dot(tangent.truncate());
        let t = if t.length() > 1e-6 {
            t.normalize()
        } else if n.x.abs() < 0.9 {
            n.cross(Vec3::X).normalize()
        } else {
            n.cross(Vec3::Y).normalize()
        };
        let b = n.cross(t) * if tangent.w < 0.0 { -1.0 } else { 1.0 };
        Surface {
            position,
            frame: Frame { n, t, b },
            uv,
        }
    }
}

/// What lighting a point needs besides the material.
struct ShadeContext<'a> {
    scene: &'a Scene,
    camera: &'a Camera,
    lights: &'a [Light],
    clamp_vertex_color: bool,
}

impl ShadeContext<'_> {
    /// Lights a vertex (Gouraud and flat shading), clamping for a fixed-point target.
    fn shade_vertex(&self, material: &Material, v: &WorldVertex) -> Vec3 {
        let color = self.shade(
            material,
            &Surface::new(v.position, v.normal, v.tangent, v.uv),
        );
        if self.clamp_vertex_color {
            color.clamp(Vec3::ZERO, Vec3::ONE)
        } else {
            color
        }
    }

    /// The component the scene asks for at `surface`: linear radiance times the
    /// exposure, or a debug view.
    fn shade(&self, m: &Material, surface: &Surface) -> Vec3 {
        let settings = &self.scene.image;
        let n = surface.frame.n;
        let v = (self.camera.position - surface.position).normalize();
        match settings.component {
            Component::Normal => return Vec3::splat(0.5) + 0.5 * n,
            Component::Uv => return surface.uv.extend(0.0),
            Component::Depth => {
                let forward = (self.camera.target - self.camera.position).normalize();
                let depth = (surface.position - self.camera.position).dot(forward);
                let (near, far) = (self.camera.near, self.camera.far);
                return Vec3::splat((1.0 - (depth - near) / (far - near)).clamp(0.0, 1.0));
            }
            _ => {}
        }
        let ambient = m.ambient * self.scene.ambient_light;
        let mut total = Lobes::default();
        if m.brdf == crate::scene::Brdf::Mirror {
            total.specular = m.specular * settings.background.radiance((-v).reflect(n));
        } else {
            for light in self.lights {
                let (s, weight) = incidence(light, surface.position);
                let lobes = brdf::reflect_light(m, &surface.frame, s, v);
                let incident = light.radiance() * weight;
                total.diffuse += incident * lobes.diffuse;
                total.specular += incident * lobes.specular;
            }
        }
        let radiance = match settings.component {
            Component::Ambient => ambient,
            Component::Diffuse => total.diffuse,
            Component::Specular => total.specular,
            _ => ambient + total.diffuse + total.specular,
        };
        radiance * settings.exposure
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

//! Procedural shapes, named on the command line and in scene files as
//! `NAME[:KEY=VALUE,...]`, e.g. `sphere:stacks=32,slices=64`.

use std::f32::consts::PI;

use glam::Vec3;

use super::error::{InvalidValue, Number};
use super::mesh::{Mesh, Vertex};

/// A parsed shape description.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A unit UV sphere at the origin: `stacks` bands of latitude, `slices` of longitude.
    Sphere {
        /// Bands from pole to pole (at least 2).
        stacks: u32,
        /// Segments around the equator (at least 3).
        slices: u32,
    },
    /// A square in the XZ plane at y = 0 facing +Y, centred on the origin, of edge
    /// `size`, cut into `segments` × `segments` quads.
    Plane {
        /// Edge length.
        size: f32,
        /// Quads along each edge (at least 1).
        segments: u32,
    },
    /// A cube of edge `size` centred on the origin, each face its own four corners
    /// with the face normal: the edges are sharp.
    Cube {
        /// Edge length.
        size: f32,
    },
    /// A unit sphere made by splitting the icosahedron's faces `subdivisions` times:
    /// triangles of nearly equal size everywhere, unlike the UV sphere's.
    Icosphere {
        /// Times each triangle is split into four (0 is the icosahedron).
        subdivisions: u32,
    },
    /// A torus around the Y axis: a tube of radius `minor` whose centre runs on a
    /// circle of radius `major`.
    Torus {
        /// Radius of the circle through the tube's centre.
        major: f32,
        /// Radius of the tube.
        minor: f32,
        /// Segments around the Y axis.
        rings: u32,
        /// Segments around the tube.
        sides: u32,
    },
    /// A cylinder around the Y axis, `height` tall, centred on the origin. The side is
    /// smooth; the caps are flat, with their own vertices at the rim, so the rim is a
    /// sharp edge (the lecture's example of cloned vertices).
    Cylinder {
        /// Radius.
        radius: f32,
        /// Height.
        height: f32,
        /// Segments around the axis (at least 3).
        segments: u32,
        /// Whether the ends are closed.
        caps: bool,
    },
}

/// The shape names `Shape::parse` knows, for help texts.
pub const SHAPE_NAMES: &[&str] = &["sphere", "plane", "cube", "icosphere", "torus", "cylinder"];

impl Shape {
    /// Parses `NAME[:KEY=VALUE,...]`. `Ok(None)` when NAME is no shape (then the text is
    /// a file name); an error when it is a shape with bad parameters.
    pub fn parse(spec: &str) -> Result<Option<Shape>, InvalidValue> {
        let (name, params) = spec.split_once(':').unwrap_or((spec, ""));
        if !SHAPE_NAMES.contains(&name) {
            return Ok(None);
        }
        let mut params = Params::parse(spec, params)?;
        let shape = match name {
            "sphere" => Shape::Sphere {
                stacks: params.count("stacks", 32, 2, 4096)?,
                slices: params.count("slices", 64, 3, 8192)?,
            },
            "plane" => Shape::Plane {
                size: params.number("size", 2.0, 1e-6, 1e6)? as f32,
                segments: params.count("segments", 1, 1, 4096)?,
            },
            "cube" => Shape::Cube {
                size: params.number("size", 2.0, 1e-6, 1e6)? as f32,
            },
            "icosphere" => Shape::Icosphere {
                subdivisions: params.count("subdivisions", 3, 0, 7)?,
            },
            "torus" => Shape::Torus {
                major: params.number("major", 1.0, 1e-6, 1e6)? as f32,
                minor: params.number("minor", 0.35, 1e-6, 1e6)? as f32,
                rings: params.count("rings", 48, 3, 8192)?,
                sides: params.count("sides", 24, 3, 8192)?,
            },
            "cylinder" => Shape::Cylinder {
                radius: params.number("radius", 1.0, 1e-6, 1e6)? as f32,
                height: params.number("height", 2.0, 1e-6, 1e6)? as f32,
                segments: params.count("segments", 32, 3, 8192)?,
                caps: params.count("caps", 1, 0, 1)? == 1,
            },
            _ => unreachable!("every name in SHAPE_NAMES has a branch"),
        };
        params.finish()?;
        Ok(Some(shape))
    }

    /// About how many bytes its mesh takes on the CPU, with room for the GPU's copy
    /// and a faceted one (what a render of it may hold at once).
    pub fn bytes(&self) -> u64 {
        let (vertices, triangles): (u64, u64) = match *self {
            Shape::Sphere { stacks, slices } => (
                u64::from(stacks + 1) * u64::from(slices + 1),
                2 * u64::from(stacks) * u64::from(slices),
            ),
            Shape::Plane { segments, .. } => {
                let s = u64::from(segments);
                ((s + 1) * (s + 1), 2 * s * s)
            }
            Shape::Cube { .. } => (24, 12),
            Shape::Icosphere { subdivisions } => {
                let faces = 20 * 4u64.pow(subdivisions);
                (faces / 2 + 2 + faces, faces)
            }
            Shape::Torus { rings, sides, .. } => (
                u64::from(rings + 1) * u64::from(sides + 1),
                2 * u64::from(rings) * u64::from(sides),
            ),
            Shape::Cylinder { segments, .. } => {
                let s = u64::from(segments);
                (6 * (s + 1), 4 * s)
            }
        };
        let mesh = vertices * std::mem::size_of::<super::Vertex>() as u64 + triangles * 12;
        // The mesh, its staging and device copies, and a faceted copy of each triangle's
        // own three vertices.
        3 * mesh + triangles * 3 * std::mem::size_of::<super::Vertex>() as u64
    }

    /// [`Shape::mesh`], refused up front when it would take more memory than there
    /// is (`spec` names it in the message).
    pub fn build(&self, spec: &str) -> Result<Mesh, crate::memory::MemoryError> {
        crate::memory::reserve(|| format!("the shape `{spec}`"), self.bytes())?;
        Ok(self.mesh())
    }

    /// Builds the mesh, with exact normals and tangents along increasing u.
    pub fn mesh(&self) -> Mesh {
        match *self {
            Shape::Sphere { stacks, slices } => uv_sphere(stacks, slices),
            Shape::Plane { size, segments } => plane(size, segments),
            Shape::Cube { size } => cube(size),
            Shape::Icosphere { subdivisions } => icosphere(subdivisions),
            Shape::Torus {
                major,
                minor,
                rings,
                sides,
            } => torus(major, minor, rings, sides),
            Shape::Cylinder {
                radius,
                height,
                segments,
                caps,
            } => cylinder(radius, height, segments, caps),
        }
    }
}

/// The `KEY=VALUE` list of a shape, consumed key by key.
struct Params<'a> {
    spec: &'a str,
    values: Vec<(&'a str, f64)>,
}

impl<'a> Params<'a> {
    fn parse(spec: &'a str, list: &'a str) -> Result<Self, InvalidValue> {
        let mut values = Vec::new();
        let pairs = crate::spec::key_values(list.split(',').filter(|p| !p.is_empty()), spec)
            .map_err(|e| e.to_string())?;
        for (key, value) in pairs {
            let number = value
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    format!("shape `{spec}`: `{key}` must be a number, not `{value}`")
                })?;
            values.push((key, number));
        }
        Ok(Params { spec, values })
    }

    fn number(&mut self, key: &str, default: f64, min: f64, max: f64) -> Result<f64, InvalidValue> {
        let value = match self.values.iter().position(|(k, _)| *k == key) {
            Some(i) => self.values.remove(i).1,
            None => default,
        };
        if (min..=max).contains(&value) {
            Ok(value)
        } else {
            Err(format!(
                "shape `{}`: `{key}` must be in {min}..={max}, not {}",
                self.spec,
                Number(value)
            )
            .into())
        }
    }

    fn count(&mut self, key: &str, default: u32, min: u32, max: u32) -> Result<u32, InvalidValue> {
        let value = self.number(key, f64::from(default), f64::from(min), f64::from(max))?;
        if value.fract() == 0.0 {
            Ok(value as u32)
        } else {
            Err(format!(
                "shape `{}`: `{key}` must be a whole number, not {}",
                self.spec,
                Number(value)
            )
            .into())
        }
    }

    /// Refuses keys no shape parameter took.
    fn finish(self) -> Result<(), InvalidValue> {
        match self.values.first() {
            Some((key, _)) => {
                Err(format!("shape `{}`: unknown parameter `{key}`", self.spec).into())
            }
            None => Ok(()),
        }
    }
}

/// A parametric surface sampled on a grid of `columns` × `rows` quads over (u, v) in
/// [0, 1]²; `at(u, v)` gives the position, the unit normal and the unit tangent
/// (along increasing u). The surface must be oriented so that ∂p/∂v × ∂p/∂u points
/// along the normal: then each quad's triangles are counter-clockwise seen from the
/// side the normal points to. Triangles that collapse (at a pole, a cone's tip) are
/// left out; the vertices of a seam are kept twice, each with its own u.
fn grid(columns: u32, rows: u32, at: impl Fn(f32, f32) -> (Vec3, Vec3, Vec3)) -> Mesh {
    let row = columns + 1;
    let mut vertices = Vec::with_capacity((row * (rows + 1)) as usize);
    for j in 0..=rows {
        for i in 0..=columns {
            let (u, v) = (i as f32 / columns as f32, j as f32 / rows as f32);
            let (position, normal, tangent) = at(u, v);
            vertices.push(Vertex {
                position: position.to_array(),
                normal: normal.to_array(),
                uv: [u, v],
                tangent: [tangent.x, tangent.y, tangent.z, 0.0],
            });
        }
    }
    let mut indices = Vec::with_capacity((columns * rows * 6) as usize);
    for j in 0..rows {
        for i in 0..columns {
            // a─d   a = (i, j), b one step along v, c diagonal, d one step along u.
            // │ │
            // b─c
            let a = j * row + i;
            let (b, c, d) = (a + row, a + row + 1, a + 1);
            for triangle in [[a, b, c], [a, c, d]] {
                let [pa, pb, pc] = triangle.map(|k| Vec3::from(vertices[k as usize].position));
                // Collapsed: two corners (nearly, in floating point) at one point.
                let edges = [pb - pa, pc - pb, pa - pc].map(Vec3::length);
                let longest = edges.iter().cloned().fold(0.0, f32::max);
                if edges.iter().all(|&e| e > 1e-5 * longest) {
                    indices.extend(triangle);
                }
            }
        }
    }
    let mut mesh = Mesh { vertices, indices };
    set_handedness(&mut mesh);
    mesh
}

/// Sets each tangent's handedness from the direction in which v grows, taken from the
/// triangles: w = +1 when the bitangent along increasing v is n × t, −1 otherwise.
fn set_handedness(mesh: &mut Mesh) {
    let mut derived = mesh.clone();
    derived.compute_tangents();
    for (vertex, d) in mesh.vertices.iter_mut().zip(&derived.vertices) {
        vertex.tangent[3] = d.tangent[3];
    }
}

/// The angle u of a full turn, in radians, with u = 1 exactly the angle of u = 0, so
/// that the two vertices of a seam have bit-identical positions (and are recognised as
/// one point when normals are averaged).
fn turn(u: f32) -> f32 {
    2.0 * PI * u.rem_euclid(1.0)
}

/// A square in the XZ plane facing +Y: u along +X, v along +Z, tangent +X; seen from
/// above with −Z up the image, v grows down it as texture rows do.
fn plane(size: f32, segments: u32) -> Mesh {
    grid(segments, segments, |u, v| {
        (
            Vec3::new((u - 0.5) * size, 0.0, (v - 0.5) * size),
            Vec3::Y,
            Vec3::X,
        )
    })
}

/// A unit sphere, +Y at the top, texture u running with longitude (0 at +Z, rising
/// towards +X) and v from 0 at the north pole to 1 at the south pole. Normals and
/// tangents are the exact ones of the sphere (the tangent is ∂p/∂φ normalised, defined
/// at the poles too). The pole rows keep one vertex per slice so that each carries its
/// own u.
fn uv_sphere(stacks: u32, slices: u32) -> Mesh {
    grid(slices, stacks, |u, v| {
        let (theta, phi) = (PI * v, turn(u));
        let p = Vec3::new(
            theta.sin() * phi.sin(),
            theta.cos(),
            theta.sin() * phi.cos(),
        );
        (p, p, Vec3::new(phi.cos(), 0.0, -phi.sin()))
    })
}

/// A torus around Y: u runs around the axis, v around the tube (from the outer
/// equator over the top).
fn torus(major: f32, minor: f32, rings: u32, sides: u32) -> Mesh {
    grid(rings, sides, |u, v| {
        // ψ runs downwards with v so that ∂p/∂v × ∂p/∂u points out of the tube.
        let (phi, psi) = (turn(u), -turn(v));
        let around = Vec3::new(phi.sin(), 0.0, phi.cos());
        let normal = around * psi.cos() + Vec3::Y * psi.sin();
        let position = around * major + normal * minor;
        (position, normal, Vec3::new(phi.cos(), 0.0, -phi.sin()))
    })
}

/// A cube: six faces, each a quad of its own. A face with outward normal n and u along
/// a has v along a × n, so that ∂p/∂v × ∂p/∂u = n; a is chosen so that each face's
/// texture reads the right way round from outside.
fn cube(size: f32) -> Mesh {
    let faces = [
        (Vec3::X, Vec3::NEG_Z),
        (Vec3::NEG_X, Vec3::Z),
        (Vec3::Y, Vec3::X),
        (Vec3::NEG_Y, Vec3::X),
        (Vec3::Z, Vec3::X),
        (Vec3::NEG_Z, Vec3::NEG_X),
    ];
    let mut mesh = Mesh::default();
    for (n, a) in faces {
        let b = a.cross(n);
        let face = grid(1, 1, |u, v| {
            (size * (0.5 * n + (u - 0.5) * a + (v - 0.5) * b), n, a)
        });
        mesh.append(&face);
    }
    mesh
}

/// A cylinder: a smooth side (u around, v from top to bottom) and two flat caps of
/// their own (u around, v from the centre out), which repeat the rim's positions with
/// the caps' normals.
fn cylinder(radius: f32, height: f32, segments: u32, caps: bool) -> Mesh {
    let half = height / 2.0;
    let around = |u: f32| {
        let phi = turn(u);
        (
            Vec3::new(phi.sin(), 0.0, phi.cos()),
            Vec3::new(phi.cos(), 0.0, -phi.sin()),
        )
    };
    let mut mesh = grid(segments, 1, |u, v| {
        let (out, east) = around(u);
        (out * radius + Vec3::Y * (half - height * v), out, east)
    });
    if caps {
        for top in [true, false] {
            // Both caps run eastwards with u, at the side's very angles so the rims'
            // positions match the side's bit for bit; v runs out to the rim on the top
            // cap and in from it on the bottom one, which turns the bottom one over.
            let (y, normal) = if top {
                (half, Vec3::Y)
            } else {
                (-half, Vec3::NEG_Y)
            };
            let mut cap = grid(segments, 1, |u, v| {
                let (out, east) = around(u);
                let reach = if top { v } else { 1.0 - v };
                (out * (radius * reach) + Vec3::Y * y, normal, east)
            });
            // Planar texture coordinates across the cap.
            for vertex in &mut cap.vertices {
                vertex.uv = [
                    0.5 + 0.5 * vertex.position[0] / radius,
                    0.5 + 0.5 * vertex.position[2] / radius,
                ];
            }
            set_handedness(&mut cap);
            mesh.append(&cap);
        }
    }
    mesh
}

/// A unit icosphere with texture coordinates from longitude and latitude, as the UV
/// sphere's. Triangles across the seam at u = 0 = 1 get vertices of their own with u
/// past 1, and each pole vertex takes, per triangle, the u of the triangle's middle.
fn icosphere(subdivisions: u32) -> Mesh {
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    let mut positions: Vec<Vec3> = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .map(|(x, y, z)| Vec3::new(x, y, z).normalize())
    .to_vec();
    let mut triangles: Vec<[usize; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..subdivisions {
        let mut midpoints = std::collections::HashMap::new();
        let mut midpoint = |a: usize, b: usize, positions: &mut Vec<Vec3>| {
            *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
                positions.push(((positions[a] + positions[b]) / 2.0).normalize());
                positions.len() - 1
            })
        };
        triangles = triangles
            .iter()
            .flat_map(|&[a, b, c]| {
                let (ab, bc, ca) = (
                    midpoint(a, b, &mut positions),
                    midpoint(b, c, &mut positions),
                    midpoint(c, a, &mut positions),
                );
                [[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]
            })
            .collect();
    }
    let longitude = |p: Vec3| (p.x.atan2(p.z) / (2.0 * PI)).rem_euclid(1.0);
    let is_pole = |p: Vec3| p.x.abs() < 1e-6 && p.z.abs() < 1e-6;
    let mut mesh = Mesh::default();
    let mut welded = std::collections::HashMap::new();
    for triangle in triangles {
        let corners = triangle.map(|i| positions[i]);
        let mut us = corners.map(longitude);
        // Across the seam: lift the small u past 1 so the triangle does not span the map.
        if us.iter().cloned().fold(f32::MIN, f32::max) - us.iter().cloned().fold(f32::MAX, f32::min)
            > 0.5
        {
            us = us.map(|u| if u < 0.5 { u + 1.0 } else { u });
        }
        let others: Vec<f32> = (0..3)
            .filter(|&k| !is_pole(corners[k]))
            .map(|k| us[k])
            .collect();
        for k in 0..3 {
            let p = corners[k];
            let u = if is_pole(p) {
                others.iter().sum::<f32>() / others.len() as f32
            } else {
                us[k]
            };
            let v = p.y.clamp(-1.0, 1.0).acos() / PI;
            let key = (p.to_array().map(f32::to_bits), u.to_bits());
            let index = *welded.entry(key).or_insert_with(|| {
                let phi = 2.0 * PI * u;
                mesh.vertices.push(Vertex {
                    position: p.to_array(),
                    normal: p.to_array(),
                    uv: [u, v],
                    tangent: [phi.cos(), 0.0, -phi.sin(), 0.0],
                });
                mesh.vertices.len() as u32 - 1
            });
            mesh.indices.push(index);
        }
    }
    set_handedness(&mut mesh);
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn parses_names_and_parameters() {
        assert_eq!(
            Shape::parse("sphere:stacks=8,slices=16"),
            Ok(Some(Shape::Sphere {
                stacks: 8,
                slices: 16
            }))
        );
        assert_eq!(
            Shape::parse("sphere"),
            Ok(Some(Shape::Sphere {
                stacks: 32,
                slices: 64
            }))
        );
        assert_eq!(Shape::parse("bunny.obj"), Ok(None));
        assert!(Shape::parse("sphere:stacks=1").is_err());
        assert!(
            Shape::parse("sphere:radius=2")
                .unwrap_err()
                .0
                .contains("radius")
        );
        assert!(Shape::parse("sphere:stacks=x").is_err());
        assert!(Shape::parse("sphere:stacks=2.5").is_err());
        assert_eq!(
            Shape::parse("plane:size=4,segments=8"),
            Ok(Some(Shape::Plane {
                size: 4.0,
                segments: 8
            }))
        );
    }

    #[test]
    fn sphere_tangents_match_the_uv_derived_ones() {
        let analytic = Shape::Sphere {
            stacks: 16,
            slices: 32,
        }
        .mesh();
        let mut derived = analytic.clone();
        derived.compute_tangents();
        // Away from the poles, where the uv-derived ones are averaged over fewer faces.
        for (a, d) in analytic.vertices.iter().zip(&derived.vertices) {
            if a.position[1].abs() > 0.9 {
                continue;
            }
            let ta = Vec3::new(a.tangent[0], a.tangent[1], a.tangent[2]);
            let td = Vec3::new(d.tangent[0], d.tangent[1], d.tangent[2]);
            assert!(ta.dot(td) > 0.99, "{ta} vs {td} at {:?}", a.position);
            assert_eq!(a.tangent[3], d.tangent[3]);
        }
    }

    #[test]
    fn plane_faces_up_with_uv_derived_tangents() {
        let mesh = Shape::Plane {
            size: 2.0,
            segments: 3,
        }
        .mesh();
        assert_eq!(mesh.validate(), Ok(()));
        assert_eq!(mesh.triangle_count(), 18);
        for t in mesh.indices.chunks_exact(3) {
            let [a, b, c] =
                [t[0], t[1], t[2]].map(|i| Vec3::from(mesh.vertices[i as usize].position));
            assert!((b - a).cross(c - a).y > 0.0);
        }
        let mut derived = mesh.clone();
        derived.compute_tangents();
        assert_eq!(derived.vertices, mesh.vertices);
    }

    /// Every triangle's winding agrees with its vertices' normals, normals are unit
    /// length, tangents are unit length and orthogonal to them.
    fn assert_well_formed(name: &str, mesh: &Mesh) {
        assert_eq!(mesh.validate(), Ok(()), "{name}");
        for t in mesh.indices.chunks_exact(3) {
            let [a, b, c] = [t[0], t[1], t[2]].map(|i| mesh.vertices[i as usize]);
            let face = (Vec3::from(b.position) - Vec3::from(a.position))
                .cross(Vec3::from(c.position) - Vec3::from(a.position));
            let normals = Vec3::from(a.normal) + Vec3::from(b.normal) + Vec3::from(c.normal);
            assert!(
                face.dot(normals) > 0.0,
                "{name}: triangle {t:?} winds against its normals"
            );
        }
        for v in &mesh.vertices {
            let (n, t) = (
                Vec3::from(v.normal),
                Vec3::new(v.tangent[0], v.tangent[1], v.tangent[2]),
            );
            assert!(
                (n.length() - 1.0).abs() < 1e-4 && (t.length() - 1.0).abs() < 1e-4,
                "{name}: {v:?}"
            );
            assert!(
                n.dot(t).abs() < 1e-4,
                "{name}: tangent not orthogonal at {:?}",
                v.position
            );
            assert!(v.tangent[3] == 1.0 || v.tangent[3] == -1.0);
        }
    }

    #[test]
    fn every_shape_is_well_formed() {
        let shapes = [
            "sphere:stacks=6,slices=8",
            "plane:segments=3",
            "cube",
            "icosphere:subdivisions=2",
            "torus:rings=12,sides=8",
            "cylinder:segments=10",
            "cylinder:segments=10,caps=0",
        ];
        for spec in shapes {
            let shape = Shape::parse(spec).unwrap().unwrap();
            assert_well_formed(spec, &shape.mesh());
        }
    }

    #[test]
    fn shapes_have_the_expected_size_and_counts() {
        let cube = Shape::Cube { size: 2.0 }.mesh();
        assert_eq!((cube.vertices.len(), cube.triangle_count()), (24, 12));
        let bounds = cube.bounds().unwrap();
        assert_eq!(
            (bounds.min, bounds.max),
            (Vec3::splat(-1.0), Vec3::splat(1.0))
        );
        let ico = Shape::Icosphere { subdivisions: 2 }.mesh();
        assert_eq!(ico.triangle_count(), 20 * 16);
        assert!(
            ico.vertices
                .iter()
                .all(|v| (Vec3::from(v.position).length() - 1.0).abs() < 1e-5)
        );
        let torus = Shape::Torus {
            major: 1.0,
            minor: 0.25,
            rings: 16,
            sides: 8,
        }
        .mesh();
        assert_eq!(torus.triangle_count(), 2 * 16 * 8);
        let b = torus.bounds().unwrap();
        assert!((b.max.x - 1.25).abs() < 1e-5 && (b.max.y - 0.25).abs() < 1e-5);
        let cylinder = Shape::Cylinder {
            radius: 0.5,
            height: 3.0,
            segments: 8,
            caps: true,
        }
        .mesh();
        // Side 2·8 triangles; each cap a fan of 8 (the centre row collapses).
        assert_eq!(cylinder.triangle_count(), 16 + 8 + 8);
        let b = cylinder.bounds().unwrap();
        assert!((b.max.y - 1.5).abs() < 1e-6 && (b.max.z - 0.5).abs() < 1e-6);
    }

    #[test]
    fn sphere_triangles_face_outwards() {
        let mesh = Shape::Sphere {
            stacks: 6,
            slices: 8,
        }
        .mesh();
        assert_eq!(mesh.validate(), Ok(()));
        assert_eq!(mesh.triangle_count(), 2 * 8 * (6 - 1));
        for t in mesh.indices.chunks_exact(3) {
            let [a, b, c] =
                [t[0], t[1], t[2]].map(|i| Vec3::from(mesh.vertices[i as usize].position));
            let normal = (b - a).cross(c - a);
            let centroid = (a + b + c) / 3.0;
            assert!(normal.dot(centroid) > 0.0, "triangle {t:?} faces inwards");
        }
    }
}

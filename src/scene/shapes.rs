//! Procedural shapes, named on the command line and in scene files as
//! `NAME[:KEY=VALUE,...]`, e.g. `sphere:stacks=32,slices=64`.

use std::f32::consts::PI;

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
}

/// The shape names `Shape::parse` knows, for help texts.
pub const SHAPE_NAMES: &[&str] = &["sphere", "plane"];

impl Shape {
    /// Parses `NAME[:KEY=VALUE,...]`. `Ok(None)` when NAME is no shape (then the text is
    /// a file name); an error when it is a shape with bad parameters.
    pub fn parse(spec: &str) -> Result<Option<Shape>, String> {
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
            _ => unreachable!("every name in SHAPE_NAMES has a branch"),
        };
        params.finish()?;
        Ok(Some(shape))
    }

    /// Builds the mesh.
    pub fn mesh(&self) -> Mesh {
        match *self {
            Shape::Sphere { stacks, slices } => uv_sphere(stacks, slices),
            Shape::Plane { size, segments } => plane(size, segments),
        }
    }
}

/// The `KEY=VALUE` list of a shape, consumed key by key.
struct Params<'a> {
    spec: &'a str,
    values: Vec<(&'a str, f64)>,
}

impl<'a> Params<'a> {
    fn parse(spec: &'a str, list: &'a str) -> Result<Self, String> {
        let mut values = Vec::new();
        for pair in list.split(',').filter(|p| !p.is_empty()) {
            let (key, value) = pair
                .split_once('=')
                .ok_or_else(|| format!("shape `{spec}`: `{pair}` is not KEY=VALUE"))?;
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

    fn number(&mut self, key: &str, default: f64, min: f64, max: f64) -> Result<f64, String> {
        let value = match self.values.iter().position(|(k, _)| *k == key) {
            Some(i) => self.values.remove(i).1,
            None => default,
        };
        if (min..=max).contains(&value) {
            Ok(value)
        } else {
            Err(format!(
                "shape `{}`: `{key}` must be in {min}..={max}, not {value}",
                self.spec
            ))
        }
    }

    fn count(&mut self, key: &str, default: u32, min: u32, max: u32) -> Result<u32, String> {
        let value = self.number(key, f64::from(default), f64::from(min), f64::from(max))?;
        if value.fract() == 0.0 {
            Ok(value as u32)
        } else {
            Err(format!(
                "shape `{}`: `{key}` must be a whole number, not {value}",
                self.spec
            ))
        }
    }

    /// Refuses keys no shape parameter took.
    fn finish(self) -> Result<(), String> {
        match self.values.first() {
            Some((key, _)) => Err(format!("shape `{}`: unknown parameter `{key}`", self.spec)),
            None => Ok(()),
        }
    }
}

/// A square in the XZ plane facing +Y: u along +X, v along +Z, tangent +X; seen from
/// above with −Z up the image, v grows down it as texture rows do.
fn plane(size: f32, segments: u32) -> Mesh {
    let row = segments + 1;
    let mut vertices = Vec::with_capacity((row * row) as usize);
    for j in 0..=segments {
        for i in 0..=segments {
            let (u, v) = (i as f32 / segments as f32, j as f32 / segments as f32);
            vertices.push(Vertex {
                position: [(u - 0.5) * size, 0.0, (v - 0.5) * size],
                normal: [0.0, 1.0, 0.0],
                uv: [u, v],
                // n × t = Y × X = −Z, and v grows along +Z: handedness −1.
                tangent: [1.0, 0.0, 0.0, -1.0],
            });
        }
    }
    let mut indices = Vec::with_capacity((segments * segments * 6) as usize);
    for j in 0..segments {
        for i in 0..segments {
            // a = (i, j), b one step along +Z, c diagonal, d one step along +X;
            // counter-clockwise seen from +Y.
            let a = j * row + i;
            let (b, c, d) = (a + row, a + row + 1, a + 1);
            indices.extend([a, b, c, a, c, d]);
        }
    }
    Mesh { vertices, indices }
}

/// A unit sphere, +Y at the top, texture u running with longitude (0 at +Z, rising
/// towards +X) and v from 0 at the north pole to 1 at the south pole. Normals and
/// tangents are the exact ones of the sphere. The pole rows keep one vertex per slice
/// so that each carries its own u.
fn uv_sphere(stacks: u32, slices: u32) -> Mesh {
    let mut vertices = Vec::with_capacity(((stacks + 1) * (slices + 1)) as usize);
    for i in 0..=stacks {
        let theta = PI * i as f32 / stacks as f32;
        for j in 0..=slices {
            let phi = 2.0 * PI * j as f32 / slices as f32;
            let p = [
                theta.sin() * phi.sin(),
                theta.cos(),
                theta.sin() * phi.cos(),
            ];
            // ∂p/∂φ (increasing u) normalised, defined at the poles too; v grows with θ,
            // southwards, and (n × t) points north, so the handedness is -1.
            let tangent = [phi.cos(), 0.0, -phi.sin(), -1.0];
            vertices.push(Vertex {
                position: p,
                normal: p,
                uv: [j as f32 / slices as f32, i as f32 / stacks as f32],
                tangent,
            });
        }
    }
    let row = slices + 1;
    let mut indices = Vec::with_capacity((stacks * slices * 6) as usize);
    for i in 0..stacks {
        for j in 0..slices {
            // a─d   a is up-left of the quad seen from outside, c down-right.
            // │ │
            // b─c
            let a = i * row + j;
            let (b, c, d) = (a + row, a + row + 1, a + 1);
            if i != stacks - 1 {
                indices.extend([a, b, c]);
            }
            if i != 0 {
                indices.extend([a, c, d]);
            }
        }
    }
    Mesh { vertices, indices }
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

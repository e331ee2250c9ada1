//! The directions a BRDF is evaluated at: a quadrature of the outgoing hemisphere for
//! each incoming direction (for the albedo integral), and random pairs (for
//! reciprocity). Every direction is a unit vector in the surface's own frame: normal
//! +z, tangent +x, bitangent +y, as `shaders/brdf_eval.comp` takes them.

use std::f64::consts::PI;

use glam::{DVec3, Vec3};

/// A direction towards the light `s` (ωi) and one towards the viewer `v` (ωo).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DirectionPair {
    /// Unit vector towards the light.
    pub s: Vec3,
    /// Unit vector towards the viewer.
    pub v: Vec3,
}

impl DirectionPair {
    /// The same pair with the roles of light and viewer exchanged.
    pub fn swapped(self) -> Self {
        DirectionPair {
            s: self.v,
            v: self.s,
        }
    }
}

/// The incoming direction at polar angle `theta_i` (radians) from the normal, in the
/// plane of the normal and the tangent: (sin θi, 0, cos θi).
pub fn incoming(theta_i: f64) -> DVec3 {
    DVec3::new(theta_i.sin(), 0.0, theta_i.cos())
}

/// Nodes and weights for integrals over the outgoing hemisphere:
/// ∫ g(ωo) cos θo dωo ≈ Σ weight_j · g(direction_j).
#[derive(Debug, Clone, PartialEq)]
pub struct Quadrature {
    /// Unit outgoing directions, all above the surface.
    pub directions: Vec<Vec3>,
    /// dω · cos θo of each direction.
    pub weights: Vec<f64>,
    /// dω alone of each direction (for integrals without the cosine).
    pub solid_angles: Vec<f64>,
}

/// A quadrature of the outgoing hemisphere in spherical coordinates (θ′, φ′) about
/// the mirror direction r of `omega_i`, where specular lobes peak, with θ′ = π·t² so
/// that the nodes crowd towards r: a narrow lobe is sampled by many of them however
/// far from the normal it lies. Midpoint rule with `rings` values of t and 2·`rings`
/// azimuths; nodes below the horizon are dropped (the BRDF is zero there).
///
/// The integrand f_r·cos θo falls continuously to zero at the horizon for every model
/// shadelab has, so dropping the nodes below it costs no more than a kink does: the
/// tests in this module show Lambert's albedo exact to 0.1% at 96 rings.
pub fn about_mirror(omega_i: DVec3, rings: usize) -> Quadrature {
    let rings = rings.max(2);
    let azimuths = 2 * rings;
    let r = DVec3::new(-omega_i.x, -omega_i.y, omega_i.z);
    let (e1, e2) = r.any_orthonormal_pair();
    let dt = 1.0 / rings as f64;
    let dphi = 2.0 * PI / azimuths as f64;
    let mut quadrature = Quadrature {
        directions: Vec::with_capacity(rings * azimuths),
        weights: Vec::with_capacity(rings * azimuths),
        solid_angles: Vec::with_capacity(rings * azimuths),
    };
    for i in 0..rings {
        let t = (i as f64 + 0.5) * dt;
        let theta = PI * t * t;
        // dω = sin θ′ dθ′ dφ′ and dθ′ = 2π·t dt.
        let solid_angle = theta.sin() * 2.0 * PI * t * dt * dphi;
        for j in 0..azimuths {
            let phi = (j as f64 + 0.5) * dphi;
            let w = r * theta.cos() + (e1 * phi.cos() + e2 * phi.sin()) * theta.sin();
            if w.z <= 0.0 {
                continue;
            }
            quadrature.directions.push(w.as_vec3());
            quadrature.weights.push(solid_angle * w.z);
            quadrature.solid_angles.push(solid_angle);
        }
    }
    quadrature
}

/// The directions at least this far above the horizon (cos θ ≥ sin 1°) make the random
/// pairs: nearer to it both the renderer and the reference clamp n·v, and a clamp
/// applied to only one of the two directions is not a property of the model.
const MIN_COS: f64 = 0.017_452_406;

/// `count` pairs of directions drawn uniformly (in solid angle) from the hemisphere
/// above the surface, the same for the same `seed`.
pub fn random_pairs(count: usize, seed: u64) -> Vec<DirectionPair> {
    let mut random = SplitMix64(seed);
    let mut direction = || {
        // Uniform in solid angle: cos θ uniform, φ uniform.
        let z = MIN_COS + (1.0 - MIN_COS) * random.unit();
        let phi = 2.0 * PI * random.unit();
        let planar = (1.0 - z * z).max(0.0).sqrt();
        DVec3::new(planar * phi.cos(), planar * phi.sin(), z).as_vec3()
    };
    (0..count)
        .map(|_| DirectionPair {
            s: direction(),
            v: direction(),
        })
        .collect()
}

/// SplitMix64 (Steele, Lea and Flood 2014): a tiny, well-mixed generator, enough for
/// drawing directions reproducibly.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_quadrature_integrates_the_cosine_to_pi_from_any_incidence() {
        // ∫ cos θo dω = π: Lambert's albedo, the check of every node and weight.
        for degrees in [0.0f64, 30.0, 60.0, 85.0, 89.0] {
            let q = about_mirror(incoming(degrees.to_radians()), 96);
            let total: f64 = q.weights.iter().sum();
            assert!((total / PI - 1.0).abs() < 1e-3, "θi = {degrees}°: {total}");
            let hemisphere: f64 = q.solid_angles.iter().sum();
            assert!(
                (hemisphere / (2.0 * PI) - 1.0).abs() < 1e-2,
                "θi = {degrees}°: {hemisphere}"
            );
        }
    }

    #[test]
    fn the_quadrature_resolves_a_narrow_lobe_round_the_mirror_direction() {
        // ∫ (r·ω)^p cos θo dω at normal incidence is 2π/(p + 2), even for p = 2000.
        for p in [1.0f64, 8.0, 100.0, 2000.0] {
            let q = about_mirror(incoming(0.0), 96);
            let total: f64 = q
                .directions
                .iter()
                .zip(&q.weights)
                .map(|(w, weight)| f64::from(w.z).powf(p) * weight)
                .sum();
            let exact = 2.0 * PI / (p + 2.0);
            assert!(
                (total / exact - 1.0).abs() < 2e-3,
                "p = {p}: {total} vs {exact}"
            );
        }
    }

    #[test]
    fn a_narrow_lobe_off_the_normal_weighs_the_cosine_where_the_lobe_lies() {
        // Away from the horizon, ∫ (r·ω)^p cos θo dω = (n·r)·2π/(p + 2): the part of
        // n across r integrates to zero round r. Here the grid's cells are cut by the
        // horizon, unlike at normal incidence.
        for (degrees, p) in [(60.0f64, 2000.0f64), (45.0, 300.0), (75.0, 5000.0)] {
            let omega_i = incoming(degrees.to_radians());
            let q = about_mirror(omega_i, 96);
            let r = DVec3::new(-omega_i.x, 0.0, omega_i.z);
            let total: f64 = q
                .directions
                .iter()
                .zip(&q.weights)
                .map(|(w, weight)| w.as_dvec3().dot(r).max(0.0).powf(p) * weight)
                .sum();
            let exact = r.z * 2.0 * PI / (p + 2.0);
            assert!(
                (total / exact - 1.0).abs() < 3e-3,
                "θi = {degrees}°, p = {p}: {total} vs {exact}"
            );
        }
    }

    #[test]
    fn random_pairs_are_unit_above_the_surface_and_reproducible() {
        let pairs = random_pairs(1000, 7);
        assert_eq!(pairs, random_pairs(1000, 7));
        assert_ne!(pairs, random_pairs(1000, 8));
        for pair in &pairs {
            for w in [pair.s, pair.v] {
                assert!((w.length() - 1.0).abs() < 1e-5 && f64::from(w.z) >= MIN_COS - 1e-6);
            }
        }
        // Uniform in solid angle: the mean of cos θ is (1 + MIN_COS)/2.
        let mean = pairs.iter().map(|p| f64::from(p.s.z)).sum::<f64>() / 1000.0;
        assert!((mean - 0.51).abs() < 0.03, "{mean}");
    }
}

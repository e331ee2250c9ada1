//! The reflection models again, in Rust, written from the formulas of
//! `docs/models/` and not from the GLSL: where a model has two common forms the
//! other one is used here (Smith G through Λ rather than the visibility term,
//! Oren-Nayar through its angles, Beckmann D through tan θh), so a slip in either
//! shows as a difference between the two backends.
//!
//! Each function returns the reflected light per unit of incident radiance, split into
//! diffuse and specular lobes, with the cosine of incidence applied, as the GLSL does.

use std::f32::consts::PI;

use glam::Vec3;

use crate::scene::material::MIN_ALPHA;
use crate::scene::{Brdf, Material};

/// n·v is kept above this (`MIN_COS_VIEW` in `shaders/include/brdf.glsl`).
pub const MIN_COS_VIEW: f32 = 1e-4;

/// Light reflected towards the viewer per unit incident radiance.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Lobes {
    /// The diffuse lobe.
    pub diffuse: Vec3,
    /// The specular lobe.
    pub specular: Vec3,
}

/// The local frame at a lit point: unit normal, tangent and bitangent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Normal.
    pub n: Vec3,
    /// Tangent, along increasing u.
    pub t: Vec3,
    /// Bitangent, along increasing v.
    pub b: Vec3,
}

/// The reflection of `m`'s model for light arriving from unit direction `s` and seen
/// from unit direction `v`. A mirror reflects no light source: zero.
pub fn reflect_light(m: &Material, frame: &Frame, s: Vec3, v: Vec3) -> Lobes {
    let n = frame.n;
    let cos_i = n.dot(s);
    if cos_i <= 0.0 {
        return Lobes::default();
    }
    let cos_o = n.dot(v).max(MIN_COS_VIEW);
    let h = (s + v).normalize();
    match m.brdf {
        Brdf::Lambert => Lobes {
            diffuse: m.diffuse * (cos_i / PI),
            specular: Vec3::ZERO,
        },
        Brdf::Phong => Lobes {
            diffuse: m.diffuse * cos_i,
            specular: m.specular * power((-s).reflect(n).dot(v).max(0.0), m.shininess),
        },
        Brdf::BlinnPhong => Lobes {
            diffuse: m.diffuse * cos_i,
            specular: m.specular * power(n.dot(h).max(0.0), m.shininess),
        },
        Brdf::PhongNormalized => {
            let norm = (m.shininess + 2.0) / (2.0 * PI);
            Lobes {
                diffuse: m.diffuse / PI * cos_i,
                specular: m.specular
                    * (norm * power((-s).reflect(n).dot(v).max(0.0), m.shininess) * cos_i),
            }
        }
        Brdf::BlinnPhongNormalized => {
            let norm = (m.shininess + 8.0) / (8.0 * PI);
            Lobes {
                diffuse: m.diffuse / PI * cos_i,
                specular: m.specular * (norm * power(n.dot(h).max(0.0), m.shininess) * cos_i),
            }
        }
        Brdf::OrenNayar => Lobes {
            diffuse: m.diffuse * (oren_nayar(m.sigma, n, s, v, cos_i, cos_o) * cos_i),
            specular: Vec3::ZERO,
        },
        Brdf::CookTorrance => {
            let alpha = (m.roughness * m.roughness).max(MIN_ALPHA);
            let d = ggx_d(alpha, n.dot(h).max(0.0));
            let g = 1.0
                / (1.0
                    + smith_lambda(alpha, alpha, frame, v)
                    + smith_lambda(alpha, alpha, frame, s));
            microfacet(m, d * g, cos_i, cos_o, schlick(f0(m), v.dot(h)))
        }
        Brdf::CookTorranceBeckmann => {
            let m_slope = (m.roughness * m.roughness).max(MIN_ALPHA);
            let cos_h = n.dot(h).max(1e-6);
            let v_dot_h = v.dot(h).max(1e-6);
            let d = beckmann_d(m_slope, cos_h);
            let g = 1f32
                .min(2.0 * cos_h * cos_o / v_dot_h)
                .min(2.0 * cos_h * cos_i / v_dot_h);
            let fresnel = f0(m).to_array().map(|f| fresnel_equation(f, v_dot_h));
            microfacet(m, d * g, cos_i, cos_o, Vec3::from(fresnel))
        }
        Brdf::AnisoGgx => {
            let (ax, ay) = (m.alpha_x.max(MIN_ALPHA), m.alpha_y.max(MIN_ALPHA));
            let (ht, hb, hn) = (h.dot(frame.t), h.dot(frame.b), h.dot(n));
            let q = (ht / ax).powi(2) + (hb / ay).powi(2) + hn * hn;
            let d = 1.0 / (PI * ax * ay * q * q);
            let g = 1.0 / (1.0 + smith_lambda(ax, ay, frame, v) + smith_lambda(ax, ay, frame, s));
            microfacet(m, d * g, cos_i, cos_o, schlick(f0(m), v.dot(h)))
        }
        Brdf::Ward => {
            let (ax, ay) = (m.alpha_x.max(MIN_ALPHA), m.alpha_y.max(MIN_ALPHA));
            let cos_h = n.dot(h).max(1e-6);
            // tan²θh·(cos²φh/αx² + sin²φh/αy²), with the azimuth of h in the tangent plane.
            let tan2 = (1.0 - cos_h * cos_h).max(0.0) / (cos_h * cos_h);
            let planar = (h - n * cos_h).normalize_or_zero();
            let (cos_phi, sin_phi) = (planar.dot(frame.t), planar.dot(frame.b));
            let exponent = tan2 * ((cos_phi / ax).powi(2) + (sin_phi / ay).powi(2));
            let lobe = (-exponent).exp() / (4.0 * PI * ax * ay * (cos_i * cos_o).sqrt());
            Lobes {
                diffuse: m.diffuse / PI * cos_i,
                specular: m.specular * (lobe * cos_i),
            }
        }
        Brdf::Mirror | Brdf::Glass => Lobes::default(),
    }
}

/// x^p with 0^0 = 1.
fn power(x: f32, p: f32) -> f32 {
    if p <= 0.0 { 1.0 } else { x.powf(p) }
}

/// Oren-Nayar's f·π/ρ from the polar angles θi, θo and the azimuth difference.
fn oren_nayar(sigma: f32, n: Vec3, s: Vec3, v: Vec3, cos_i: f32, cos_o: f32) -> f32 {
    let sigma2 = sigma * sigma;
    let a = 1.0 - 0.5 * sigma2 / (sigma2 + 0.33);
    let b = 0.45 * sigma2 / (sigma2 + 0.09);
    let (theta_i, theta_o) = (cos_i.clamp(-1.0, 1.0).acos(), cos_o.clamp(-1.0, 1.0).acos());
    let (alpha, beta) = (theta_i.max(theta_o), theta_i.min(theta_o));
    let (si, so) = (
        (s - n * n.dot(s)).normalize_or_zero(),
        (v - n * n.dot(v)).normalize_or_zero(),
    );
    let cos_phi = si.dot(so);
    (a + b * cos_phi.max(0.0) * alpha.sin() * beta.tan()) / PI
}

/// GGX (Trowbridge-Reitz) normal distribution.
fn ggx_d(alpha: f32, cos_h: f32) -> f32 {
    let a2 = alpha * alpha;
    let cos2 = cos_h * cos_h;
    // α² / (π·cos⁴θh·(α² + tan²θh)²), written with cos² to avoid dividing by zero.
    a2 / (PI * (cos2 * (a2 - 1.0) + 1.0).powi(2))
}

/// Beckmann normal distribution with slope RMS m.
fn beckmann_d(m: f32, cos_h: f32) -> f32 {
    let m2 = m * m;
    let cos2 = cos_h * cos_h;
    let tan2 = (1.0 - cos2) / cos2;
    (-tan2 / m2).exp() / (PI * m2 * cos2 * cos2)
}

/// Smith's Λ for the GGX distribution, anisotropic in general:
/// Λ(ω) = (−1 + √(1 + (αx²ωt² + αy²ωb²)/ωn²)) / 2. The height-correlated masking-
/// shadowing is G = 1 / (1 + Λ(v) + Λ(s)).
fn smith_lambda(ax: f32, ay: f32, frame: &Frame, w: Vec3) -> f32 {
    let wn = frame.n.dot(w).max(MIN_COS_VIEW);
    let slope2 = ((ax * frame.t.dot(w)).powi(2) + (ay * frame.b.dot(w)).powi(2)) / (wn * wn);
    (-1.0 + (1.0 + slope2).sqrt()) / 2.0
}

/// F0 of the metallic/roughness parameterisation.
fn f0(m: &Material) -> Vec3 {
    Vec3::splat(m.f0).lerp(m.diffuse, m.metallic)
}

/// Schlick's approximation of the Fresnel reflectance.
fn schlick(f0: Vec3, v_dot_h: f32) -> Vec3 {
    f0 + (Vec3::ONE - f0) * (1.0 - v_dot_h.clamp(0.0, 1.0)).powi(5)
}

/// The Fresnel reflectance of unpolarised light on a dielectric whose index of
/// refraction gives `f0` at normal incidence; 1 for f0 = 1.
pub fn fresnel_equation(f0: f32, c: f32) -> f32 {
    if f0 >= 1.0 {
        return 1.0;
    }
    let eta = (1.0 + f0.sqrt()) / (1.0 - f0.sqrt());
    let g = (eta * eta + c * c - 1.0).max(0.0).sqrt();
    let first = ((g - c) / (g + c)).powi(2);
    let second = ((c * (g + c) - 1.0) / (c * (g - c) + 1.0)).powi(2);
    0.5 * first * (1.0 + second)
}

/// The specular lobe D·G·F/(4·cos θi·cos θo) and the diffuse lobe (1 − F)(1 − metallic)·base/π,
/// both times cos θi.
fn microfacet(m: &Material, dg: f32, cos_i: f32, cos_o: f32, fresnel: Vec3) -> Lobes {
    Lobes {
        diffuse: (Vec3::ONE - fresnel) * (1.0 - m.metallic) * m.diffuse / PI * cos_i,
        specular: fresnel * (dg / (4.0 * cos_i * cos_o) * cos_i),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame() -> Frame {
        Frame {
            n: Vec3::Z,
            t: Vec3::X,
            b: Vec3::Y,
        }
    }

    #[test]
    fn oren_nayar_at_zero_roughness_is_lambert() {
        let mut m = Material::new("m", Brdf::OrenNayar);
        m.sigma = 0.0;
        let lambert = Material {
            brdf: Brdf::Lambert,
            ..m.clone()
        };
        let (s, v) = (
            Vec3::new(0.3, 0.2, 0.9).normalize(),
            Vec3::new(-0.5, 0.1, 0.7).normalize(),
        );
        assert_eq!(
            reflect_light(&m, &frame(), s, v),
            reflect_light(&lambert, &frame(), s, v)
        );
    }

    #[test]
    fn ggx_normal_distribution_integrates_to_one_over_projected_area() {
        // ∫ D(h)·cos θh dω = 1 for any α: a sum over a fine grid of the hemisphere.
        for alpha in [0.1f32, 0.5, 1.0] {
            let steps = 2000;
            let mut total = 0.0f64;
            for i in 0..steps {
                let theta = (i as f32 + 0.5) / steps as f32 * PI / 2.0;
                let d = ggx_d(alpha, theta.cos());
                total += f64::from(d * theta.cos() * theta.sin())
                    * f64::from(PI / 2.0 / steps as f32)
                    * 2.0
                    * f64::from(PI);
            }
            assert!((total - 1.0).abs() < 1e-2, "α = {alpha}: {total}");
        }
    }

    #[test]
    fn fresnel_equation_meets_f0_head_on_and_one_at_grazing() {
        for f0 in [0.02f32, 0.04, 0.5] {
            assert!((fresnel_equation(f0, 1.0) - f0).abs() < 1e-5);
            assert!(fresnel_equation(f0, 1e-4) > 0.99);
        }
    }

    #[test]
    fn isotropic_aniso_ggx_is_cook_torrance() {
        let mut ct = Material::new("m", Brdf::CookTorrance);
        ct.roughness = 0.6;
        let aniso = Material {
            brdf: Brdf::AnisoGgx,
            alpha_x: 0.36,
            alpha_y: 0.36,
            ..ct.clone()
        };
        let (s, v) = (
            Vec3::new(0.3, 0.2, 0.9).normalize(),
            Vec3::new(-0.5, 0.1, 0.7).normalize(),
        );
        let (a, b) = (
            reflect_light(&ct, &frame(), s, v),
            reflect_light(&aniso, &frame(), s, v),
        );
        assert!((a.specular - b.specular).abs().max_element() < 1e-5 && a.diffuse == b.diffuse);
    }
}

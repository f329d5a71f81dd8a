//! The cubic Hermite beam element (Euler–Bernoulli, consistent mass).
//!
//! Local coordinate s = ξ/h ∈ [0, 1] on an element of length h; local degrees of
//! freedom (w₁, θ₁, w₂, θ₂) (displacement m, slope rad at both ends). Shape functions
//!   N₁ = 1 − 3s² + 2s³,  N₂ = h(s − 2s² + s³),  N₃ = 3s² − 2s³,  N₄ = h(s³ − s²).
//! They reproduce every cubic exactly, in particular the rigid rotation w = x·φ
//! (nodal values x_i φ, slopes φ) — the fact that lets the impulse and dynamics code
//! work in absolute transverse velocities with a banded mass matrix.
//!
//! The closed-form matrices below are the textbook ones (Przemieniecki, *Theory of
//! Matrix Structural Analysis*, 1968, §11); tests check them against Gauss quadrature
//! of the shape functions.

use super::quadrature::gauss_legendre_unit;
use crate::model::Polynomial;

/// Element matrix, row-major 4×4.
pub type Mat4 = [[f64; 4]; 4];

/// Shape functions N(s) for an element of length h.
pub fn shape(h: f64, s: f64) -> [f64; 4] {
    let s2 = s * s;
    let s3 = s2 * s;
    [
        1.0 - 3.0 * s2 + 2.0 * s3,
        h * (s - 2.0 * s2 + s3),
        3.0 * s2 - 2.0 * s3,
        h * (s3 - s2),
    ]
}

/// dN/dx at s (per m).
pub fn shape_dx(h: f64, s: f64) -> [f64; 4] {
    let s2 = s * s;
    [
        (-6.0 * s + 6.0 * s2) / h,
        1.0 - 4.0 * s + 3.0 * s2,
        (6.0 * s - 6.0 * s2) / h,
        3.0 * s2 - 2.0 * s,
    ]
}

/// d²N/dx² at s (per m²).
pub fn shape_dxx(h: f64, s: f64) -> [f64; 4] {
    [
        (-6.0 + 12.0 * s) / (h * h),
        (-4.0 + 6.0 * s) / h,
        (6.0 - 12.0 * s) / (h * h),
        (6.0 * s - 2.0) / h,
    ]
}

/// d³N/dx³ (constant on the element, per m³).
pub fn shape_dxxx(h: f64) -> [f64; 4] {
    [
        12.0 / (h * h * h),
        6.0 / (h * h),
        -12.0 / (h * h * h),
        6.0 / (h * h),
    ]
}

/// Consistent mass matrix ∫ ρA N Nᵀ dx = ρA h/420 [...], kg (units per DOF pair).
pub fn mass(linear_density: f64, h: f64) -> Mat4 {
    let c = linear_density * h / 420.0;
    let h2 = h * h;
    [
        [156.0 * c, 22.0 * h * c, 54.0 * c, -13.0 * h * c],
        [22.0 * h * c, 4.0 * h2 * c, 13.0 * h * c, -3.0 * h2 * c],
        [54.0 * c, 13.0 * h * c, 156.0 * c, -22.0 * h * c],
        [-13.0 * h * c, -3.0 * h2 * c, -22.0 * h * c, 4.0 * h2 * c],
    ]
}

/// Bending stiffness ∫ EI N''N''ᵀ dx = EI/h³ [...].
pub fn stiffness(flexural_rigidity: f64, h: f64) -> Mat4 {
    let c = flexural_rigidity / (h * h * h);
    let h2 = h * h;
    [
        [12.0 * c, 6.0 * h * c, -12.0 * c, 6.0 * h * c],
        [6.0 * h * c, 4.0 * h2 * c, -6.0 * h * c, 2.0 * h2 * c],
        [-12.0 * c, -6.0 * h * c, 12.0 * c, -6.0 * h * c],
        [6.0 * h * c, 2.0 * h2 * c, -6.0 * h * c, 4.0 * h2 * c],
    ]
}

/// The Gauss rule that integrates (polynomial of `degree`) × (cubic) × (cubic) exactly.
pub fn rule_for(degree: usize) -> Vec<(f64, f64)> {
    gauss_legendre_unit((degree + 7).div_ceil(2))
}

/// Geometric stiffness ∫ P(x) N'N'ᵀ dx of an axial force P (N) given as a polynomial
/// in the global coordinate x, on the element [x_a, x_a + h], with a Gauss `rule`
/// from [`rule_for`]`(P.degree())` (exact).
pub fn geometric_stiffness(
    axial_force: &Polynomial,
    x_a: f64,
    h: f64,
    rule: &[(f64, f64)],
) -> Mat4 {
    let mut k = [[0.0; 4]; 4];
    for &(s, w) in rule {
        let p = axial_force.eval(x_a + s * h) * w * h;
        let d = shape_dx(h, s);
        for i in 0..4 {
            for j in 0..4 {
                k[i][j] += p * d[i] * d[j];
            }
        }
    }
    k
}

/// Consistent load vector ∫ f(x) N dx of a distributed load f (a polynomial in the
/// global x) on the element [x_a, x_a + h], with a Gauss `rule` from
/// [`rule_for`]`(f.degree())` (exact).
pub fn consistent_load(f: &Polynomial, x_a: f64, h: f64, rule: &[(f64, f64)]) -> [f64; 4] {
    let mut v = [0.0; 4];
    for &(s, w) in rule {
        let fx = f.eval(x_a + s * h) * w * h;
        let n = shape(h, s);
        for i in 0..4 {
            v[i] += fx * n[i];
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad(h: f64, f: impl Fn(f64) -> Mat4) -> Mat4 {
        let mut k = [[0.0; 4]; 4];
        for (s, w) in gauss_legendre_unit(6) {
            let v = f(s);
            for i in 0..4 {
                for j in 0..4 {
                    k[i][j] += v[i][j] * w * h;
                }
            }
        }
        k
    }

    fn outer(a: [f64; 4], b: [f64; 4]) -> Mat4 {
        let mut m = [[0.0; 4]; 4];
        for i in 0..4 {
            for j in 0..4 {
                m[i][j] = a[i] * b[j];
            }
        }
        m
    }

    #[test]
    fn closed_form_matrices_equal_quadrature_of_shape_functions() {
        let (h, rho_a, ei) = (0.37, 0.874, 17.355);
        let mq = quad(h, |s| outer(shape(h, s), shape(h, s)));
        let kq = quad(h, |s| outer(shape_dxx(h, s), shape_dxx(h, s)));
        let (m, k) = (mass(rho_a, h), stiffness(ei, h));
        for i in 0..4 {
            for j in 0..4 {
                assert!((m[i][j] - rho_a * mq[i][j]).abs() < 1e-15);
                assert!((k[i][j] - ei * kq[i][j]).abs() < 1e-9 * ei / h.powi(3));
            }
        }
    }

    #[test]
    fn shape_functions_reproduce_cubics_and_derivatives_are_consistent() {
        let h = 0.5;
        let xa = 0.2;
        let p = |x: f64| 0.3 - 1.2 * x + 2.0 * x * x - 0.7 * x * x * x;
        let dp = |x: f64| -1.2 + 4.0 * x - 2.1 * x * x;
        let d2p = |x: f64| 4.0 - 4.2 * x;
        let nodal = [p(xa), dp(xa), p(xa + h), dp(xa + h)];
        for k in 0..=10 {
            let s = k as f64 / 10.0;
            let x = xa + s * h;
            let n = shape(h, s);
            let v: f64 = (0..4).map(|i| n[i] * nodal[i]).sum();
            let dv: f64 = (0..4).map(|i| shape_dx(h, s)[i] * nodal[i]).sum();
            let d2v: f64 = (0..4).map(|i| shape_dxx(h, s)[i] * nodal[i]).sum();
            let d3v: f64 = (0..4).map(|i| shape_dxxx(h)[i] * nodal[i]).sum();
            assert!((v - p(x)).abs() < 1e-14);
            assert!((dv - dp(x)).abs() < 1e-13);
            assert!((d2v - d2p(x)).abs() < 1e-12);
            assert!((d3v + 4.2).abs() < 1e-11);
        }
    }

    #[test]
    fn geometric_stiffness_of_unit_force_and_load_vector_of_constant() {
        // P = 1: ∫N'N'ᵀ = 1/(30h)[36, 3h, −36, 3h; 3h, 4h², −3h, −h²; ...].
        let h = 0.3;
        let kg = geometric_stiffness(&Polynomial::new(vec![1.0]), 0.1, h, &rule_for(0));
        assert!((kg[0][0] - 36.0 / (30.0 * h)).abs() < 1e-13);
        assert!((kg[1][1] - 4.0 * h / 30.0).abs() < 1e-14);
        assert!((kg[1][3] + h / 30.0).abs() < 1e-14);
        // f = 1: ∫N = (h/2, h²/12, h/2, −h²/12).
        let f = consistent_load(&Polynomial::new(vec![1.0]), 0.1, h, &rule_for(0));
        let e = [h / 2.0, h * h / 12.0, h / 2.0, -h * h / 12.0];
        for i in 0..4 {
            assert!((f[i] - e[i]).abs() < 1e-15);
        }
    }
}

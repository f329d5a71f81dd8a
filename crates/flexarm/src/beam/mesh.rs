//! A uniform mesh of N cubic Hermite elements on [0, l] and the assembled (banded)
//! matrices.
//!
//! Degrees of freedom (n = 2N + 1), one layout for all of the crate:
//! index 0 is the slope at the root, then node j = 1..N contributes its transverse
//! displacement at index 2j − 1 and its slope at index 2j. The root displacement is
//! not a degree of freedom (the joint is at the origin). The tip displacement is
//! index 2N − 1.
//!
//! The same layout serves two coordinate sets:
//! * *absolute* transverse coordinates (positions or velocities in the rotating
//!   frame but including the rigid rotation): index 0 is then the hub angle (rate)
//!   q1, because the link is clamped to the hub; the mass and stiffness matrices are
//!   banded (half-bandwidth 3);
//! * *relative* (elastic) coordinates of the paper, w measured from the rigid-body
//!   state: index 0 is then q1 and the elastic entries are the nodal w, w'.
//!
//! They are related by U = v + v₀·(r − e₀), with r the nodal vector of the rigid
//! rotation w = x (r₀ = 1, r_{2j−1} = x_j, r_{2j} = 1), because Hermite cubics
//! reproduce x·q̇1 exactly.

use super::banded::SymBand;
use super::element;
use crate::model::Polynomial;

/// Half-bandwidth of the assembled matrices.
pub const HALF_BANDWIDTH: usize = 3;

/// A uniform mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mesh {
    /// Number of elements N ≥ 1.
    pub elements: usize,
    /// Link length l, m.
    pub length: f64,
}

impl Mesh {
    /// N elements of equal length on [0, l].
    pub fn new(length: f64, elements: usize) -> Self {
        assert!(elements >= 1, "a mesh needs at least one element");
        Self { elements, length }
    }

    /// Element length h = l/N, m.
    pub fn h(&self) -> f64 {
        self.length / self.elements as f64
    }

    /// Number of degrees of freedom 2N + 1.
    pub fn dofs(&self) -> usize {
        2 * self.elements + 1
    }

    /// x of node j, m.
    pub fn node_x(&self, j: usize) -> f64 {
        if j == self.elements {
            self.length
        } else {
            j as f64 * self.h()
        }
    }

    /// Index of the displacement of node j (none for the root).
    pub fn displacement_dof(j: usize) -> Option<usize> {
        if j == 0 { None } else { Some(2 * j - 1) }
    }

    /// Index of the slope of node j.
    pub fn slope_dof(j: usize) -> usize {
        2 * j
    }

    /// Index of the tip displacement.
    pub fn tip(&self) -> usize {
        2 * self.elements - 1
    }

    /// Global indices of element e's local DOFs (w₁, θ₁, w₂, θ₂).
    pub fn element_dofs(e: usize) -> [Option<usize>; 4] {
        [
            Self::displacement_dof(e),
            Some(Self::slope_dof(e)),
            Self::displacement_dof(e + 1),
            Some(Self::slope_dof(e + 1)),
        ]
    }

    fn assemble(&self, mut element_matrix: impl FnMut(usize) -> element::Mat4) -> SymBand {
        let mut a = SymBand::zeros(self.dofs(), HALF_BANDWIDTH);
        for e in 0..self.elements {
            let k = element_matrix(e);
            let dofs = Self::element_dofs(e);
            for i in 0..4 {
                let Some(gi) = dofs[i] else { continue };
                for j in 0..=i {
                    let Some(gj) = dofs[j] else { continue };
                    if gi == gj && i != j {
                        continue;
                    }
                    a.add(gi, gj, k[i][j]);
                }
            }
        }
        a
    }

    /// Consistent mass of the link alone, M_b = ∫ρA NNᵀ, kg (and kg m, kg m²).
    pub fn mass_matrix(&self, linear_density: f64) -> SymBand {
        let m = element::mass(linear_density, self.h());
        self.assemble(|_| m)
    }

    /// Bending stiffness K = ∫EI N''N''ᵀ, N/m (and N, N m).
    pub fn stiffness_matrix(&self, flexural_rigidity: f64) -> SymBand {
        let k = element::stiffness(flexural_rigidity, self.h());
        self.assemble(|_| k)
    }

    /// The bending forces K u of [`Self::stiffness_matrix`] for the nodal vectors `u` and
    /// `v` at once (into `ku`, `kv`; `v` may be empty), evaluated element by element in
    /// *strain form*, which is exact in exact arithmetic and far more accurate in floating
    /// point on fine meshes. Returns the strain energies (½uᵀKu, ½vᵀKv) of the same pass
    /// (0 for an empty `v`).
    ///
    /// On element [x_j, x_j + h] with nodal values (w₁, θ₁, w₂, θ₂) let Δ = (w₂ − w₁)/h be
    /// the chord slope and e₁ = θ₁ − Δ, e₂ = θ₂ − Δ the end slopes measured from the chord.
    /// The Hermite curvature is linear, κ(0) = −(4e₁ + 2e₂)/h, κ(h) = (2e₁ + 4e₂)/h, so the
    /// strain energy ½∫EI κ² = (EI h/6)(κ(0)² + κ(0)κ(h) + κ(h)²) = (2EI/h)(e₁² + e₁e₂ + e₂²),
    /// and with the end moments m₁ = (2EI/h)(2e₁ + e₂), m₂ = (2EI/h)(e₁ + 2e₂) and the
    /// shear s = (m₁ + m₂)/h the element's forces ∂U/∂(w₁, θ₁, w₂, θ₂) are (s, m₁, −s, m₂).
    /// For (w₁, θ₁, w₂, θ₂) = (1, 0, 0, 0): s = 12EI/h³, m₁ = 6EI/h², the first column of
    /// [`element::stiffness`]. Checked in the tests against the band product for random
    /// vectors, and for its rounding against exact rational arithmetic.
    ///
    /// Why: the matrix product sums terms 12EI/h³·w that cancel to a force of order
    /// EI·w⁗·h, so its rounding error ε·(EI/h³)|w| grows like N³ and reaches the low
    /// modes, which no implicit step filters (a noise floor for Newton's iteration on fine
    /// meshes). The chord differences remove each element's rigid motion first: e carries
    /// the rounding ε|θ| of a nodal slope, so the error is K δu for a perturbation δu of
    /// the state of that size, whose effect on the low modes is ω₁²M δu, not ω_max²M δu.
    pub fn bending_forces(
        &self,
        flexural_rigidity: f64,
        u: &[f64],
        v: &[f64],
        ku: &mut [f64],
        kv: &mut [f64],
    ) -> (f64, f64) {
        let energy_u = self.bending_forces_of(flexural_rigidity, u, ku);
        let energy_v = if v.is_empty() {
            0.0
        } else {
            self.bending_forces_of(flexural_rigidity, v, kv)
        };
        (energy_u, energy_v)
    }

    /// [`Self::bending_forces`] of one vector; returns ½xᵀKx = ½Σ(e₁m₁ + e₂m₂).
    #[inline]
    fn bending_forces_of(&self, flexural_rigidity: f64, x: &[f64], k: &mut [f64]) -> f64 {
        let inv_h = 1.0 / self.h();
        let c = 2.0 * flexural_rigidity * inv_h;
        // Element e's right-node forces (−s, m₂), added to the next element's left ones.
        let (mut w1, mut theta1) = (0.0, x[0]);
        let (mut right_w, mut right_theta) = (0.0, 0.0);
        let mut work = 0.0;
        for e in 0..self.elements {
            let (w2, theta2) = (x[2 * e + 1], x[2 * e + 2]);
            let chord = (w2 - w1) * inv_h;
            let (e1, e2) = (theta1 - chord, theta2 - chord);
            let m1 = c * (2.0 * e1 + e2);
            let m2 = c * (e1 + 2.0 * e2);
            let shear = (m1 + m2) * inv_h;
            work += e1 * m1 + e2 * m2;
            if e > 0 {
                k[2 * e - 1] = right_w + shear;
            }
            k[2 * e] = right_theta + m1;
            (right_w, right_theta) = (-shear, m2);
            (w1, theta1) = (w2, theta2);
        }
        k[2 * self.elements - 1] = right_w;
        k[2 * self.elements] = right_theta;
        0.5 * work
    }

    /// The bending strain energy ½uᵀK u = Σ (2EI/h)(e₁² + e₁e₂ + e₂²), J, in the strain form
    /// of [`Self::bending_forces`] (non-negative by construction, and without the
    /// ε·‖K‖·|u|² rounding of the quadratic form, which grows like N³). The root slope
    /// `u[0]` is taken as `root_slope` (0 for the paper's relative coordinates, where `u[0]`
    /// is the joint angle). Checked in the tests against the band quadratic form.
    pub fn bending_energy(&self, flexural_rigidity: f64, u: &[f64], root_slope: f64) -> f64 {
        let h = self.h();
        let sum: f64 = (0..self.elements)
            .map(|e| {
                let (e1, e2) = chord_relative_slopes(u, e, h, root_slope);
                e1 * e1 + e1 * e2 + e2 * e2
            })
            .sum();
        2.0 * flexural_rigidity / h * sum
    }

    /// Geometric stiffness K_G = ∫P N'N'ᵀ of an axial force P(x), N.
    pub fn geometric_stiffness_matrix(&self, axial_force: &Polynomial) -> SymBand {
        let h = self.h();
        let rule = element::rule_for(axial_force.degree());
        self.assemble(|e| element::geometric_stiffness(axial_force, self.node_x(e), h, &rule))
    }

    /// Consistent nodal vector ∫ f N dx of a distributed quantity f(x).
    pub fn load_vector(&self, f: &Polynomial) -> Vec<f64> {
        let mut v = vec![0.0; self.dofs()];
        if f.is_zero() {
            return v;
        }
        let h = self.h();
        let rule = element::rule_for(f.degree());
        for e in 0..self.elements {
            let fe = element::consistent_load(f, self.node_x(e), h, &rule);
            for (i, d) in Self::element_dofs(e).iter().enumerate() {
                if let Some(g) = d {
                    v[*g] += fe[i];
                }
            }
        }
        v
    }

    /// Hermite interpolation of p: nodal values p(x_j) and slopes p'(x_j); entry 0 is p'(0).
    pub fn interpolate(&self, p: &Polynomial) -> Vec<f64> {
        let mut v = vec![0.0; self.dofs()];
        let dp = p.derivative();
        v[0] = dp.eval(0.0);
        for j in 1..=self.elements {
            let x = self.node_x(j);
            v[2 * j - 1] = p.eval(x);
            v[2 * j] = dp.eval(x);
        }
        v
    }

    /// Nodal vector r of the rigid rotation w = x.
    pub fn rigid_rotation(&self) -> Vec<f64> {
        let mut r = vec![0.0; self.dofs()];
        r[0] = 1.0;
        for j in 1..=self.elements {
            r[2 * j - 1] = self.node_x(j);
            r[2 * j] = 1.0;
        }
        r
    }

    /// The field and its slope at x from nodal values u (layout above; root displacement 0).
    pub fn eval_field(&self, u: &[f64], x: f64) -> (f64, f64) {
        let h = self.h();
        let e = ((x / h).floor() as usize).min(self.elements - 1);
        let s = ((x - self.node_x(e)) / h).clamp(0.0, 1.0);
        let n = element::shape(h, s);
        let dn = element::shape_dx(h, s);
        let mut v = 0.0;
        let mut d = 0.0;
        for (i, dof) in Self::element_dofs(e).iter().enumerate() {
            if let Some(g) = dof {
                v += n[i] * u[*g];
                d += dn[i] * u[*g];
            }
        }
        (v, d)
    }

    /// Absolute from relative coordinates: U = v + v₀·(r − e₀).
    pub fn relative_to_absolute(&self, v: &[f64]) -> Vec<f64> {
        let mut u = vec![0.0; v.len()];
        self.relative_to_absolute_into(v, &mut u);
        u
    }

    /// [`Self::relative_to_absolute`] into `u` (no allocation).
    pub fn relative_to_absolute_into(&self, v: &[f64], u: &mut [f64]) {
        let v0 = v[0];
        u.copy_from_slice(v);
        for j in 1..=self.elements {
            u[2 * j - 1] += v0 * self.node_x(j);
            u[2 * j] += v0;
        }
    }

    /// Relative from absolute coordinates: v = U − U₀·(r − e₀).
    pub fn absolute_to_relative(&self, u: &[f64]) -> Vec<f64> {
        let u0 = u[0];
        let mut v = u.to_vec();
        for j in 1..=self.elements {
            v[2 * j - 1] -= u0 * self.node_x(j);
            v[2 * j] -= u0;
        }
        v
    }
}

/// Element e's end slopes measured from its chord, e₁ = θ₁ − Δ, e₂ = θ₂ − Δ with
/// Δ = (w₂ − w₁)/h ([`Mesh::bending_forces`]); the root's slope is `theta0`.
#[inline]
fn chord_relative_slopes(x: &[f64], e: usize, h: f64, theta0: f64) -> (f64, f64) {
    let (w1, theta1) = if e == 0 {
        (0.0, theta0)
    } else {
        (x[2 * e - 1], x[2 * e])
    };
    let chord = (x[2 * e + 1] - w1) / h;
    (theta1 - chord, x[2 * e + 2] - chord)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bending_forces_are_the_band_product() {
        // Random vectors (a fixed LCG), both inputs at once and one alone, against K u.
        let mesh = Mesh::new(0.725, 9);
        let ei = 17.355;
        let k = mesh.stiffness_matrix(ei);
        let mut seed = 12345u64;
        let mut rnd = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let n = mesh.dofs();
        let u: Vec<f64> = (0..n).map(|_| rnd()).collect();
        let v: Vec<f64> = (0..n).map(|_| rnd()).collect();
        let (mut ku, mut kv, mut band) = (vec![9.0; n], vec![9.0; n], vec![0.0; n]);
        let (eu, ev) = mesh.bending_forces(ei, &u, &v, &mut ku, &mut kv);
        for (x, e) in [(&u, eu), (&v, ev)] {
            let quad = 0.5 * k.bilinear(x, x);
            assert!((e - quad).abs() <= 1e-13 * quad, "{e} vs {quad}");
        }
        for (x, kx) in [(&u, &ku), (&v, &kv)] {
            k.mul_vec(x, &mut band);
            let scale = band.iter().fold(0.0f64, |m, b| m.max(b.abs()));
            for (a, b) in kx.iter().zip(&band) {
                assert!((a - b).abs() <= 1e-13 * scale, "{a} vs {b}");
            }
        }
        let mut alone = vec![0.0; n];
        mesh.bending_forces(ei, &v, &[], &mut alone, &mut []);
        assert_eq!(alone, kv);
        // ½uᵀKu, with the root slope as given and as zero.
        let quad = 0.5 * k.bilinear(&u, &u);
        assert!((mesh.bending_energy(ei, &u, u[0]) - quad).abs() <= 1e-13 * quad);
        let quad1 = 0.5 * k.bilinear_from(&u, &u, 1);
        assert!((mesh.bending_energy(ei, &u, 0.0) - quad1).abs() <= 1e-13 * quad1);
    }

    /// The elastic forces exert no moment about the joint: K r = 0 for the rigid rotation,
    /// so (K u)₀ + Σ_{i≥1} r_i (K u)_i = 0 for every u. Summed exactly (rationals, the exact
    /// r_i = x_i) over the computed forces of a smooth field on 1000 elements, the strain
    /// form leaves a residual of 3e-17 of the root moment (the rounding of the moment
    /// itself); the band product leaves rounding of order ε·(EI/h³)|w|·l·√N, measured
    /// 4e-6 of the root moment: the noise floor that stalled RADAU5's Newton iteration on
    /// fine meshes.
    #[test]
    fn bending_forces_exert_no_moment_about_the_joint_on_a_fine_mesh() {
        use num_rational::BigRational;
        use num_traits::{ToPrimitive, Zero};
        let (l, elements) = (0.725, 1000);
        let mesh = Mesh::new(l, elements);
        let ei = 17.355;
        // A smooth deflection with its nodal rounding: w = 0.01 (x/l)² (3 − x/l)/2 + …
        let p = Polynomial::new(vec![0.0, 0.0, 0.03 / (l * l), -0.01 / (l * l * l), 0.002]);
        let u = mesh.interpolate(&p);
        let n = mesh.dofs();
        let exact_moment = |f: &[f64]| {
            let mut sum = BigRational::from_float(f[0]).unwrap();
            for j in 1..=elements {
                let x = BigRational::new((j as i64).into(), (elements as i64).into())
                    * BigRational::from_float(l).unwrap();
                sum += x * BigRational::from_float(f[2 * j - 1]).unwrap();
                sum += BigRational::from_float(f[2 * j]).unwrap();
            }
            if sum.is_zero() {
                0.0
            } else {
                sum.to_f64().unwrap()
            }
        };
        let mut strain = vec![0.0; n];
        mesh.bending_forces(ei, &u, &[], &mut strain, &mut []);
        let mut band = vec![0.0; n];
        mesh.stiffness_matrix(ei).mul_vec(&u, &mut band);
        let root = strain[0].abs();
        let (r_strain, r_band) = (exact_moment(&strain).abs(), exact_moment(&band).abs());
        assert!(
            r_strain <= 1e-14 * root,
            "strain form: {r_strain:e} of {root:e}"
        );
        assert!(
            r_band >= 1e3 * r_strain.max(1e-16 * root),
            "band product: {r_band:e}"
        );
    }

    #[test]
    fn assembled_mass_gives_exact_integrals_of_interpolated_fields() {
        // For cubic fields, interpolation is exact, so uᵀ M_b u = ρA ∫u² exactly.
        let mesh = Mesh::new(0.725, 7);
        let rho_a = 0.874;
        let m = mesh.mass_matrix(rho_a);
        let p = Polynomial::new(vec![0.0, 0.0, 0.3, -0.2]);
        let u = mesh.interpolate(&p);
        let exact = rho_a * p.mul(&p).integral(0.725);
        assert!((m.bilinear(&u, &u) - exact).abs() < 1e-15 * exact.abs().max(1.0) * 10.0);
        // rᵀ M_b r = ρA l³/3 (rigid rotation) and rᵀ M_b u = ρA ∫x u.
        let r = mesh.rigid_rotation();
        assert!((m.bilinear(&r, &r) - rho_a * 0.725f64.powi(3) / 3.0).abs() < 1e-14);
        let xu = rho_a * p.times_x().integral(0.725);
        assert!((m.bilinear(&r, &u) - xu).abs() < 1e-15);
        // The load vector of ρA·x dotted with u is the same integral.
        let f = mesh.load_vector(&Polynomial::new(vec![0.0, rho_a]));
        let dot: f64 = f.iter().zip(&u).map(|(a, b)| a * b).sum();
        assert!((dot - xu).abs() < 1e-15);
    }

    #[test]
    fn stiffness_annihilates_rigid_rotation_and_gives_bending_energy() {
        let mesh = Mesh::new(1.3, 5);
        let k = mesh.stiffness_matrix(2.0);
        let r = mesh.rigid_rotation();
        let mut kr = vec![0.0; mesh.dofs()];
        k.mul_vec(&r, &mut kr);
        assert!(kr.iter().all(|v| v.abs() < 1e-12));
        // w = x³: ∫EI (6x)² = 12 EI l³.
        let p = Polynomial::new(vec![0.0, 0.0, 0.0, 1.0]);
        let u = mesh.interpolate(&p);
        assert!((k.bilinear(&u, &u) - 12.0 * 2.0 * 1.3f64.powi(3)).abs() < 1e-11);
    }

    #[test]
    fn relative_absolute_round_trip_and_field_evaluation() {
        let mesh = Mesh::new(2.0, 4);
        let v: Vec<f64> = (0..mesh.dofs()).map(|i| (i as f64 * 0.37).cos()).collect();
        let back = mesh.absolute_to_relative(&mesh.relative_to_absolute(&v));
        for (a, b) in v.iter().zip(&back) {
            assert!((a - b).abs() < 1e-15);
        }
        let p = Polynomial::new(vec![0.0, 0.0, 1.0, -0.25]);
        let u = mesh.interpolate(&p);
        for x in [0.0, 0.3, 1.0, 1.7, 2.0] {
            let (w, dw) = mesh.eval_field(&u, x);
            assert!((w - p.eval(x)).abs() < 1e-14);
            assert!((dw - p.eval_derivative(x)).abs() < 1e-13);
        }
    }
}

//! The modal form of the `linear` model in one joint mode, and its closed-form solution
//! (derivation in the [parent module](super)).

use super::ExactError;
use super::complex_lu::ComplexLu;
use crate::beam::SymBand;
use crate::dynamics::equations::ArmEquations;
use crate::modes::lanczos::lowest_modes;
use crate::modes::{FeProblem, ModalBeam, fe_modes};
use nalgebra::{Complex, DMatrix, DVector};

pub(crate) type C64 = Complex<f64>;

/// A modal basis of the arm for one hub condition.
#[derive(Debug, Clone)]
pub(crate) struct Basis {
    /// Number of modal coordinates k.
    pub k: usize,
    /// n × k, row-major: the paper's coordinates q = B η (and v = B η̇).
    pub to_q: Vec<f64>,
    /// k × n, row-major: η = P q (and η̇ = P v); P B = I.
    pub from_q: Vec<f64>,
    /// ω² of each coordinate, rad²/s² (0 for the rigid rotation).
    pub omega2: Vec<f64>,
    /// Whether coordinate 0 is the rigid rotation (free hub).
    pub rigid: bool,
    /// α-part of the modal damping: N = Uᵀ M_w U for the relative elastic shapes U (k × k).
    pub mass_form: Vec<f64>,
    /// Hub entry of each shape (q1 = aᵀη for the free hub; zeros when locked).
    pub hub: Vec<f64>,
    /// Locked hub: h = Ψᵀc, the hub torque of a unit modal acceleration (τ_hold = hᵀη̈).
    pub hold: Vec<f64>,
    /// The angular momentum p1 = mᵀη̇ about the joint: m_j = rᵀM₀φ_j (free; √J₀ for the
    /// rigid rotation, 0 for the flexible modes up to round-off) or h (locked).
    pub momentum: Vec<f64>,
}

fn modal_beam(eq: &ArmEquations) -> ModalBeam {
    ModalBeam {
        length: eq.mesh().length,
        linear_density: eq.linear_density(),
        flexural_rigidity: eq.flexural_rigidity(),
        hub_inertia: eq.hub_inertia(),
        tip_mass: eq.tip_mass(),
    }
}

/// φᵀKφ / φᵀMφ with the physical f64 matrices of the equations of motion, Kφ by a
/// compensated product: the frequency of *these* matrices (which is what the equations
/// integrate) to about one rounding, where the modal analysis' refined value belongs to
/// the exactly scaled matrices and differs by the rounding of the entries (a few 1e-12
/// relative in ω₁² at 20 elements, which grows into 2e-12 m of tip error over 10 s).
/// `relative` is the shape in the paper's coordinates (its elastic part is d), `phi` the
/// shape in the coordinates of `mass`.
fn rayleigh_quotient(
    eq: &ArmEquations,
    relative: &[f64],
    phi: &[f64],
    mass: &crate::beam::SymBand,
) -> f64 {
    let mut d = relative.to_vec();
    d[0] = 0.0;
    let zero = vec![0.0; d.len()];
    let mut minus_kd = vec![0.0; d.len()];
    eq.stiffness()
        .residual_compensated(&d, &zero, &mut minus_kd);
    let num: f64 = -d.iter().zip(&minus_kd).map(|(a, b)| a * b).sum::<f64>();
    num / mass.bilinear(phi, phi)
}

/// M_w u for a vector with entry 0 ignored: link mass + tip mass on the elastic entries.
fn elastic_mass_times(eq: &ArmEquations, u: &[f64]) -> Vec<f64> {
    let mut d = u.to_vec();
    d[0] = 0.0;
    let mut out = vec![0.0; d.len()];
    eq.link_mass().mul_vec(&d, &mut out);
    let tip = eq.mesh().tip();
    out[tip] += eq.tip_mass() * d[tip];
    out[0] = 0.0;
    out
}

/// The elastic blocks of the relative mass and stiffness matrices (entries 1..n of the
/// paper's coordinates) and the hub coupling: M = [[J₀, cᵀ], [c, M_w]], K = [[0, 0], [0, K_ee]].
struct ElasticBlocks {
    mass: SymBand,
    stiffness: SymBand,
    c: Vec<f64>,
    j0: f64,
}

impl ElasticBlocks {
    fn new(eq: &ArmEquations) -> Self {
        let n = eq.dofs();
        let base = eq.base_mass();
        let kd = base.kd();
        let (mut mass, mut stiffness) = (SymBand::zeros(n - 1, kd), SymBand::zeros(n - 1, kd));
        for i in 0..n - 1 {
            for j in i.saturating_sub(kd)..=i {
                // M₀ restricted to the elastic coordinates is M_w (link and tip mass).
                mass.add(i, j, base.get(i + 1, j + 1));
                stiffness.add(i, j, eq.stiffness().get(i + 1, j + 1));
            }
        }
        // The hub column of the relative mass matrix is M₀ r (T e₀ = r).
        let r = eq.rigid_rotation();
        let mut m0r = vec![0.0; n];
        base.mul_vec(r, &mut m0r);
        let j0 = r.iter().zip(&m0r).map(|(a, b)| a * b).sum();
        Self {
            mass,
            stiffness,
            c: m0r[1..].to_vec(),
            j0,
        }
    }
}

/// The sign convention of [`fe_modes`]: tip deflection ≥ 0.
fn oriented(mut shape: Vec<f64>, tip: usize) -> Vec<f64> {
    if shape[tip] < 0.0 {
        shape.iter_mut().for_each(|v| *v = -*v);
    }
    shape
}

/// The lowest `count` flexible modes of the free hub, in absolute coordinates. The hub
/// row of the relative equations, J₀ q̈1 + cᵀd̈ = 0 (no stiffness on q1), gives q1 =
/// −cᵀd/J₀ in a mode, so the elastic part solves K_ee d = ω² (M_w − c cᵀ/J₀) d: banded
/// stiffness, banded-plus-rank-one mass (the Schur complement of J₀ in M, positive
/// definite), whose M-norm is the full relative M-norm of (q1, d).
fn truncated_free_modes(eq: &ArmEquations, count: usize) -> Result<Vec<Vec<f64>>, ExactError> {
    let blocks = ElasticBlocks::new(eq);
    let mass = |x: &[f64], y: &mut [f64]| {
        blocks.mass.mul_vec(x, y);
        let s = blocks.c.iter().zip(x).map(|(a, b)| a * b).sum::<f64>() / blocks.j0;
        for (yi, ci) in y.iter_mut().zip(&blocks.c) {
            *yi -= s * ci;
        }
    };
    let found = lowest_modes(&blocks.stiffness, &mass, count)
        .map_err(|e| ExactError::Decomposition(e.to_string()))?;
    let mesh = *eq.mesh();
    Ok(found
        .shapes
        .iter()
        .map(|d| {
            let q1 = -blocks.c.iter().zip(d).map(|(a, b)| a * b).sum::<f64>() / blocks.j0;
            let rel: Vec<f64> = std::iter::once(q1).chain(d.iter().copied()).collect();
            oriented(mesh.relative_to_absolute(&rel), mesh.tip())
        })
        .collect())
}

impl Basis {
    /// The free-hub basis: the rigid rotation r/√(rᵀM₀r) and the flexible modes of
    /// `K U = ω² M₀ U` (absolute coordinates), mapped to the paper's coordinates: all of
    /// them (`modes = None`, from the dense solver [`fe_modes`]) or the lowest `modes`
    /// (shift-and-invert Lanczos on the hub-condensed problem, [`truncated_free_modes`]).
    pub fn free(eq: &ArmEquations, modes: Option<usize>) -> Result<Self, ExactError> {
        let n = eq.dofs();
        let mesh = *eq.mesh();
        let flexible: Vec<Vec<f64>> = match modes {
            None => {
                let modes = fe_modes(&modal_beam(eq), FeProblem::Free, mesh.elements, n - 1)
                    .map_err(|e| ExactError::Decomposition(e.to_string()))?;
                (0..modes.len()).map(|i| modes.shape(i).to_vec()).collect()
            }
            Some(m) => truncated_free_modes(eq, m)?,
        };
        let m0 = eq.base_mass();
        let r = eq.rigid_rotation().to_vec();
        let j0 = m0.bilinear(&r, &r);
        let mut shapes: Vec<Vec<f64>> = vec![r.iter().map(|x| x / j0.sqrt()).collect()];
        let mut omega2 = vec![0.0];
        // The flexible modes are M₀-orthogonal to r only to the eigen-solver's round-off
        // (1e-14 at 20 elements); any rigid part left in them is propagated as an
        // oscillation instead of the hub's uniform turning, an error growing linearly in
        // time. So remove it exactly (one Gram–Schmidt step) and renormalize.
        let mut mr = vec![0.0; n];
        m0.mul_vec(&r, &mut mr);
        for mut phi in flexible {
            let c = phi.iter().zip(&mr).map(|(a, b)| a * b).sum::<f64>() / j0;
            for (p, ri) in phi.iter_mut().zip(&r) {
                *p -= c * ri;
            }
            let norm = m0.bilinear(&phi, &phi).sqrt();
            phi.iter_mut().for_each(|p| *p /= norm);
            omega2.push(rayleigh_quotient(
                eq,
                &mesh.absolute_to_relative(&phi),
                &phi,
                m0,
            ));
            shapes.push(phi);
        }
        Ok(Self::assemble(eq, &shapes, omega2, true))
    }

    /// The locked-hub basis: the modes of `K d = ω² M_w d` on the elastic coordinates, all
    /// of them (`modes = None`) or the lowest `modes` (Lanczos).
    pub fn locked(eq: &ArmEquations, modes: Option<usize>) -> Result<Self, ExactError> {
        let n = eq.dofs();
        let mesh = *eq.mesh();
        let (shapes, omega2) = match modes {
            None => {
                let modes = fe_modes(&modal_beam(eq), FeProblem::Locked, mesh.elements, n - 1)
                    .map_err(|e| ExactError::Decomposition(e.to_string()))?;
                (
                    (0..modes.len()).map(|i| modes.shape(i).to_vec()).collect(),
                    modes.eigenvalues().to_vec(),
                )
            }
            Some(m) => {
                let blocks = ElasticBlocks::new(eq);
                let found = lowest_modes(&blocks.stiffness, &|x, y| blocks.mass.mul_vec(x, y), m)
                    .map_err(|e| ExactError::Decomposition(e.to_string()))?;
                let shapes: Vec<Vec<f64>> = found
                    .shapes
                    .iter()
                    .map(|d| {
                        oriented(
                            std::iter::once(0.0).chain(d.iter().copied()).collect(),
                            mesh.tip(),
                        )
                    })
                    .collect();
                (shapes, found.omega2)
            }
        };
        Ok(Self::assemble(eq, &shapes, omega2, false))
    }

    fn assemble(eq: &ArmEquations, shapes: &[Vec<f64>], omega2: Vec<f64>, rigid: bool) -> Self {
        let n = eq.dofs();
        let k = shapes.len();
        let mesh = *eq.mesh();
        let m0 = eq.base_mass();
        // Columns of B: the shapes in the paper's coordinates.
        let mut rel: Vec<Vec<f64>> = shapes
            .iter()
            .map(|s| {
                if rigid {
                    mesh.absolute_to_relative(s)
                } else {
                    s.clone()
                }
            })
            .collect();
        if rigid {
            // The rigid rotation does not deform the link: its relative elastic part is
            // zero exactly (x_j/√J₀ − x_j·(1/√J₀) would leave round-off, and with it a
            // spurious damping coupling of the hub rate; regression test
            // `tests/regression_exact_rigid_rotation_rounding.rs`).
            rel[0][1..].fill(0.0);
        }
        let mut to_q = vec![0.0; n * k];
        for (j, col) in rel.iter().enumerate() {
            for i in 0..n {
                to_q[i * k + j] = col[i];
            }
        }
        // Rows of P: η = ΦᵀM₀ T q (free) or ΨᵀM_w d (locked).
        let mut from_q = vec![0.0; k * n];
        let r = eq.rigid_rotation();
        for (j, s) in shapes.iter().enumerate() {
            let row = &mut from_q[j * n..(j + 1) * n];
            if rigid {
                let mut g = vec![0.0; n];
                m0.mul_vec(s, &mut g);
                row.copy_from_slice(&g);
                // Tᵀg: entry 0 is rᵀg (T = I + (r − e₀)e₀ᵀ).
                row[0] = r.iter().zip(&g).map(|(a, b)| a * b).sum();
            } else {
                let g = elastic_mass_times(eq, s);
                row.copy_from_slice(&g);
            }
        }
        // N = Uᵀ M_w U over the relative elastic parts (entry 0 excluded).
        let mw_u: Vec<Vec<f64>> = rel.iter().map(|u| elastic_mass_times(eq, u)).collect();
        let mut mass_form = vec![0.0; k * k];
        for i in 0..k {
            for j in 0..k {
                mass_form[i * k + j] = (1..n).map(|p| rel[i][p] * mw_u[j][p]).sum();
            }
        }
        let hub: Vec<f64> = (0..k).map(|j| to_q[j]).collect();
        // c = (M₀ r)_e: the hub–link coupling of the relative mass matrix.
        let mut c = vec![0.0; n];
        m0.mul_vec(r, &mut c);
        c[0] = 0.0;
        let hold = if rigid {
            vec![0.0; k]
        } else {
            rel.iter()
                .map(|s| s.iter().zip(&c).map(|(a, b)| a * b).sum())
                .collect()
        };
        let momentum = if rigid {
            let mut m0r = vec![0.0; n];
            m0.mul_vec(r, &mut m0r);
            shapes
                .iter()
                .map(|s| s.iter().zip(&m0r).map(|(a, b)| a * b).sum())
                .collect()
        } else {
            hold.clone()
        };
        Basis {
            k,
            to_q,
            from_q,
            omega2,
            rigid,
            mass_form,
            hub,
            hold,
            momentum,
        }
    }

    /// Approximate heap size, bytes (for the cache's budget).
    pub fn bytes(&self) -> usize {
        8 * (self.to_q.len()
            + self.from_q.len()
            + self.omega2.len()
            + self.mass_form.len()
            + self.hub.len()
            + self.hold.len()
            + self.momentum.len())
    }

    /// η = P q.
    pub fn project(&self, q: &[f64], out: &mut [f64]) {
        let n = q.len();
        for (j, o) in out.iter_mut().enumerate() {
            *o = self.from_q[j * n..(j + 1) * n]
                .iter()
                .zip(q)
                .map(|(a, b)| a * b)
                .sum();
        }
    }

    /// q = B η.
    pub fn expand(&self, eta: &[f64], out: &mut [f64]) {
        let k = self.k;
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.to_q[i * k..(i + 1) * k]
                .iter()
                .zip(eta)
                .map(|(a, b)| a * b)
                .sum();
        }
    }
}

/// The joint torque law of a moving hub: τ = τ0 − k_p q1 − c_j q̇1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct HubLaw {
    /// Constant torque, N m (motor + set-angle term − Coulomb).
    pub torque: f64,
    /// Stiffness k_p, N m/rad.
    pub stiffness: f64,
    /// Damping c_j, N m s/rad (PD + viscous friction).
    pub damping: f64,
}

/// One term of the closed form: Re(coef · W · e^{λτ}) summed over a representative set
/// (complex eigenvalues with Im λ > 0, weight 2, and real ones, weight 1).
#[derive(Debug, Clone)]
pub(crate) struct Term {
    pub lambda: C64,
    /// Weight 2 (complex pair) or 1 (real eigenvalue).
    pub weight: f64,
    /// Non-zero entries of W over z = (η, η̇) (index, value).
    pub w: Vec<(usize, C64)>,
}

/// How β is found from z(0).
#[derive(Debug, Clone)]
enum Amplitudes {
    /// One oscillator per elastic coordinate i: terms `first..first + count` belong to it.
    Oscillators(Vec<Oscillator>),
    /// Dense: z_core(0) − z_p = V β over all eigenvectors (conjugates explicit).
    Dense {
        lu: ComplexLu,
        /// For each column of V: (term index, conjugated?).
        columns: Vec<(usize, bool)>,
        scale: Vec<f64>,
    },
}

#[derive(Debug, Clone, Copy)]
struct Oscillator {
    coordinate: usize,
    sigma: f64,
    /// Underdamped: one term; overdamped: two.
    term: usize,
    overdamped: bool,
}

/// The closed-form solution in one joint mode: z(τ) = p(τ) + Σ Re(coef_j W_j e^{λ_j τ}).
#[derive(Debug, Clone)]
pub(crate) struct ModeSolution {
    pub k: usize,
    pub terms: Vec<Term>,
    amplitudes: Amplitudes,
    /// Core z-indices (those not given by polynomials).
    core: Vec<usize>,
    /// Particular (constant) solution on the core, z units.
    particular: Vec<f64>,
    /// η_0 is a quadrature of η̇_0 (free hub without stiffness).
    cyclic: bool,
    /// η̇_0 is a polynomial (free hub without stiffness and joint damping): η̈_0 = f_0.
    polynomial_rate: bool,
    /// Each term's W in the paper's coordinates, (B W^η, B W^η̇) (2n entries per term,
    /// real and imaginary parts), for the direct evaluation of the state.
    pub physical_re: Vec<f64>,
    pub physical_im: Vec<f64>,
    /// LU of the (scaled) core matrix A, for the particular solution of another torque.
    core_lu: Option<nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>>,
    /// The η̇_0 entry of each term (cyclic η_0 with a damped rate; else zeros).
    rate_entries: Vec<C64>,
    /// Modal force of the constant torque, f̃ = τ0 a.
    pub force: Vec<f64>,
    /// Modal damping C̃ (k × k), for the dissipation.
    pub damping: Vec<f64>,
    /// Modal stiffness K̃ (k × k) including the hub's k_p.
    pub stiffness: Vec<f64>,
    /// Whether C̃ and K̃ are diagonal (classical modes).
    #[cfg_attr(not(test), allow(dead_code))]
    pub classical: bool,
    /// (Γ_ij, Γ'_ij) = (W_iᵀC̃W_j, W_iᵀC̃W̄_j) over the rate entries, T × T row-major: the
    /// dissipation's pair weights, shared by every phase of the joint mode.
    pub gamma: Vec<(C64, C64)>,
}

/// Near-critical oscillators are split to this relative distance from the double root.
const CRITICAL_SPLIT: f64 = 1e-7;

impl ModeSolution {
    /// The free (slipping) hub with torque law `law`; α, β Rayleigh coefficients.
    pub fn moving(basis: &Basis, law: HubLaw, alpha: f64, beta: f64) -> Result<Self, ExactError> {
        let k = basis.k;
        let a = &basis.hub;
        let mut stiffness = vec![0.0; k * k];
        let mut damping = vec![0.0; k * k];
        for i in 0..k {
            stiffness[i * k + i] = basis.omega2[i];
            damping[i * k + i] = beta * basis.omega2[i];
            for j in 0..k {
                stiffness[i * k + j] += law.stiffness * a[i] * a[j];
                damping[i * k + j] +=
                    alpha * basis.mass_form[i * k + j] + law.damping * a[i] * a[j];
            }
        }
        let force: Vec<f64> = a.iter().map(|x| law.torque * x).collect();
        let cyclic = law.stiffness == 0.0;
        let polynomial_rate = cyclic && law.damping == 0.0;
        let classical = alpha == 0.0 && law.damping == 0.0 && law.stiffness == 0.0;
        Self::build(
            basis,
            stiffness,
            damping,
            force,
            cyclic,
            polynomial_rate,
            classical,
        )
    }

    /// The same modes under another constant hub torque (slipping the other way: the
    /// Coulomb torque changes sign, the matrices do not): only the particular solution and
    /// the polynomial force are new, the decomposition is shared.
    pub fn with_torque(&self, basis: &Basis, torque: f64) -> Result<Self, ExactError> {
        let mut sol = self.clone();
        sol.force = basis.hub.iter().map(|x| torque * x).collect();
        let k = self.k;
        match (&self.core_lu, &self.amplitudes) {
            (Some(lu), Amplitudes::Dense { scale, .. }) => {
                let g = DVector::<f64>::from_iterator(
                    self.core.len(),
                    self.core
                        .iter()
                        .map(|&c| if c >= k { -sol.force[c - k] } else { 0.0 }),
                );
                let zp = lu
                    .solve(&g)
                    .ok_or_else(|| ExactError::Decomposition("singular core matrix".into()))?;
                sol.particular = (0..zp.len()).map(|r| zp[r] / scale[r]).collect();
            }
            _ => {
                sol.particular = self
                    .core
                    .iter()
                    .map(|&c| {
                        if c < k {
                            sol.force[c] / self.stiffness[c * k + c]
                        } else {
                            0.0
                        }
                    })
                    .collect();
            }
        }
        Ok(sol)
    }

    /// The locked hub (stuck joint): classical modes of the clamped link.
    pub fn locked(basis: &Basis, alpha: f64, beta: f64) -> Result<Self, ExactError> {
        let k = basis.k;
        let mut stiffness = vec![0.0; k * k];
        let mut damping = vec![0.0; k * k];
        for i in 0..k {
            stiffness[i * k + i] = basis.omega2[i];
            damping[i * k + i] = alpha + beta * basis.omega2[i];
        }
        Self::build(basis, stiffness, damping, vec![0.0; k], false, false, true)
    }

    #[allow(clippy::too_many_arguments)]
    fn build(
        basis: &Basis,
        stiffness: Vec<f64>,
        damping: Vec<f64>,
        force: Vec<f64>,
        cyclic: bool,
        polynomial_rate: bool,
        classical: bool,
    ) -> Result<Self, ExactError> {
        let k = basis.k;
        let rigid = basis.rigid;
        // Core: positions (without η_0 if cyclic), velocities (without η̇_0 if polynomial).
        let mut core: Vec<usize> = Vec::with_capacity(2 * k);
        for i in 0..k {
            if !(rigid && i == 0 && cyclic) {
                core.push(i);
            }
        }
        for i in 0..k {
            if !(rigid && i == 0 && polynomial_rate) {
                core.push(k + i);
            }
        }
        let mut sol = ModeSolution {
            k,
            terms: Vec::new(),
            physical_re: Vec::new(),
            physical_im: Vec::new(),
            core_lu: None,
            rate_entries: Vec::new(),
            amplitudes: Amplitudes::Oscillators(Vec::new()),
            core,
            particular: Vec::new(),
            cyclic: rigid && cyclic,
            polynomial_rate: rigid && polynomial_rate,
            force,
            damping,
            stiffness,
            classical,
            gamma: Vec::new(),
        };
        if classical {
            sol.build_oscillators(basis)?;
        } else {
            sol.build_dense(basis)?;
        }
        let n = basis.to_q.len() / k;
        for t in &sol.terms {
            let mut re = vec![0.0; 2 * n];
            let mut im = vec![0.0; 2 * n];
            for &(i, w) in &t.w {
                let (col, off) = if i < k { (i, 0) } else { (i - k, n) };
                for r in 0..n {
                    let b = basis.to_q[r * k + col];
                    re[off + r] += b * w.re;
                    im[off + r] += b * w.im;
                }
            }
            sol.physical_re.extend_from_slice(&re);
            sol.physical_im.extend_from_slice(&im);
        }
        sol.gamma = pair_weights(&sol.terms, &sol.damping, k);
        Ok(sol)
    }

    /// Approximate heap size, bytes (for the cache's budget).
    pub fn bytes(&self) -> usize {
        let t = self.terms.len();
        let w: usize = self.terms.iter().map(|t| t.w.len()).sum();
        let lu = match &self.amplitudes {
            Amplitudes::Dense { columns, .. } => 16 * columns.len() * columns.len(),
            Amplitudes::Oscillators(o) => 32 * o.len(),
        };
        let m = self.core.len();
        8 * (self.physical_re.len() + self.physical_im.len())
            + 24 * w
            + 32 * self.gamma.len()
            + lu
            + 8 * m * m
            + 8 * (self.damping.len() + self.stiffness.len())
            + 64 * t
    }

    /// Whether η₀ is the quadrature of a damped rate ([`Self::integrated_rate`]).
    pub fn integrates_rate(&self) -> bool {
        self.cyclic && !self.polynomial_rate
    }

    /// The η̇₀ entry of term `j`'s W (zero unless [`Self::integrates_rate`]).
    pub fn rate_entry(&self, j: usize) -> C64 {
        self.rate_entries[j]
    }

    fn build_oscillators(&mut self, basis: &Basis) -> Result<(), ExactError> {
        let k = self.k;
        let mut osc = Vec::new();
        let mut particular = vec![0.0; 2 * k];
        let first = usize::from(basis.rigid);
        if basis.rigid && !self.polynomial_rate {
            return Err(ExactError::Decomposition(
                "classical modes need a hub without stiffness and damping".into(),
            ));
        }
        for i in first..k {
            let w2 = self.stiffness[i * k + i];
            if w2.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                return Err(ExactError::Decomposition(format!(
                    "flexible mode {i} has ω² = {w2:e} ≤ 0"
                )));
            }
            let omega = w2.sqrt();
            let sigma = 0.5 * self.damping[i * k + i];
            particular[i] = self.force[i] / w2;
            let disc = sigma * sigma - w2;
            let term = self.terms.len();
            if disc < -(CRITICAL_SPLIT * omega).powi(2) {
                let wd = (-disc).sqrt();
                let lambda = C64::new(-sigma, wd);
                self.terms.push(Term {
                    lambda,
                    weight: 2.0,
                    w: vec![(i, C64::new(1.0, 0.0)), (k + i, lambda)],
                });
                osc.push(Oscillator {
                    coordinate: i,
                    sigma,
                    term,
                    overdamped: false,
                });
            } else {
                let kappa = disc.max(0.0).sqrt().max(CRITICAL_SPLIT * omega);
                // λ1 = −σ + κ computed without cancellation: (−σ + κ)(−σ − κ) = ω² (for κ² = σ² − ω²).
                let l2 = -sigma - kappa;
                let l1 = if disc > 0.0 { w2 / l2 } else { -sigma + kappa };
                for l in [l1, l2] {
                    let lambda = C64::new(l, 0.0);
                    self.terms.push(Term {
                        lambda,
                        weight: 1.0,
                        w: vec![(i, C64::new(1.0, 0.0)), (k + i, lambda)],
                    });
                }
                osc.push(Oscillator {
                    coordinate: i,
                    sigma,
                    term,
                    overdamped: true,
                });
            }
        }
        self.particular = self.core.iter().map(|&c| particular[c]).collect();
        self.amplitudes = Amplitudes::Oscillators(osc);
        Ok(())
    }

    fn build_dense(&mut self, basis: &Basis) -> Result<(), ExactError> {
        let k = self.k;
        let m = self.core.len();
        let position = |c: usize| c < k;
        // Scale positions by ω (elastic) so that the matrix has the size of the frequencies.
        let scale: Vec<f64> = self
            .core
            .iter()
            .map(|&c| {
                if position(c) && basis.omega2[c] > 0.0 {
                    basis.omega2[c].sqrt()
                } else {
                    1.0
                }
            })
            .collect();
        let slot = |c: usize| self.core.iter().position(|&x| x == c);
        let mut a = DMatrix::<f64>::zeros(m, m);
        let mut g = DVector::<f64>::zeros(m);
        for (row, &c) in self.core.iter().enumerate() {
            if position(c) {
                let col = slot(k + c).ok_or_else(|| {
                    ExactError::Decomposition("a position without its rate in the core".into())
                })?;
                a[(row, col)] = scale[row] / scale[col];
            } else {
                let i = c - k;
                for j in 0..k {
                    let kij = self.stiffness[i * k + j];
                    if kij != 0.0 {
                        match slot(j) {
                            Some(col) => a[(row, col)] -= kij / scale[col],
                            None => {
                                return Err(ExactError::Decomposition(
                                    "stiffness on a cyclic coordinate".into(),
                                ));
                            }
                        }
                    }
                    let cij = self.damping[i * k + j];
                    if cij != 0.0 {
                        match slot(k + j) {
                            Some(col) => a[(row, col)] -= cij,
                            None => {
                                return Err(ExactError::Decomposition(
                                    "damping on a polynomial rate".into(),
                                ));
                            }
                        }
                    }
                }
                g[row] = self.force[i];
            }
        }
        // Particular solution z_p = −A⁻¹g (A is nonsingular on the core).
        let core_lu = a.clone().lu();
        let zp = core_lu
            .solve(&(-&g))
            .ok_or_else(|| ExactError::Decomposition("singular core matrix".into()))?;
        self.particular = (0..m).map(|r| zp[r] / scale[r]).collect();
        self.core_lu = Some(core_lu);
        let (mut values, mut vectors) = eigen(&a)?;
        // Eigenvalues much smaller than ‖A‖ (the joint's slow viscous decay, the lowest
        // modes) carry the Schur form's absolute error ε‖A‖ as a large relative one: two
        // Newton steps on (A − λI)v = 0, vᴴδv = 0 make them accurate to their own size.
        let big = a.iter().fold(0.0f64, |s, x| s.max(x.abs()));
        for e in 0..m {
            if values[e].im >= 0.0 && (values[e].norm() < 1e-2 * big) {
                let (l, v) = refine(&a, values[e], vectors.column(e).into_owned());
                values[e] = l;
                vectors.set_column(e, &v);
            }
        }
        // Representatives and the columns of V.
        let norm_a = a.iter().fold(0.0f64, |s, x| s.max(x.abs())).max(1.0);
        let tol = 1e-9 * norm_a;
        let mut columns = Vec::with_capacity(m);
        let mut v = DMatrix::<C64>::zeros(m, m);
        let mut used = vec![false; m];
        let mut order: Vec<usize> = (0..m).collect();
        order.sort_by(|&p, &q| values[q].im.total_cmp(&values[p].im));
        let mut col = 0;
        for &e in &order {
            if used[e] {
                continue;
            }
            used[e] = true;
            let lambda = values[e];
            let vec_e: Vec<C64> = (0..m).map(|r| vectors[(r, e)]).collect();
            if lambda.im > tol {
                // Mark the partner (closest to the conjugate) as used.
                let partner = (0..m)
                    .filter(|&p| !used[p])
                    .min_by(|&p, &q| {
                        (values[p] - lambda.conj())
                            .norm()
                            .total_cmp(&(values[q] - lambda.conj()).norm())
                    })
                    .ok_or_else(|| ExactError::Decomposition("unpaired eigenvalue".into()))?;
                if (values[partner] - lambda.conj()).norm() > 1e-6 * lambda.norm().max(1.0) {
                    return Err(ExactError::Decomposition(format!(
                        "eigenvalue {lambda} has no conjugate partner"
                    )));
                }
                used[partner] = true;
                let term = self.push_term(lambda, 2.0, &vec_e, &scale, k);
                for r in 0..m {
                    v[(r, col)] = vec_e[r];
                    v[(r, col + 1)] = vec_e[r].conj();
                }
                columns.push((term, false));
                columns.push((term, true));
                col += 2;
            } else if lambda.im >= -tol {
                // Real eigenvalue: a real eigenvector (rotate the phase of the largest entry).
                let big = vec_e
                    .iter()
                    .copied()
                    .max_by(|p, q| p.norm().total_cmp(&q.norm()))
                    .unwrap_or(C64::new(1.0, 0.0));
                let phase = big.conj() / big.norm();
                let real: Vec<C64> = vec_e
                    .iter()
                    .map(|x| C64::new((x * phase).re, 0.0))
                    .collect();
                let term = self.push_term(C64::new(lambda.re, 0.0), 1.0, &real, &scale, k);
                for r in 0..m {
                    v[(r, col)] = real[r];
                }
                columns.push((term, false));
                col += 1;
            } else {
                return Err(ExactError::Decomposition(format!(
                    "eigenvalue {lambda} without its conjugate"
                )));
            }
        }
        let lu = ComplexLu::new(m, |r, c| v[(r, c)]);
        self.amplitudes = Amplitudes::Dense { lu, columns, scale };
        Ok(())
    }

    /// Adds a term from a core eigenvector (scaled core units) and returns its index.
    fn push_term(
        &mut self,
        lambda: C64,
        weight: f64,
        vec: &[C64],
        scale: &[f64],
        k: usize,
    ) -> usize {
        let w: Vec<(usize, C64)> = self
            .core
            .iter()
            .zip(vec)
            .zip(scale)
            .map(|((&c, &x), &s)| (c, x / s))
            .collect();
        // η_0 = ∫η̇_0 is not a term entry (W/λ e^{λτ} plus an offset would cancel for the
        // joint's slow decay, |c W/λ| ~ 10³ rad): it is summed through φ(λ, τ) instead.
        let rate = if self.cyclic && !self.polynomial_rate {
            w.iter()
                .find(|(c, _)| *c == k)
                .map_or(C64::new(0.0, 0.0), |&(_, r)| r)
        } else {
            C64::new(0.0, 0.0)
        };
        self.rate_entries.push(rate);
        self.terms.push(Term { lambda, weight, w });
        self.terms.len() - 1
    }

    /// The phase constants for the initial modal state z0 = (η(0), η̇(0)): the polynomial
    /// p(τ) = p0 + p1 τ + p2 τ² and the coefficients coef_j = weight_j β_j.
    pub fn phase(&self, z0: &[f64]) -> Result<(Vec<[f64; 3]>, Vec<C64>), ExactError> {
        let k = self.k;
        let mut poly = vec![[0.0; 3]; 2 * k];
        for (&c, &p) in self.core.iter().zip(&self.particular) {
            poly[c][0] = p;
        }
        let mut coef = vec![C64::new(0.0, 0.0); self.terms.len()];
        match &self.amplitudes {
            Amplitudes::Oscillators(osc) => {
                for o in osc {
                    let i = o.coordinate;
                    let x0 = z0[i] - poly[i][0];
                    let v0 = z0[k + i];
                    if o.overdamped {
                        let l1 = self.terms[o.term].lambda.re;
                        let l2 = self.terms[o.term + 1].lambda.re;
                        let d = l1 - l2;
                        coef[o.term] = C64::new((v0 - l2 * x0) / d, 0.0);
                        coef[o.term + 1] = C64::new((l1 * x0 - v0) / d, 0.0);
                    } else {
                        let wd = self.terms[o.term].lambda.im;
                        coef[o.term] = C64::new(x0, -(v0 + o.sigma * x0) / wd);
                    }
                }
            }
            Amplitudes::Dense { lu, columns, scale } => {
                let rhs: Vec<C64> = self
                    .core
                    .iter()
                    .zip(&self.particular)
                    .zip(scale)
                    .map(|((&c, &p), &s)| C64::new((z0[c] - p) * s, 0.0))
                    .collect();
                let beta = lu.solve(&rhs).ok_or_else(|| {
                    ExactError::Decomposition("singular eigenvector matrix".into())
                })?;
                for (col, &(term, conj)) in columns.iter().enumerate() {
                    if !conj {
                        coef[term] = beta[col] * self.terms[term].weight;
                    }
                }
            }
        }
        // Polynomial coordinates.
        if self.polynomial_rate {
            let f0 = self.force[0];
            poly[k] = [z0[k], f0, 0.0];
            poly[0] = [z0[0], z0[k], 0.5 * f0];
        } else if self.cyclic {
            // η_0(τ) = η_0(0) + z_p[η̇_0] τ + [`Self::integrated_rate`].
            poly[0] = [z0[0], poly[k][0], 0.0];
        }
        Ok((poly, coef))
    }

    /// For a cyclic η_0 with a damped rate, the coefficients coef_j W_j[η̇_0] of its
    /// φ(λ_j, τ) terms ([`ModeSolution::integrated_rate`]); None otherwise (η_0 is then
    /// held by its polynomial and the terms' W_j).
    pub fn integrated_rate_coefficients(&self, coef: &[C64]) -> Option<Vec<C64>> {
        if !self.cyclic || self.polynomial_rate {
            return None;
        }
        Some(
            self.rate_entries
                .iter()
                .zip(coef)
                .map(|(r, c)| c * r)
                .collect(),
        )
    }

    /// For a cyclic η_0 with a damped rate: Σ_j Re(coef_j W_j[η̇_0] φ(λ_j, τ)), the part of
    /// η_0(τ) beyond its polynomial (0 otherwise); `e` holds e^{λ_j τ}.
    pub fn integrated_rate(&self, coef: &[C64], e: &[C64], tau: f64) -> f64 {
        if !self.cyclic || self.polynomial_rate {
            return 0.0;
        }
        self.terms
            .iter()
            .zip(&self.rate_entries)
            .zip(coef.iter().zip(e))
            .map(|((t, r), (c, e))| (c * r * super::phi_given(t.lambda, tau, *e)).re)
            .sum()
    }
}

/// (W_iᵀC̃W_j, W_iᵀC̃W̄_j) over the rate entries of the terms (T × T, row-major).
fn pair_weights(terms: &[Term], cm: &[f64], k: usize) -> Vec<(C64, C64)> {
    // C̃ W_j^v for each term.
    let cw: Vec<Vec<C64>> = terms
        .iter()
        .map(|t| {
            let mut g = vec![C64::new(0.0, 0.0); k];
            for &(i, w) in &t.w {
                if i >= k {
                    let a = i - k;
                    for (b, gb) in g.iter_mut().enumerate() {
                        let c = cm[b * k + a];
                        if c != 0.0 {
                            *gb += w * c;
                        }
                    }
                }
            }
            g
        })
        .collect();
    let mut out = Vec::with_capacity(terms.len() * terms.len());
    for ti in terms {
        for cwj in &cw {
            let mut g = C64::new(0.0, 0.0);
            let mut gc = C64::new(0.0, 0.0);
            for &(a, w) in &ti.w {
                if a >= k {
                    g += w * cwj[a - k];
                    gc += w * cwj[a - k].conj();
                }
            }
            out.push((g, gc));
        }
    }
    out
}

/// Eigenvalues and right eigenvectors of a real matrix: the real Schur form A = Q T Qᵀ
/// (nalgebra; T quasi-triangular, a 2 × 2 diagonal block per complex pair), then for each
/// eigenvalue λ the back-substitution of (T − λI)x = 0 in complex arithmetic over T's
/// blocks (as LAPACK's `dtrevc`), v = Qx, each vector normalized. The residuals
/// ‖A v − λ v‖ are checked against ‖A‖. (The complex Schur form of the same real matrix,
/// used before, cost four times the arithmetic: 13 M of a cold run's 30 M instructions.)
fn eigen(a: &DMatrix<f64>) -> Result<(Vec<C64>, DMatrix<C64>), ExactError> {
    let m = a.nrows();
    let schur = nalgebra::linalg::Schur::try_new(a.clone(), f64::EPSILON, 100 * m.max(10))
        .ok_or_else(|| ExactError::Decomposition("the Schur iteration did not converge".into()))?;
    let (q, t) = schur.unpack();
    let norm = t
        .iter()
        .fold(0.0f64, |s, x| s.max(x.abs()))
        .max(f64::MIN_POSITIVE);
    let small = f64::EPSILON * norm;
    // T's diagonal blocks (first row, size) and their eigenvalues, a complex pair's with
    // the positive imaginary part first.
    let mut blocks = Vec::with_capacity(m);
    let mut values = Vec::with_capacity(m);
    let mut owner = Vec::with_capacity(m);
    let mut r = 0;
    while r < m {
        if r + 1 < m && t[(r + 1, r)] != 0.0 {
            let (p, b, c, d) = (t[(r, r)], t[(r, r + 1)], t[(r + 1, r)], t[(r + 1, r + 1)]);
            let half = 0.5 * (p - d);
            let disc = half * half + b * c;
            let mid = 0.5 * (p + d);
            if disc >= 0.0 {
                let root = disc.sqrt();
                values.extend([C64::new(mid + root, 0.0), C64::new(mid - root, 0.0)]);
            } else {
                let root = (-disc).sqrt();
                values.extend([C64::new(mid, root), C64::new(mid, -root)]);
            }
            owner.extend([blocks.len(); 2]);
            blocks.push((r, 2));
            r += 2;
        } else {
            values.push(C64::new(t[(r, r)], 0.0));
            owner.push(blocks.len());
            blocks.push((r, 1));
            r += 1;
        }
    }
    let tc = |i: usize, j: usize| C64::new(t[(i, j)], 0.0);
    let guard = |d: C64| {
        if d.norm() < small {
            C64::new(small, 0.0)
        } else {
            d
        }
    };
    let mut x = DMatrix::<C64>::zeros(m, m);
    for (kk, &lambda) in values.iter().enumerate() {
        let (r0, size) = blocks[owner[kk]];
        // The block's own null vector.
        if size == 1 {
            x[(r0, kk)] = C64::new(1.0, 0.0);
        } else {
            let (b, c) = (tc(r0, r0 + 1), tc(r0 + 1, r0));
            let first = [b, lambda - tc(r0, r0)];
            let second = [lambda - tc(r0 + 1, r0 + 1), c];
            let size_of = |y: &[C64; 2]| y[0].norm() + y[1].norm();
            let y = if size_of(&first) >= size_of(&second) {
                first
            } else {
                second
            };
            x[(r0, kk)] = y[0];
            x[(r0 + 1, kk)] = y[1];
        }
        let last = r0 + size;
        for &(i, sz) in blocks[..owner[kk]].iter().rev() {
            let rhs = |row: usize| {
                let mut s = C64::new(0.0, 0.0);
                for j in i + sz..last {
                    s += tc(row, j) * x[(j, kk)];
                }
                -s
            };
            if sz == 1 {
                x[(i, kk)] = rhs(i) / guard(tc(i, i) - lambda);
            } else {
                let (p, b) = (tc(i, i) - lambda, tc(i, i + 1));
                let (c, d) = (tc(i + 1, i), tc(i + 1, i + 1) - lambda);
                let (f, g) = (rhs(i), rhs(i + 1));
                let det = p * d - b * c;
                let det = if det.norm() < small * norm {
                    C64::new(small * norm, 0.0)
                } else {
                    det
                };
                x[(i, kk)] = (f * d - b * g) / det;
                x[(i + 1, kk)] = (p * g - c * f) / det;
            }
        }
    }
    let mut v = real_times_complex(&q, &x, &blocks, &owner);
    for mut col in v.column_iter_mut() {
        let nrm = col.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        col /= C64::new(nrm, 0.0);
    }
    // Residual check.
    let av = real_times_complex(a, &v, &[(0, m)], &vec![0; m]);
    let anorm = a.iter().fold(0.0f64, |s, x| s.max(x.abs())) * m as f64;
    for kk in 0..m {
        let r = (0..m)
            .map(|i| (av[(i, kk)] - values[kk] * v[(i, kk)]).norm_sqr())
            .sum::<f64>()
            .sqrt();
        if r.is_nan() || r > 1e-8 * anorm.max(1.0) {
            return Err(ExactError::Decomposition(format!(
                "eigenvector {kk} of λ = {} has residual {r:e}",
                values[kk]
            )));
        }
    }
    Ok((values, v))
}

/// The product of a real matrix and a complex one whose column c is zero below the
/// last row of the diagonal block `blocks[owner[c]]` (first row, size), as the complex
/// product `q·x` sums it (over the rows of x in order; a real entry's zero imaginary
/// part, and the zero rows left out, add only zeros), at half its arithmetic.
fn real_times_complex(
    q: &DMatrix<f64>,
    x: &DMatrix<C64>,
    blocks: &[(usize, usize)],
    owner: &[usize],
) -> DMatrix<C64> {
    let (m, n) = (q.nrows(), x.ncols());
    let (qs, xs) = (q.as_slice(), x.as_slice());
    let mut out = DMatrix::<C64>::zeros(m, n);
    let (mut re, mut im) = (vec![0.0; m], vec![0.0; m]);
    for (c, (o, xc)) in out
        .as_mut_slice()
        .chunks_exact_mut(m)
        .zip(xs.chunks_exact(x.nrows()))
        .enumerate()
    {
        let (r0, size) = blocks[owner[c]];
        re.fill(0.0);
        im.fill(0.0);
        for (xj, qj) in xc[..r0 + size].iter().zip(qs.chunks_exact(m)) {
            for ((r, i), qij) in re.iter_mut().zip(im.iter_mut()).zip(qj) {
                *r += qij * xj.re;
                *i += qij * xj.im;
            }
        }
        for (o, (r, i)) in o.iter_mut().zip(re.iter().zip(&im)) {
            *o = C64::new(*r, *i);
        }
    }
    out
}

/// Newton's method on the eigenpair (λ, v) of the real matrix `a`: the bordered system
/// [A − λI, −v; vᴴ, 0][δv; δλ] = [−(Av − λv); 0], two steps.
fn refine(a: &DMatrix<f64>, lambda: C64, v: DVector<C64>) -> (C64, DVector<C64>) {
    let m = a.nrows();
    let ac = a.map(|x| C64::new(x, 0.0));
    let (mut lambda, mut v) = (lambda, v);
    for _ in 0..2 {
        let r = &ac * &v - &v * lambda;
        let mut b = DMatrix::<C64>::zeros(m + 1, m + 1);
        b.view_mut((0, 0), (m, m)).copy_from(&ac);
        for i in 0..m {
            b[(i, i)] -= lambda;
            b[(i, m)] = -v[i];
            b[(m, i)] = v[i].conj();
        }
        let mut rhs = DVector::<C64>::zeros(m + 1);
        for i in 0..m {
            rhs[i] = -r[i];
        }
        let Some(d) = ComplexLu::new(m + 1, |r, c| b[(r, c)]).solve(rhs.as_slice()) else {
            break;
        };
        for i in 0..m {
            v[i] += d[i];
        }
        lambda += d[m];
        if lambda.im.abs() <= 1e-300 {
            lambda.im = 0.0;
        }
    }
    let nrm = v.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
    (lambda, v / C64::new(nrm, 0.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigen_of_a_damped_oscillator_pair() {
        // Two coupled damped oscillators in first-order form.
        let a = DMatrix::from_row_slice(
            4,
            4,
            &[
                0.0, 0.0, 1.0, 0.0, //
                0.0, 0.0, 0.0, 1.0, //
                -4.0, 1.0, -0.1, 0.05, //
                1.0, -9.0, 0.05, -0.3,
            ],
        );
        let (values, vectors) = eigen(&a).unwrap();
        for kk in 0..4 {
            let v = vectors.column(kk).into_owned();
            let av = a.map(|x| C64::new(x, 0.0)) * &v;
            let r = (av - v * values[kk]).norm();
            assert!(r < 1e-13, "{r}");
        }
        let trace: f64 = values.iter().map(|l| l.re).sum();
        assert!((trace - -0.4).abs() < 1e-13);
    }

    #[test]
    fn eigen_of_random_real_matrices_from_the_real_schur_form() {
        // Random dense 3 × 3 … 30 × 30 matrices (real and complex eigenvalues mixed, the
        // 2 × 2 blocks of the real Schur form): every pair (λ, v) has a residual at the
        // rounding of ‖A‖, the eigenvalues sum to the trace, and complex ones come in
        // conjugate pairs.
        let mut next = super::super::test_draws(0x2545_f491_4f6c_dd1d);
        for m in [3, 4, 7, 12, 30] {
            let a = DMatrix::from_fn(m, m, |_, _| next());
            let (values, vectors) = eigen(&a).unwrap();
            let ac = a.map(|x| C64::new(x, 0.0));
            let norm = a.iter().fold(0.0f64, |s, x| s.max(x.abs()));
            for (kk, l) in values.iter().enumerate() {
                let v = vectors.column(kk).into_owned();
                let r = (&ac * &v - &v * *l).norm();
                assert!(r < 1e-12 * norm * m as f64, "m = {m}, λ = {l}: {r:e}");
                if l.im != 0.0 {
                    assert!(
                        values.iter().any(|x| (x - l.conj()).norm() < 1e-12 * norm),
                        "m = {m}: {l} without its conjugate"
                    );
                }
            }
            let trace: f64 = (0..m).map(|i| a[(i, i)]).sum();
            let sum: C64 = values.iter().sum();
            assert!(
                (sum.re - trace).abs() < 1e-12 * norm * m as f64
                    && sum.im.abs() < 1e-12 * norm * m as f64
            );
        }
    }
}

#[cfg(test)]
mod truncation_tests {
    use super::*;
    use crate::model::Arm;

    /// The lowest modes from Lanczos against the dense solver's, on both hub conditions:
    /// the same frequencies and shapes (up to round-off), M₀-orthonormal.
    #[test]
    fn lanczos_bases_match_the_dense_ones() {
        let eq = ArmEquations::new(
            &Arm::paper(),
            1.05,
            24,
            crate::dynamics::Model::Linear,
            None,
        )
        .unwrap();
        let n = eq.dofs();
        for locked in [false, true] {
            let (full, cut) = if locked {
                (
                    Basis::locked(&eq, None).unwrap(),
                    Basis::locked(&eq, Some(12)).unwrap(),
                )
            } else {
                (
                    Basis::free(&eq, None).unwrap(),
                    Basis::free(&eq, Some(12)).unwrap(),
                )
            };
            let first = usize::from(!locked);
            assert_eq!(cut.k, 12 + first);
            for j in 0..cut.k {
                let (a, b) = (full.omega2[j], cut.omega2[j]);
                assert!(
                    (a - b).abs() <= 1e-12 * a.max(1.0),
                    "locked {locked}: ω²[{j}] {a} vs {b}"
                );
                // Columns of B (shapes in the paper's coordinates), same sign convention.
                let worst = (0..n)
                    .map(|i| (full.to_q[i * full.k + j] - cut.to_q[i * cut.k + j]).abs())
                    .fold(0.0, f64::max);
                let size = (0..n)
                    .map(|i| full.to_q[i * full.k + j].abs())
                    .fold(0.0, f64::max);
                assert!(
                    worst <= 1e-9 * size,
                    "locked {locked}: shape {j}: {worst:e} of {size:e}"
                );
            }
            // P B = I on the truncated basis (the projection is M-orthogonal).
            for j in 0..cut.k {
                let col: Vec<f64> = (0..n).map(|i| cut.to_q[i * cut.k + j]).collect();
                let mut eta = vec![0.0; cut.k];
                cut.project(&col, &mut eta);
                for (i, e) in eta.iter().enumerate() {
                    let want = if i == j { 1.0 } else { 0.0 };
                    assert!(
                        (e - want).abs() < 1e-12,
                        "locked {locked}: (PB)[{i}][{j}] = {e}"
                    );
                }
            }
        }
    }
}

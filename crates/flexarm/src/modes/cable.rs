//! Natural frequencies of the geometrically exact link (the ANCF cable of
//! [`crate::dynamics::cable`]) about its steadily spinning, centrifugally stretched state
//! (issue 12): hub driven at Ω or hub free, every coordinate of the cable (bending *and*
//! axial), the gyroscopic (Coriolis) coupling of the two kept.
//!
//! # Relative equilibrium
//! Spinning steadily at Ω, the link is straight along the hub direction and stretched by its
//! centrifugal load. In the cable's coordinates p = (λ, q1, r_1, r'_1, …) the motion is
//! p₀(t) = T(Ωt) p̄ + Ωt e_{q1}, where T(φ) rotates every node vector (r_i, r'_i) by φ and
//! leaves λ and q1 alone (the root slope r'_0 = λ e(q1) turns through q1). The equations
//! R(p, ṗ, p̈) = 0 of the cable are equivariant under this rotation (the strain energy and M̄
//! are invariant, the node rows turn with the nodes), so with Ĵ = T'(0) (the quarter turn
//! J = [[0, −1], [1, 0]] on each node vector, zero on λ and q1) the velocities and
//! accelerations of the steady motion are T(ṗ̄), T(p̈̄) with
//!
//!   ṗ̄ = Ω Ĵ p̄ + Ω e_{q1},  p̈̄ = Ω² Ĵ² p̄,
//!
//! and p̄ solves R(p̄, ṗ̄, p̈̄) = 0 with the hub torque zero (no damping acts on a rigid
//! rotation). It is found by Newton's method from the straight, unstretched link, with the
//! derivative dR/dp̄ = K below (the q1 row, the torque, is left out: by the symmetry of the
//! straight configuration it vanishes, and the torque is reported as a check).
//!
//! # Linearization in the co-rotating frame
//! A perturbation δp = T(Ωt) ξ has δṗ = T(ξ̇ + ΩĴξ) and δp̈ = T(ξ̈ + 2ΩĴξ̇ + Ω²Ĵ²ξ). With the
//! cable's tangent at (p̄, ṗ̄, p̈̄) — M(p), K_p = ∂R/∂p, C_v = ∂R/∂ṗ
//! ([`CableEquations::tangent`]) — and equivariance (the tangent along p₀(t) is T(Ωt) times the
//! one at t = 0), the linearized equations are time invariant:
//!
//!   M ξ̈ + G ξ̇ + K ξ = 0,  G = 2Ω M Ĵ + C_v,  K = K_p + Ω C_v Ĵ + Ω² M Ĵ².
//!
//! They are the linearization of the Lagrangian in the rotating frame, T₂ + T₁ + T₀ − V: K is
//! the Hessian of the amended potential V − T₀ (symmetric), G the gyroscopic matrix of T₁
//! (skew-symmetric). Both properties are measured at every solve ([`CableModes::asymmetry`],
//! ~1e-15 relative) and the parts that break them (rounding) are dropped.
//! The link is undamped for the modes (natural frequencies).
//!
//! **Hub driven** (q1 = Ωt prescribed): δq1 = 0, the q1 row and column go.
//!
//! **Hub free**: the rigid rotation ξ_r = e_{q1} + Ĵp̄ (q1 and every node turned together) has
//! K ξ_r = 0 (measured, [`CableModes::rigid_residual`]). In the coordinates ξ = T_h ξ_h,
//! T_h = I + (Ĵp̄) e_{q1}ᵀ (the nodes measured from the turned hub) the hub angle φ is cyclic:
//! the q1 row and column of K_h = T_hᵀKT_h vanish, and the q1 equation integrates to the
//! conserved (linearized) angular momentum c = m_qq φ̇ + mᵀξ̇_r − gᵀξ_r, with m = M_h[r, q1],
//! m_qq = M_h[q1, q1], g = G_h[r, q1]. Every oscillating mode has c = 0 (a constant that
//! oscillates), and Routh's reduction with c = 0 leaves
//!
//!   M' = M_rr − m mᵀ/m_qq,  G' = G_rr + (m gᵀ − g mᵀ)/m_qq,  K' = K_rr + g gᵀ/m_qq,
//!
//! again symmetric positive definite, skew and symmetric; φ follows from
//! iω φ = −(iω mᵀx − gᵀx)/m_qq. At Ω = 0 these are the free-joint modes with the rigid mode
//! left out, as in [`super::fe`].
//!
//! # Eigen-solve
//! With x e^{iωt}: Q(ω)x = (K + iωG − ω²M)x = 0. For K = L_K L_Kᵀ and M = L_M L_Mᵀ (both
//! positive definite: a non-positive K is an unstable spin, [`CableModesError::Unstable`]),
//! u = L_Kᵀξ and v = L_Mᵀξ̇ obey (u̇, v̇) = S(u, v) with
//!
//!   S = [[0, L_KᵀL_M⁻ᵀ], [−L_M⁻¹L_K, −L_M⁻¹ G L_M⁻ᵀ]],
//!
//! real skew-symmetric, so iS is Hermitian with eigenvalues −ω (S w = iωw): its dense
//! Hermitian eigen-solve gives every ω to an absolute ε‖S‖ ≈ ε ω_max (the axial modes make
//! ω_max large). The requested modes are then refined on Q itself: the Rayleigh functional
//! ω(x), the positive root of x*Kx + ω x*(iG)x − ω² x*Mx = 0 (iG is Hermitian, so the root is
//! real; the roots have opposite signs), alternated with the inverse iteration
//! x ← Q(ω)⁻¹Q'(ω)x, Q' = iG − 2ωM — cubically convergent for a Hermitian Q. The residual
//! ‖Q(ω)x‖/(‖Kx‖ + ω‖Gx‖ + ω²‖Mx‖) of every mode is reported ([`CableMode::residual`]).
//!
//! Each mode is labelled by where its kinetic energy is ([`CableMode::transverse_fraction`]):
//! the transverse coordinates (the y components of the nodes, in the rotating frame where the
//! stretched link lies along x, and the hub angle) against the axial ones (x components, λ).
//! Coriolis mixes the two only at O(Ω/ω_axial).
//!
//! # Cost
//! Dense: O((4N)³) for the equilibrium's factorizations and the 2(4N + 1) Hermitian
//! eigen-solve, O((4N)³) per refinement step of each requested mode; hence the limit
//! [`MAX_CABLE_MODAL_ELEMENTS`].
//!
//! # Checks (unit tests here; `tests/modes_cable.rs`)
//! * Ω = 0: the bending frequencies equal [`super::fe_modes`]' (the `linear` model on the same
//!   mesh) to 3e-11, joint locked and free (measured 1.0e-11: EA times the rounding-level
//!   strain, ~1e-16, of the interpolated straight link is a geometric stiffness of 3e-12 of
//!   the bending stiffness — the cable's own floating-point truth, not a solver error); the axial ones converge to the bar with a tip mass,
//!   (kl) tan(kl) = ρAl/m_tip, at the rate of the cubic interpolation.
//! * Spinning: the K and G assembled from the tangent equal the central differences of the
//!   co-rotating accelerations ζ̈ = p̈(ζ, ζ̇ + ΩĴζ + Ωe_{q1}) − 2ΩĴζ̇ − Ω²Ĵ²ζ (an independent
//!   evaluation through [`CableEquations::accelerations`] only).
//! * As EA → ∞ the bending frequencies tend to the inextensible rotating FE model
//!   ([`super::FeProblem::Spinning`], `stiffened`'s linearization) with a difference ∝ 1/EA,
//!   and at 20 elements to the exact rotating beam ([`super::rotating_frequencies`]).

use crate::dynamics::cable::{CableEquations, CableError};
use crate::dynamics::equations::Hub;
use nalgebra::{Complex, DMatrix, DVector};
use std::f64::consts::TAU;
use thiserror::Error;

type C64 = Complex<f64>;

/// Largest element count of [`cable_modes`]: the Hermitian eigen-solve is dense in
/// 2(4N + 1) unknowns (measured, release build, five bending and five axial modes refined,
/// free hub: 0.012 s at N = 10, 0.14 s at 25, 1.2 s at 50, 10 s at 100).
pub const MAX_CABLE_MODAL_ELEMENTS: usize = 100;

/// Newton iterations allowed for the relative equilibrium (three suffice: the stretch is
/// tiny against the length).
const EQUILIBRIUM_ITERATIONS: usize = 50;

/// Refinement steps per mode (cubic convergence: two or three are used).
const REFINEMENT_STEPS: usize = 8;

/// How the hub moves in the modal problem.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CableHub {
    /// The hub turns at exactly Ω (prescribed): the root is clamped in the rotating frame.
    Driven,
    /// The hub spins freely at Ω: its inertia takes part, the rigid rotation is left out.
    Free,
}

/// Where a mode's kinetic energy is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModeKind {
    /// Mostly transverse (bending, with the hub): the modes of the other models.
    Bending,
    /// Mostly along the link (stretching).
    Axial,
}

impl ModeKind {
    /// `bending` or `axial`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Bending => "bending",
            Self::Axial => "axial",
        }
    }
}

/// One mode of the spinning cable.
#[derive(Debug, Clone, PartialEq)]
pub struct CableMode {
    /// Natural frequency in the rotating frame, Hz.
    pub frequency_hz: f64,
    /// Bending or axial (by [`Self::transverse_fraction`] ≥ ½).
    pub kind: ModeKind,
    /// Share of the kinetic energy in the transverse coordinates (−, 0…1).
    pub transverse_fraction: f64,
    /// ‖Q(ω)x‖/(‖Kx‖ + ω‖Gx‖ + ω²‖Mx‖) after refinement (−).
    pub residual: f64,
    /// The shape x in the rotating frame, in the cable's p coordinates (λ, q1, r_1, r'_1, …;
    /// complex: Coriolis puts the axial part in quadrature), largest transverse entry 1.
    pub shape: Vec<C64>,
}

/// The steadily spinning, stretched link.
#[derive(Debug, Clone, PartialEq)]
pub struct RelativeEquilibrium {
    /// Spin rate Ω, rad/s.
    pub spin_rate: f64,
    /// p̄ in the rotating frame (hub angle 0), the cable's coordinates.
    pub state: Vec<f64>,
    /// Axial strain at the root, λ − 1 (−).
    pub root_strain: f64,
    /// Elongation of the link, x_tip − l, m.
    pub tip_stretch: f64,
    /// Hub torque the steady spin needs (zero up to rounding: a check), N m.
    pub hub_torque: f64,
    /// Newton iterations used.
    pub iterations: usize,
}

/// The modes of the cable about its relative equilibrium.
#[derive(Debug, Clone, PartialEq)]
pub struct CableModes {
    /// Driven or free hub.
    pub hub: CableHub,
    /// The state the modes are taken about.
    pub equilibrium: RelativeEquilibrium,
    /// The requested bending modes, then the axial ones, each group ascending.
    pub modes: Vec<CableMode>,
    /// ‖K − Kᵀ‖/‖K‖ and ‖G + Gᵀ‖/‖G‖ (max norms) of the assembled matrices (−): rounding.
    pub asymmetry: (f64, f64),
    /// Free hub: ‖K ξ_r‖/(‖K‖‖ξ_r‖) for the rigid rotation ξ_r (−); 0 for a driven hub.
    pub rigid_residual: f64,
}

impl CableModes {
    /// Frequencies of the modes of one kind, Hz, ascending.
    pub fn frequencies_hz(&self, kind: ModeKind) -> Vec<f64> {
        self.modes
            .iter()
            .filter(|m| m.kind == kind)
            .map(|m| m.frequency_hz)
            .collect()
    }
}

/// Errors of [`cable_modes`].
#[derive(Debug, Clone, Error)]
pub enum CableModesError {
    /// Building the cable failed.
    #[error(transparent)]
    Cable(#[from] CableError),
    /// A non-finite spin rate.
    #[error("the spin rate must be finite, got {spin_rate} rad/s")]
    InvalidSpinRate {
        /// The rejected Ω, rad/s.
        spin_rate: f64,
    },
    /// No mode requested.
    #[error("at least one mode must be requested")]
    ZeroCount,
    /// More elements than the dense solve is allowed.
    #[error(
        "{elements} elements exceed the limit of {limit} for the geometrically exact link's \
         dense modal analysis (O(N³) time)"
    )]
    TooManyElements {
        /// Requested element count.
        elements: usize,
        /// [`MAX_CABLE_MODAL_ELEMENTS`].
        limit: usize,
    },
    /// More bending modes requested than the mesh has.
    #[error("{requested} bending modes requested but the {elements}-element cable has {available}")]
    TooManyModes {
        /// Requested count.
        requested: usize,
        /// Element count.
        elements: usize,
        /// Bending modes of the mesh.
        available: usize,
    },
    /// Newton's method found no relative equilibrium.
    #[error(
        "no steady spin found at {spin_rate} rad/s: the Newton correction is still {correction:e} m \
         after {iterations} iterations"
    )]
    NoEquilibrium {
        /// Ω, rad/s.
        spin_rate: f64,
        /// Iterations made.
        iterations: usize,
        /// Last correction, m (max norm).
        correction: f64,
    },
    /// The effective stiffness is not positive definite: the steady spin is not a minimum of
    /// the amended potential.
    #[error(
        "the steady spin at {spin_rate} rad/s is not stable: the effective stiffness \
         K_p + Ω C_v Ĵ + Ω² M Ĵ² is not positive definite"
    )]
    Unstable {
        /// Ω, rad/s.
        spin_rate: f64,
    },
    /// The Hermitian eigen-solver hit its iteration limit.
    #[error("the Hermitian eigen-solver did not converge")]
    NoConvergence,
}

/// The quarter turn Ĵ (module docs): J on every node vector, zero on λ and q1.
fn quarter_turn(n: usize) -> DMatrix<f64> {
    let mut j = DMatrix::zeros(n, n);
    for i in (2..n).step_by(2) {
        j[(i + 1, i)] = 1.0;
        j[(i, i + 1)] = -1.0;
    }
    j
}

/// ΩĴp + Ωe_{q1} and Ω²Ĵ²p: the steady motion's rates at p.
fn steady_rates(p: &[f64], spin_rate: f64) -> (Vec<f64>, Vec<f64>) {
    let n = p.len();
    let (mut v, mut a) = (vec![0.0; n], vec![0.0; n]);
    v[1] = spin_rate;
    for i in (2..n).step_by(2) {
        v[i] = -spin_rate * p[i + 1];
        v[i + 1] = spin_rate * p[i];
        a[i] = -spin_rate * spin_rate * p[i];
        a[i + 1] = -spin_rate * spin_rate * p[i + 1];
    }
    (v, a)
}

/// The co-rotating matrices M, G, K at p̄ (module docs), before any reduction.
pub(crate) fn corotating_matrices(
    eq: &CableEquations,
    p: &[f64],
    spin_rate: f64,
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let (v, a) = steady_rates(p, spin_rate);
    let t = eq.tangent(p, &v, &a);
    let (m, kp, cv) = (t.mass(), t.stiffness(), t.damping());
    let j = quarter_turn(p.len());
    let mj = &m * &j;
    let g = &mj * (2.0 * spin_rate) + &cv;
    let k = kp + (&cv * &j) * spin_rate + (&mj * &j) * (spin_rate * spin_rate);
    (m, g, k)
}

/// Without row and column 1 (the hub angle).
fn without_hub(a: &DMatrix<f64>) -> DMatrix<f64> {
    a.clone().remove_row(1).remove_column(1)
}

fn max_abs(a: &DMatrix<f64>) -> f64 {
    a.iter().fold(0.0f64, |s, x| s.max(x.abs()))
}

/// The relative equilibrium at Ω (module docs): Newton from the straight link.
pub fn relative_equilibrium(
    eq: &mut CableEquations,
    spin_rate: f64,
) -> Result<RelativeEquilibrium, CableModesError> {
    if !spin_rate.is_finite() {
        return Err(CableModesError::InvalidSpinRate { spin_rate });
    }
    let n = eq.dofs();
    let mut p = eq.straight(0.0);
    let mut acc = vec![0.0; n];
    let tol = 1e-14 * eq.length();
    let mut correction = f64::INFINITY;
    for iteration in 1..=EQUILIBRIUM_ITERATIONS {
        let (v, a0) = steady_rates(&p, spin_rate);
        eq.accelerations(&p, &v, Hub::Acceleration(0.0), &mut acc);
        let (m, _, k) = corotating_matrices(eq, &p, spin_rate);
        let gap = DVector::from_iterator(n, a0.iter().zip(&acc).map(|(x, y)| x - y));
        let residual = (&m * gap).remove_row(1);
        let lu = without_hub(&k).lu();
        let Some(step) = lu.solve(&(-residual)) else {
            return Err(CableModesError::Unstable { spin_rate });
        };
        for (i, d) in step.iter().enumerate() {
            p[if i == 0 { 0 } else { i + 1 }] += d;
        }
        correction = step.amax();
        if correction <= tol {
            let (v, _) = steady_rates(&p, spin_rate);
            let torque = eq
                .accelerations(&p, &v, Hub::Acceleration(0.0), &mut acc)
                .torque;
            let tip = p[n - 4];
            return Ok(RelativeEquilibrium {
                spin_rate,
                root_strain: p[0] - 1.0,
                tip_stretch: tip - eq.length(),
                hub_torque: torque,
                state: p,
                iterations: iteration,
            });
        }
    }
    Err(CableModesError::NoEquilibrium {
        spin_rate,
        iterations: EQUILIBRIUM_ITERATIONS,
        correction,
    })
}

/// The reduced problem M', G', K' and the map from its coordinates to the full shape.
struct Reduced {
    m: DMatrix<f64>,
    g: DMatrix<f64>,
    k: DMatrix<f64>,
    /// Free hub: what rebuilds φ and the nodes' turn.
    free: Option<FreeHub>,
}

/// The free hub's Routh reduction (module docs): Ĵp̄, m, g and m_qq.
struct FreeHub {
    turn: Vec<f64>,
    m: DVector<f64>,
    g: DVector<f64>,
    mqq: f64,
}

impl Reduced {
    fn new(
        m: &DMatrix<f64>,
        g: &DMatrix<f64>,
        k: &DMatrix<f64>,
        p: &[f64],
        hub: CableHub,
    ) -> (Self, f64) {
        match hub {
            CableHub::Driven => (
                Self {
                    m: without_hub(m),
                    g: without_hub(g),
                    k: without_hub(k),
                    free: None,
                },
                0.0,
            ),
            CableHub::Free => {
                let n = p.len();
                let jp: Vec<f64> = (quarter_turn(n) * DVector::from_column_slice(p))
                    .iter()
                    .copied()
                    .collect();
                let mut th = DMatrix::identity(n, n);
                for (i, x) in jp.iter().enumerate() {
                    th[(i, 1)] += x;
                }
                let rigid = th.column(1).into_owned();
                let rigid_residual = (k * &rigid).amax() / (max_abs(k) * rigid.amax());
                let mh = th.transpose() * m * &th;
                let gh = th.transpose() * g * &th;
                let kh = th.transpose() * k * &th;
                let mcol = mh.column(1).into_owned().remove_row(1);
                let gcol = gh.column(1).into_owned().remove_row(1);
                let mqq = mh[(1, 1)];
                let mr = without_hub(&mh) - &mcol * mcol.transpose() / mqq;
                let gr =
                    without_hub(&gh) + (&mcol * gcol.transpose() - &gcol * mcol.transpose()) / mqq;
                let kr = without_hub(&kh) + &gcol * gcol.transpose() / mqq;
                (
                    Self {
                        m: mr,
                        g: gr,
                        k: kr,
                        free: Some(FreeHub {
                            turn: jp,
                            m: mcol,
                            g: gcol,
                            mqq,
                        }),
                    },
                    rigid_residual,
                )
            }
        }
    }

    /// The full p-space shape of a reduced eigenvector at ω (rad/s).
    fn full_shape(&self, x: &DVector<C64>, omega: f64) -> Vec<C64> {
        let mut out: Vec<C64> = Vec::with_capacity(x.len() + 1);
        out.push(x[0]);
        out.push(C64::new(0.0, 0.0));
        out.extend(x.iter().skip(1).copied());
        if let Some(FreeHub {
            turn: jp,
            m,
            g,
            mqq,
        }) = &self.free
        {
            // iω φ = −(iω mᵀx − gᵀx)/m_qq
            let mx: C64 = m.iter().zip(x.iter()).map(|(a, b)| b * *a).sum();
            let gx: C64 = g.iter().zip(x.iter()).map(|(a, b)| b * *a).sum();
            let iw = C64::new(0.0, omega);
            let phi = -(iw * mx - gx) / (iw * *mqq);
            out[1] = phi;
            for (o, j) in out.iter_mut().zip(jp) {
                *o += phi * *j;
            }
        }
        out
    }
}

/// Q(ω) = K + iωG − ω²M.
fn qep(r: &Reduced, omega: f64) -> DMatrix<C64> {
    DMatrix::from_fn(r.m.nrows(), r.m.ncols(), |i, j| {
        C64::new(
            r.k[(i, j)] - omega * omega * r.m[(i, j)],
            omega * r.g[(i, j)],
        )
    })
}

/// The positive root of the Rayleigh functional x*Kx + ω x*(iG)x − ω² x*Mx = 0.
fn rayleigh_functional(r: &Reduced, x: &DVector<C64>) -> f64 {
    let form = |a: &DMatrix<f64>| -> C64 {
        let ax = a.map(|v| C64::new(v, 0.0)) * x;
        x.dotc(&ax)
    };
    let a = form(&r.k).re;
    let b = (C64::new(0.0, 1.0) * form(&r.g)).re;
    let c = form(&r.m).re;
    (b + (b * b + 4.0 * a * c).sqrt()) / (2.0 * c)
}

/// Rayleigh-functional iteration on Q from (ω, x): the refined ω, x and the residual.
fn refine(r: &Reduced, mut omega: f64, mut x: DVector<C64>) -> (f64, DVector<C64>, f64) {
    let mc = r.m.map(|v| C64::new(v, 0.0));
    let gc = r.g.map(|v| C64::new(v, 0.0));
    for _ in 0..REFINEMENT_STEPS {
        let dq = &gc * C64::new(0.0, 1.0) - &mc * C64::new(2.0 * omega, 0.0);
        let Some(y) = qep(r, omega).lu().solve(&(dq * &x)) else {
            break;
        };
        let norm = y.norm();
        if !(norm.is_finite() && norm > 0.0) {
            break;
        }
        x = y / C64::new(norm, 0.0);
        let next = rayleigh_functional(r, &x);
        let done = (next - omega).abs() <= 4.0 * f64::EPSILON * omega;
        omega = next;
        if done {
            break;
        }
    }
    let real = |a: &DMatrix<f64>| a.map(|v| C64::new(v, 0.0));
    let scale =
        (real(&r.k) * &x).norm() + omega * (&gc * &x).norm() + omega * omega * (&mc * &x).norm();
    let residual = (qep(r, omega) * &x).norm() / scale;
    (omega, x, residual)
}

/// The `count` lowest bending modes and the `count` lowest axial modes (fewer if the mesh has
/// fewer) of the cable `eq` spinning at `spin_rate` rad/s (0: at rest) with the hub `hub`,
/// about its relative equilibrium (module docs). The cable's damping is not used.
///
/// # Errors
/// [`CableModesError`]: a non-finite spin rate, `count = 0`, more than
/// [`MAX_CABLE_MODAL_ELEMENTS`] elements, more bending modes than the mesh has, no
/// equilibrium, an unstable spin, or no convergence of the eigen-solver.
pub fn cable_modes(
    eq: &mut CableEquations,
    spin_rate: f64,
    hub: CableHub,
    count: usize,
) -> Result<CableModes, CableModesError> {
    if count == 0 {
        return Err(CableModesError::ZeroCount);
    }
    let elements = eq.elements();
    if elements > MAX_CABLE_MODAL_ELEMENTS {
        return Err(CableModesError::TooManyElements {
            elements,
            limit: MAX_CABLE_MODAL_ELEMENTS,
        });
    }
    let equilibrium = relative_equilibrium(eq, spin_rate)?;
    let p = &equilibrium.state;
    let (m, g, k) = corotating_matrices(eq, p, spin_rate);
    let asymmetry = (
        max_abs(&(&k - k.transpose())) / max_abs(&k),
        if spin_rate == 0.0 {
            0.0
        } else {
            max_abs(&(&g + g.transpose())) / max_abs(&g)
        },
    );
    let m = (&m + m.transpose()) * 0.5;
    let g = (&g - g.transpose()) * 0.5;
    let k = (&k + k.transpose()) * 0.5;
    let (reduced, rigid_residual) = Reduced::new(&m, &g, &k, p, hub);
    let unstable = CableModesError::Unstable { spin_rate };
    let lk = reduced.k.clone().cholesky().ok_or(unstable.clone())?;
    let lm = reduced.m.clone().cholesky().ok_or(unstable)?;
    let (lk, lm) = (lk.l(), lm.l());
    let size = reduced.m.nrows();
    // S12 = L_Kᵀ L_M⁻ᵀ, S22 = −L_M⁻¹ G L_M⁻ᵀ
    let lm_inv = lm
        .solve_lower_triangular(&DMatrix::identity(size, size))
        .ok_or(CableModesError::NoConvergence)?;
    let s12 = lk.transpose() * lm_inv.transpose();
    let s22 = -(&lm_inv * &reduced.g * lm_inv.transpose());
    let i = C64::new(0.0, 1.0);
    let mut h = DMatrix::<C64>::zeros(2 * size, 2 * size);
    for r in 0..size {
        for c in 0..size {
            h[(r, size + c)] = i * s12[(r, c)];
            h[(size + c, r)] = -i * s12[(r, c)];
            h[(size + r, size + c)] = i * (0.5 * (s22[(r, c)] - s22[(c, r)]));
        }
    }
    let eigen = nalgebra::SymmetricEigen::try_new(h, f64::EPSILON, 0)
        .ok_or(CableModesError::NoConvergence)?;
    // ω = −μ > 0, ascending.
    let mut order: Vec<usize> = (0..2 * size)
        .filter(|&j| eigen.eigenvalues[j] < 0.0)
        .collect();
    order.sort_by(|&a, &b| eigen.eigenvalues[b].total_cmp(&eigen.eigenvalues[a]));
    let lkt = lk.transpose().map(|v| C64::new(v, 0.0));
    let pmass = m.map(|v| C64::new(v, 0.0));
    let classify = |shape: &[C64]| -> f64 {
        let masked = |transverse: bool| {
            DVector::from_iterator(
                shape.len(),
                shape.iter().enumerate().map(|(j, z)| {
                    let is_transverse = j == 1 || (j >= 2 && j % 2 == 1);
                    if is_transverse == transverse {
                        *z
                    } else {
                        C64::new(0.0, 0.0)
                    }
                }),
            )
        };
        let (t, a) = (masked(true), masked(false));
        let et = t.dotc(&(&pmass * &t)).re;
        let ea = a.dotc(&(&pmass * &a)).re;
        et / (et + ea)
    };
    let mut bending = Vec::new();
    let mut axial = Vec::new();
    for &j in &order {
        if bending.len() == count && axial.len() == count {
            break;
        }
        let omega = -eigen.eigenvalues[j];
        let u = eigen.eigenvectors.column(j).rows(0, size).into_owned();
        let x = lkt
            .solve_upper_triangular(&u)
            .ok_or(CableModesError::NoConvergence)?;
        let fraction = classify(&reduced.full_shape(&x, omega));
        let group = if fraction >= 0.5 {
            &mut bending
        } else {
            &mut axial
        };
        if group.len() < count {
            group.push((omega, x));
        }
    }
    if bending.len() < count {
        return Err(CableModesError::TooManyModes {
            requested: count,
            elements,
            available: bending.len(),
        });
    }
    let modes = bending
        .into_iter()
        .chain(axial)
        .map(|(omega, x)| {
            let (omega, x, residual) = refine(&reduced, omega, x);
            let mut shape = reduced.full_shape(&x, omega);
            let transverse_fraction = classify(&shape);
            let pivot = shape
                .iter()
                .enumerate()
                .filter(|(j, _)| *j == 1 || (*j >= 2 && j % 2 == 1))
                .max_by(|a, b| a.1.norm().total_cmp(&b.1.norm()))
                .map(|(_, z)| *z)
                .filter(|z| z.norm() > 0.0)
                .unwrap_or(C64::new(1.0, 0.0));
            shape.iter_mut().for_each(|z| *z /= pivot);
            CableMode {
                frequency_hz: omega / TAU,
                kind: if transverse_fraction >= 0.5 {
                    ModeKind::Bending
                } else {
                    ModeKind::Axial
                },
                transverse_fraction,
                residual,
                shape,
            }
        })
        .collect();
    Ok(CableModes {
        hub,
        equilibrium,
        modes,
        asymmetry,
        rigid_residual,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::cable::CableOptions;
    use crate::model::Arm;
    use crate::modes::{FeProblem, ModalBeam, fe_modes};

    fn cable(arm: &Arm, tip_mass: f64, elements: usize, ea: Option<f64>) -> CableEquations {
        let options = CableOptions {
            axial_rigidity: ea,
            damping: None,
        };
        CableEquations::new(arm, tip_mass, elements, options).unwrap()
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    /// At rest the cable's bending modes are the `linear` FE model's on the same mesh, joint
    /// locked and free (the transverse block of the cable at the straight configuration is
    /// the FE link's M and K; the axial block decouples).
    #[test]
    fn at_rest_bending_modes_are_the_fe_modes() {
        let arm = Arm::paper();
        let beam = ModalBeam::of_arm(&arm, 1.05);
        for (hub, problem) in [
            (CableHub::Driven, FeProblem::Locked),
            (CableHub::Free, FeProblem::Free),
        ] {
            let mut eq = cable(&arm, 1.05, 8, None);
            let c = cable_modes(&mut eq, 0.0, hub, 4).unwrap();
            let fe = fe_modes(&beam, problem, 8, 4).unwrap().frequencies_hz();
            let got = c.frequencies_hz(ModeKind::Bending);
            for (a, b) in got.iter().zip(&fe) {
                assert!(rel(*a, *b) < 3e-11, "{hub:?}: {got:?} vs {fe:?}");
            }
            assert!(c.equilibrium.root_strain.abs() < 1e-15);
            assert!(c.asymmetry.0 < 1e-13, "{:?}", c.asymmetry);
            for m in &c.modes {
                assert!(m.residual < 1e-11, "{}", m.residual);
                let pure = if m.kind == ModeKind::Bending {
                    m.transverse_fraction
                } else {
                    1.0 - m.transverse_fraction
                };
                assert!(pure > 1.0 - 1e-12, "{:?} {}", m.kind, m.transverse_fraction);
            }
            if hub == CableHub::Free {
                assert!(c.rigid_residual < 1e-14, "{}", c.rigid_residual);
            }
        }
    }

    /// The axial modes at rest against the bar with a tip mass, (kl) tan(kl) = ρAl/m, and
    /// their observed order of convergence in N.
    #[test]
    fn axial_modes_converge_to_the_bar_with_a_tip_mass() {
        let arm = Arm::paper();
        let tip = 1.05;
        let ea = crate::dynamics::cable::default_axial_rigidity(&arm);
        let ratio = arm.linear_density * arm.length / tip;
        // roots of z tan z = ratio in (jπ, jπ + π/2)
        let exact: Vec<f64> = (0..3)
            .map(|j| {
                let (mut a, mut b) = (
                    j as f64 * std::f64::consts::PI,
                    j as f64 * std::f64::consts::PI + std::f64::consts::FRAC_PI_2 - 1e-15,
                );
                for _ in 0..200 {
                    let c = 0.5 * (a + b);
                    if c * c.tan() < ratio { a = c } else { b = c }
                }
                let z = 0.5 * (a + b);
                z / arm.length * (ea / arm.linear_density).sqrt() / TAU
            })
            .collect();
        let errors = |n: usize| -> Vec<f64> {
            let mut eq = cable(&arm, tip, n, None);
            let f = cable_modes(&mut eq, 0.0, CableHub::Driven, 3)
                .unwrap()
                .frequencies_hz(ModeKind::Axial);
            f.iter().zip(&exact).map(|(a, b)| (a - b) / b).collect()
        };
        let (e6, e12) = (errors(6), errors(12));
        for i in 0..3 {
            assert!(e12[i] > 0.0 && e12[i] < 1e-6, "{e12:?}");
            let order = (e6[i] / e12[i]).log2();
            assert!(
                (order - 6.0).abs() < 0.5,
                "mode {i}: order {order} ({e6:?} {e12:?})"
            );
        }
    }

    /// The co-rotating K and G from the tangent against central differences of the rotating
    /// frame's accelerations, evaluated through `accelerations` only (module docs).
    #[test]
    fn corotating_matrices_match_central_differences() {
        let arm = Arm::paper();
        let spin = 40.0;
        let mut eq = cable(&arm, 1.05, 3, Some(2e5));
        let eqm = relative_equilibrium(&mut eq, spin).unwrap();
        assert!(eqm.root_strain > 0.0 && eqm.tip_stretch > 0.0);
        assert!(eqm.hub_torque.abs() < 1e-12, "{}", eqm.hub_torque);
        let p = eqm.state.clone();
        let n = p.len();
        let (m, g, k) = corotating_matrices(&eq, &p, spin);
        let j = quarter_turn(n);
        // ζ̈ = p̈(ζ, ζ̇ + ΩĴζ + Ωe_q1) − 2ΩĴζ̇ − Ω²Ĵ²ζ
        let mut f = |z: &[f64], zd: &[f64]| -> DVector<f64> {
            let zv = DVector::from_column_slice(z);
            let zdv = DVector::from_column_slice(zd);
            let mut v = (&zdv + &j * &zv * spin).iter().copied().collect::<Vec<_>>();
            v[1] += spin;
            let mut acc = vec![0.0; n];
            eq.accelerations(z, &v, Hub::Torque(0.0), &mut acc);
            DVector::from_vec(acc) - &j * zdv * (2.0 * spin) - &j * (&j * zv) * (spin * spin)
        };
        assert!(f(&p, &vec![0.0; n]).amax() < 1e-6, "not an equilibrium");
        let minv = m.clone().try_inverse().unwrap();
        let (dk, dg) = (-(&minv * &k), -(&minv * &g));
        for col in 0..n {
            let h = 1e-6;
            let mut zp = p.clone();
            let mut zm = p.clone();
            zp[col] += h;
            zm[col] -= h;
            let zero = vec![0.0; n];
            let fd = (f(&zp, &zero) - f(&zm, &zero)) / (2.0 * h);
            let mut vp = zero.clone();
            let mut vm = zero.clone();
            vp[col] = h;
            vm[col] = -h;
            let fdv = (f(&p, &vp) - f(&p, &vm)) / (2.0 * h);
            for row in 0..n {
                let sk = dk.column(col).amax().max(1.0);
                assert!(
                    (fd[row] - dk[(row, col)]).abs() < 1e-6 * sk,
                    "K ({row},{col}): {} vs {}",
                    fd[row],
                    dk[(row, col)]
                );
                let sg = dg.column(col).amax().max(1.0);
                assert!(
                    (fdv[row] - dg[(row, col)]).abs() < 1e-6 * sg,
                    "G ({row},{col}): {} vs {}",
                    fdv[row],
                    dg[(row, col)]
                );
            }
        }
    }

    /// As EA grows the spinning cable's bending frequencies tend to the inextensible rotating
    /// FE model on the same mesh, with a difference ∝ 1/EA.
    #[test]
    fn stiff_spinning_cable_tends_to_the_inextensible_model() {
        let arm = Arm::paper();
        let beam = ModalBeam::of_arm(&arm, 1.05);
        let spin = 30.0;
        let fe = fe_modes(&beam, FeProblem::Spinning { spin_rate: spin }, 6, 3)
            .unwrap()
            .frequencies_hz();
        let ea0 = crate::dynamics::cable::default_axial_rigidity(&arm);
        let diff = |scale: f64| -> Vec<f64> {
            let mut eq = cable(&arm, 1.05, 6, Some(ea0 * scale));
            let c = cable_modes(&mut eq, spin, CableHub::Driven, 3).unwrap();
            assert!(
                c.asymmetry.0 < 1e-12 && c.asymmetry.1 < 1e-12,
                "{:?}",
                c.asymmetry
            );
            c.frequencies_hz(ModeKind::Bending)
                .iter()
                .zip(&fe)
                .map(|(a, b)| (a - b) / b)
                .collect()
        };
        let (d1, d100) = (diff(10.0), diff(1000.0));
        for i in 0..3 {
            assert!(d1[i].abs() > 0.0 && d1[i].abs() < 1e-2, "{d1:?}");
            let r = d1[i] / d100[i];
            assert!((r - 100.0).abs() < 5.0, "mode {i}: {d1:?} / {d100:?} = {r}");
        }
    }

    #[test]
    fn refuses_bad_requests() {
        let arm = Arm::paper();
        let mut eq = cable(&arm, 0.55, 2, None);
        assert!(matches!(
            cable_modes(&mut eq, f64::NAN, CableHub::Driven, 1),
            Err(CableModesError::InvalidSpinRate { .. })
        ));
        assert!(matches!(
            cable_modes(&mut eq, 0.0, CableHub::Driven, 0),
            Err(CableModesError::ZeroCount)
        ));
        assert!(matches!(
            cable_modes(&mut eq, 0.0, CableHub::Driven, 5),
            Err(CableModesError::TooManyModes { available: 4, .. })
        ));
        let mut big = cable(&arm, 0.55, MAX_CABLE_MODAL_ELEMENTS + 1, None);
        assert!(matches!(
            cable_modes(&mut big, 0.0, CableHub::Driven, 1),
            Err(CableModesError::TooManyElements { .. })
        ));
    }
}

//! The discretized equations of motion (Lagrange's equations of the FE model) and
//! their O(N) evaluation.
//!
//! Coordinates: q = (q1, d) with d the nodal elastic coordinates of the clamped link
//! (layout of [`Mesh`]: index 0 holds q1, 1..2N hold w, w' of nodes 1..N), and
//! velocities v = (q̇1, ḋ). With M_w = M_b|elastic + m_tip e_tip e_tipᵀ (the elastic mass
//! including the tip), c = ρA∫xN + m_tip l e_tip, J0 = J_r + J_l + m_tip l², the kinetic
//! energy of each model is
//!
//! * `linear`:    T = ½ J0 q̇1² + q̇1 cᵀḋ + ½ ḋᵀM_w ḋ (the undeformed arm's mass matrix);
//! * `paper`:     T = linear + ½ q̇1² dᵀM_w d (Eq. 15: the ρA∫w² and m_e q6² hub terms);
//! * `stiffened`: T = paper − ½ q̇1² dᵀK_G d, with K_G = ∫P̂ N'N'ᵀ, P̂ = ρA(l² − x²)/2 + m_tip l.
//!
//! The last term is the foreshortening of the inextensible link: a point at arc length s
//! moves inward by u(s) = −½∫₀ˢw'², which adds ρA q̇1² s u(s) to |ṙ|² at second order;
//! integrating by parts, ½∫ρA q̇1² 2 s u ds + m_tip q̇1² l u(l) = −½ q̇1² ∫P̂ w'² dx. Writing
//! T = ½(J0 + dᵀA d) q̇1² + q̇1 cᵀḋ + ½ ḋᵀM_w ḋ with A = 0, M_w or M_w − K_G, and the
//! strain energy V = ½ dᵀK d, Lagrange's equations are
//!
//!   (J0 + dᵀA d) q̈1 + cᵀd̈ = τ − 2 q̇1 dᵀA ḋ                    (hub)
//!   c q̈1 + M_w d̈ = −K d − C ḋ + q̇1² A d                        (link)
//!
//! with τ the hub torque (friction, control) and C = α M_w + β K Rayleigh damping. Only
//! the hub entry of the mass matrix depends on the configuration.
//!
//! # O(N) solution
//! In absolute transverse coordinates U = v + q̇1 (r − e₀) (see [`Mesh`]) the constant part
//! of the mass matrix is banded: M₀ = M_b + J_r e₀e₀ᵀ + m_tip e_tip e_tipᵀ, and the full
//! one is M₀ + δ e₀e₀ᵀ, δ = dᵀA d (the congruence T⁻ᵀ(·)T⁻¹ maps e₀ to e₀). Generalized
//! forces transform as F = T⁻ᵀQ: F_e = Q_e, F₀ = Q₀ − rᵀQ_e. With M₀ factorized once and
//! z = M₀⁻¹e₀ stored, Sherman–Morrison gives the accelerations a = M⁻¹F in one banded
//! solve per right-hand side:  a = M₀⁻¹F − δ (M₀⁻¹F)₀/(1 + δ z₀) · z. Back in the paper's
//! coordinates q̈1 = a₀ and d̈ = a_e − r_e a₀. A prescribed hub acceleration (a stuck
//! joint, a driven hub) adds an unknown torque τ* e₀: τ* = (α − (M⁻¹F)₀)/(M⁻¹e₀)₀.
//!
//! Checked in tests against a dense solve of the equations in the paper's coordinates,
//! against finite differences of the Lagrangian, and by the conservation laws.

use crate::beam::{BandCholesky, BandedError, DiaMatrix, Mesh, SymBand};
use crate::model::{Arm, Polynomial, centrifugal_axial_force};
use serde::{Deserialize, Serialize};

/// Which kinetic energy the equations of motion use (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Model {
    /// Constant mass matrix of the undeformed arm (the default).
    #[default]
    Linear,
    /// The paper's Eq. (15) as printed.
    Paper,
    /// Eq. (15) plus the second-order foreshortening terms (geometric stiffening).
    Stiffened,
    /// The geometrically exact link ([`crate::dynamics::cable`]: an ANCF cable, no
    /// small-deflection truncation). [`ArmEquations`] built with it are its linearization
    /// at the straight configuration, i.e. the `Linear` equations (the cable's module docs
    /// prove the reduction); the finite motion integrates the cable itself.
    GeometricallyExact,
}

impl Model {
    /// The name used in scenario files (`simulation.model`).
    pub fn name(self) -> &'static str {
        match self {
            Model::Linear => "linear",
            Model::Paper => "paper",
            Model::Stiffened => "stiffened",
            Model::GeometricallyExact => "geometrically_exact",
        }
    }
}

/// Rayleigh damping C = α M_w + β K on the elastic coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Damping {
    /// Mass coefficient α, 1/s.
    pub mass_coefficient: f64,
    /// Stiffness coefficient β, s.
    pub stiffness_coefficient: f64,
}

/// Largest number of coordinates for which M₀⁻¹ is kept dense (measured crossover of a
/// dense product against the banded solve on this machine: n ≈ 60).
pub const DENSE_INVERSE_MAX_DOFS: usize = 49;

/// What the hub equation prescribes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Hub {
    /// A known hub torque τ, N m (the joint is free to turn).
    Torque(f64),
    /// A known hub acceleration q̈1, rad/s² (stuck joint: 0; driven hub): the torque follows.
    Acceleration(f64),
}

/// Accelerations and the hub torque at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HubResult {
    /// Hub torque acting, N m (given, or the one needed for the prescribed acceleration).
    pub torque: f64,
    /// Joint acceleration q̈1, rad/s².
    pub joint_acceleration: f64,
    /// Power dissipated by the Rayleigh damping, ḋᵀC ḋ, W.
    pub damping_power: f64,
}

/// The assembled FE equations of motion of the arm.
#[derive(Debug, Clone)]
pub struct ArmEquations {
    mesh: Mesh,
    model: Model,
    hub_inertia: f64,
    tip_mass: f64,
    linear_density: f64,
    flexural_rigidity: f64,
    link_mass: SymBand,
    stiffness: SymBand,
    geometric: Option<SymBand>,
    base: SymBand,
    factor: BandCholesky,
    /// The mass matrices by diagonals, for the products of the right-hand side (K d is
    /// taken in strain form, [`Mesh::bending_forces`]).
    link_mass_dia: DiaMatrix,
    geometric_dia: Option<DiaMatrix>,
    /// M₀⁻¹ (row-major) when the model is small enough for a dense product to beat
    /// the banded solve, whose two sweeps are latency-bound recurrences.
    dense_inverse: Option<Vec<f64>>,
    z: Vec<f64>,
    rigid: Vec<f64>,
    damping: Option<Damping>,
    work: Work,
}

#[derive(Debug, Clone)]
struct Work {
    d: Vec<f64>,
    dd: Vec<f64>,
    t1: Vec<f64>,
    t2: Vec<f64>,
    t3: Vec<f64>,
    t4: Vec<f64>,
    ad: Vec<f64>,
    f: Vec<f64>,
}

impl ArmEquations {
    /// Assembles the equations for `elements` elements, with `tip_mass` kg at the tip
    /// (the end effector, plus a captured object). [`Model::GeometricallyExact`] gives its
    /// linearization, the [`Model::Linear`] equations (and `model()` then says `Linear`).
    pub fn new(
        arm: &Arm,
        tip_mass: f64,
        elements: usize,
        model: Model,
        damping: Option<Damping>,
    ) -> Result<Self, BandedError> {
        let model = match model {
            Model::GeometricallyExact => Model::Linear,
            m => m,
        };
        let mesh = Mesh::new(arm.length, elements.max(1));
        let n = mesh.dofs();
        let link_mass = mesh.mass_matrix(arm.linear_density);
        let stiffness = mesh.stiffness_matrix(arm.flexural_rigidity());
        let geometric = (model == Model::Stiffened).then(|| {
            mesh.geometric_stiffness_matrix(&centrifugal_axial_force(
                arm.length,
                arm.linear_density,
                tip_mass,
            ))
        });
        let mut base = link_mass.clone();
        base.add(0, 0, arm.hub_inertia);
        base.add(mesh.tip(), mesh.tip(), tip_mass);
        let factor = base.cholesky()?;
        let mut z = vec![0.0; n];
        z[0] = 1.0;
        factor.solve_in_place(&mut z);
        let zero = vec![0.0; n];
        let dense_inverse = (n <= DENSE_INVERSE_MAX_DOFS).then(|| {
            let mut inv = vec![0.0; n * n];
            let mut col = vec![0.0; n];
            for j in 0..n {
                col.fill(0.0);
                col[j] = 1.0;
                factor.solve_in_place(&mut col);
                for i in 0..n {
                    inv[i * n + j] = col[i];
                }
            }
            inv
        });
        Ok(Self {
            link_mass_dia: DiaMatrix::from_sym(&link_mass),
            geometric_dia: geometric.as_ref().map(DiaMatrix::from_sym),
            dense_inverse,
            rigid: mesh.rigid_rotation(),
            mesh,
            model,
            hub_inertia: arm.hub_inertia,
            tip_mass,
            linear_density: arm.linear_density,
            flexural_rigidity: arm.flexural_rigidity(),
            link_mass,
            stiffness,
            geometric,
            base,
            factor,
            z,
            damping,
            work: Work {
                d: zero.clone(),
                dd: zero.clone(),
                t1: zero.clone(),
                t2: zero.clone(),
                t3: zero.clone(),
                t4: zero.clone(),
                ad: zero.clone(),
                f: zero,
            },
        })
    }

    /// The mesh.
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }

    /// Number of coordinates n = 2N + 1 (the state has 2n entries).
    pub fn dofs(&self) -> usize {
        self.mesh.dofs()
    }

    /// The model.
    pub fn model(&self) -> Model {
        self.model
    }

    /// Tip mass m_tip, kg.
    pub fn tip_mass(&self) -> f64 {
        self.tip_mass
    }

    /// Hub inertia J_r, kg m².
    pub fn hub_inertia(&self) -> f64 {
        self.hub_inertia
    }

    /// Flexural rigidity EI, N m².
    pub fn flexural_rigidity(&self) -> f64 {
        self.flexural_rigidity
    }

    /// Linear density ρA of the link, kg/m.
    pub fn linear_density(&self) -> f64 {
        self.linear_density
    }

    /// The Rayleigh damping of the link (None: undamped).
    pub fn damping(&self) -> Option<Damping> {
        self.damping
    }

    /// The rigid rotation r (w = x) in the layout of [`Mesh`].
    pub fn rigid_rotation(&self) -> &[f64] {
        &self.rigid
    }

    /// The constant banded mass matrix M₀ in absolute coordinates.
    pub fn base_mass(&self) -> &SymBand {
        &self.base
    }

    /// The banded stiffness matrix K (absolute coordinates; K annihilates the rigid rotation).
    pub fn stiffness(&self) -> &SymBand {
        &self.stiffness
    }

    /// The link's consistent mass M_b.
    pub fn link_mass(&self) -> &SymBand {
        &self.link_mass
    }

    /// The geometric stiffness per unit q̇1² (stiffened model only).
    pub fn geometric(&self) -> Option<&SymBand> {
        self.geometric.as_ref()
    }

    /// Accelerations for state (q, v) (relative coordinates, length n each) and the hub
    /// condition; writes q̈ = (q̈1, d̈) into `acc`.
    pub fn accelerations(&mut self, q: &[f64], v: &[f64], hub: Hub, acc: &mut [f64]) -> HubResult {
        let n = self.dofs();
        let tip = self.mesh.tip();
        let w = &mut self.work;
        w.d.copy_from_slice(q);
        w.d[0] = 0.0;
        w.dd.copy_from_slice(v);
        w.dd[0] = 0.0;
        let q1dot = v[0];
        let (alpha, beta) = self.damping.map_or((0.0, 0.0), |c| {
            (c.mass_coefficient, c.stiffness_coefficient)
        });
        let nonlinear = self.model != Model::Linear;

        // K d (and K ḋ) in strain form (Mesh::bending_forces: no N³ rounding floor), then
        // the band products M_b d (and M_b ḋ), each matrix read once.
        let ddot: &[f64] = if beta != 0.0 { &w.dd } else { &[] };
        let (_, strain_rate_energy) =
            self.mesh
                .bending_forces(self.flexural_rigidity, &w.d, ddot, &mut w.t1, &mut w.t2);
        match (nonlinear, alpha != 0.0) {
            (true, true) => self
                .link_mass_dia
                .mul_vec2(&w.d, &w.dd, &mut w.ad, &mut w.t3),
            (true, false) => self.link_mass_dia.mul_vec(&w.d, &mut w.ad),
            (false, true) => self.link_mass_dia.mul_vec(&w.dd, &mut w.t3),
            (false, false) => {}
        }
        // A d and δ = dᵀA d (zero for the linear model).
        let delta = if nonlinear {
            w.ad[tip] += self.tip_mass * w.d[tip];
            if let Some(kg) = &self.geometric_dia {
                kg.mul_vec(&w.d, &mut w.t4);
                for (a, g) in w.ad.iter_mut().zip(&w.t4) {
                    *a -= g;
                }
            }
            w.ad[0] = 0.0;
            w.d.iter().zip(&w.ad).map(|(a, b)| a * b).sum()
        } else {
            0.0
        };

        // Elastic generalized forces Q_e = −K d − C ḋ + q̇1² A d (entries 1..n), with
        // C ḋ = α M_w ḋ + β K ḋ. The damping power ḋᵀCḋ takes its β part as 2β·½ḋᵀKḋ in
        // strain form (a dot product ḋ·(K ḋ) would carry the N³ rounding of K ḋ).
        //
        // Hub generalized force Q₀ = τ − 2 q̇1 dᵀA ḋ, then F₀ = Q₀ − rᵀQ_e. K annihilates
        // the rigid rotation (K r = 0, r₀ = 1), so the stiffness part of rᵀQ_e is exactly
        // −Σ_{i≥1} r_i (K d)_i = (K d)₀, the root element's moment (and β (K ḋ)₀): taken so,
        // not as a sum over the link whose terms cancel (its rounding grew like N³). The
        // rest of rᵀQ_e (centrifugal and mass-proportional damping) is summed.
        let mut damping_power = 2.0 * beta * strain_rate_energy;
        let w2 = q1dot * q1dot;
        if alpha != 0.0 {
            w.t3[tip] += self.tip_mass * w.dd[tip];
        }
        let gyro = -2.0 * q1dot * w.ad.iter().zip(&w.dd).map(|(a, b)| a * b).sum::<f64>();
        let mut r_dot_qe = w.t1[0] + beta * w.t2[0];
        for i in 1..n {
            let mut rest = 0.0;
            if alpha != 0.0 {
                let a = alpha * w.t3[i];
                damping_power += a * w.dd[i];
                rest -= a;
            }
            if nonlinear {
                rest += w2 * w.ad[i];
            }
            let stiff = if beta != 0.0 {
                w.t1[i] + beta * w.t2[i]
            } else {
                w.t1[i]
            };
            w.f[i] = rest - stiff;
            r_dot_qe += self.rigid[i] * rest;
        }
        // With a prescribed q̈1, any e₀ component of F is absorbed by the unknown torque:
        // leave it out of the solve (it can be huge when dᵀA ḋ is) and add it to τ after.
        let f0 = gyro - r_dot_qe;
        w.f[0] = match hub {
            Hub::Torque(t) => t + f0,
            Hub::Acceleration(_) => 0.0,
        };

        // a = M⁻¹F with M = M₀ + δ e₀e₀ᵀ: first M₀⁻¹F.
        match &self.dense_inverse {
            Some(inv) => {
                for (a, row) in acc.iter_mut().zip(inv.chunks_exact(n)) {
                    *a = row.iter().zip(&w.f).map(|(p, q)| p * q).sum();
                }
            }
            None => {
                acc.copy_from_slice(&w.f);
                self.factor.solve_in_place(acc);
            }
        }
        let z0 = self.z[0];
        let result = match hub {
            Hub::Torque(t) => {
                // Sherman–Morrison.
                let scale = delta * acc[0] / (1.0 + delta * z0);
                for i in 0..n {
                    acc[i] -= scale * self.z[i];
                }
                HubResult {
                    torque: t,
                    joint_acceleration: acc[0],
                    damping_power,
                }
            }
            Hub::Acceleration(alpha) => {
                // (M₀ + δe₀e₀ᵀ) a = F + τ e₀ with a₀ = α is M₀ a = F_e + s e₀ with
                // s = F₀ + τ − δα: solved with M₀ alone (no cancellation however large δ
                // grows), then τ = s − F₀ + δα.
                let s = (alpha - acc[0]) / z0;
                for i in 0..n {
                    acc[i] += s * self.z[i];
                }
                acc[0] = alpha;
                HubResult {
                    torque: s - f0 + delta * alpha,
                    joint_acceleration: alpha,
                    damping_power,
                }
            }
        };
        // Back to the paper's coordinates: d̈ = a_e − r_e q̈1.
        let a0 = acc[0];
        for i in 1..n {
            acc[i] -= self.rigid[i] * a0;
        }
        result
    }

    /// The definiteness of the mass matrix M = M₀ + δ e₀e₀ᵀ at configuration q: the ratio
    /// 1 + δ·(M₀⁻¹)₀₀ of the hub's effective inertia (the Schur complement of the elastic
    /// block) to that of the undeformed arm. 1 for the linear model; M stays positive
    /// definite while it is > 0 (`stiffened`: δ = dᵀ(M_w − K_G)d can be negative).
    pub fn hub_inertia_ratio(&mut self, q: &[f64]) -> f64 {
        if self.model == Model::Linear {
            return 1.0;
        }
        1.0 + self.hub_extra(q) * self.z[0]
    }

    /// The hub-configuration term δ = dᵀA d, kg m².
    pub fn hub_extra(&mut self, q: &[f64]) -> f64 {
        let w = &mut self.work;
        w.d.copy_from_slice(q);
        w.d[0] = 0.0;
        a_times(
            self.model,
            &self.link_mass,
            self.geometric.as_ref(),
            self.tip_mass,
            self.mesh.tip(),
            &w.d,
            &mut w.t1,
            &mut w.ad,
        )
    }

    /// Absolute velocities U = v + q̇1 (r − e₀).
    pub fn absolute_velocities(&self, v: &[f64]) -> Vec<f64> {
        self.mesh.relative_to_absolute(v)
    }

    /// Kinetic energy ½ vᵀM(q)v, J.
    pub fn kinetic_energy(&mut self, q: &[f64], v: &[f64]) -> f64 {
        let delta = self.hub_extra(q);
        let u = &mut self.work.t4;
        self.mesh.relative_to_absolute_into(v, u);
        0.5 * (self.base.bilinear(u, u) + delta * u[0] * u[0])
    }

    /// Strain energy ½ dᵀK d, J (d = q without its entry 0), in strain form
    /// ([`Mesh::bending_energy`]).
    pub fn strain_energy(&self, q: &[f64]) -> f64 {
        self.mesh.bending_energy(self.flexural_rigidity, q, 0.0)
    }

    /// Generalized momentum conjugate to q1, p1 = ∂T/∂q̇1, kg m²/s: the angular momentum
    /// of the arm about the joint in the chosen model (exact for `paper`).
    pub fn angular_momentum(&mut self, q: &[f64], v: &[f64]) -> f64 {
        let delta = self.hub_extra(q);
        let u = &mut self.work.t4;
        self.mesh.relative_to_absolute_into(v, u);
        self.base.bilinear(&self.rigid, u) + delta * u[0]
    }

    /// Impulsive hub reset: applies the joint torque impulse that brings q̇1 to `target`
    /// (the arm's other velocities respond through the mass matrix, as in an impulsive
    /// event). Returns the impulse, N m s.
    pub fn hub_velocity_reset(&mut self, q: &[f64], v: &mut [f64], target: f64) -> f64 {
        let delta = self.hub_extra(q);
        let z0 = self.z[0];
        let m_inv_e0_0 = z0 / (1.0 + delta * z0);
        let impulse = (target - v[0]) / m_inv_e0_0;
        // ΔU = impulse · z/(1 + δ z₀); back to relative coordinates.
        let s = impulse / (1.0 + delta * z0);
        let mut du: Vec<f64> = self.z.iter().map(|zi| s * zi).collect();
        du[0] = target - v[0];
        let dv = self.mesh.absolute_to_relative(&du);
        for i in 0..v.len() {
            v[i] += dv[i];
        }
        v[0] = target;
        impulse
    }

    /// The response M(q)⁻¹Q to the generalized force (or impulse) Q of a force F on the tip
    /// with components (f_axial, f_transverse) along the link's rotating axes (e∥, e⊥)
    /// (N, or N s for an impulse), in the paper's coordinates, written into `out`
    /// (length n); returns the change of the hub torque, N m (N m s).
    ///
    /// The tip's position is r = R(q1)(l, q6) (the kinematics of the impulsive solvers,
    /// `impulse::fe`), so Q = Jᵀ F with ∂r/∂q1 = ẑ × r and ∂r/∂q6 = e⊥: Q₀ = (r × F)_z,
    /// Q_tip = F·e⊥. In absolute coordinates (F_abs = T⁻ᵀQ, module docs) that is
    /// F_abs = −q6 f_axial e₀ + f_transverse e_tip, the tip rows G = [−q6 e₀ᵀ; e_tipᵀ] of
    /// `impulse::fe`. With `locked` the hub acceleration is held (a stuck or held joint:
    /// q̈1 = 0, the hub torque absorbs the e₀ part and the returned value is its change);
    /// otherwise the hub turns (returned 0) and U = M⁻¹F_abs by Sherman–Morrison as in
    /// [`accelerations`](Self::accelerations). Checked against a dense solve in the
    /// paper's coordinates (unit test below) and through the impacts' energy identity
    /// (`dynamics::walls`).
    pub fn tip_force_response(
        &mut self,
        q: &[f64],
        force: [f64; 2],
        locked: bool,
        out: &mut [f64],
    ) -> f64 {
        self.contact_force_response(q, force, 0.0, locked, out)
    }

    /// [`tip_force_response`](Self::tip_force_response) for a force F at the point
    /// r_c = r + s e∥ of the end effector, `offset` s (m) along the link from the tip (the
    /// end effector's face, [`crate::dynamics::recontact`]): r_c depends on q1 and q6 only,
    /// ∂r_c/∂q1 = ẑ × r_c, ∂r_c/∂q6 = e⊥, so Q₀ = (r_c × F)_z = (r × F)_z + s f_transverse
    /// and Q_tip = F·e⊥ — in absolute coordinates F_abs = (−q6 f_axial + s f_transverse)
    /// e₀ + f_transverse e_tip. Checked against a dense solve (unit test below).
    pub fn contact_force_response(
        &mut self,
        q: &[f64],
        force: [f64; 2],
        offset: f64,
        locked: bool,
        out: &mut [f64],
    ) -> f64 {
        let n = self.dofs();
        let tip = self.mesh.tip();
        let delta = self.hub_extra(q);
        let f0 = -q[tip] * force[0] + offset * force[1];
        out.fill(0.0);
        out[tip] = force[1];
        let z0 = self.z[0];
        let torque = if locked {
            // M₀ a = F_e + s e₀ with a₀ = 0 (the δ e₀e₀ᵀ term multiplies a₀ = 0).
            self.factor.solve_in_place(out);
            let s = -out[0] / z0;
            for i in 0..n {
                out[i] += s * self.z[i];
            }
            out[0] = 0.0;
            s - f0
        } else {
            out[0] = f0;
            self.factor.solve_in_place(out);
            let scale = delta * out[0] / (1.0 + delta * z0);
            for i in 0..n {
                out[i] -= scale * self.z[i];
            }
            0.0
        };
        let a0 = out[0];
        for i in 1..n {
            out[i] -= self.rigid[i] * a0;
        }
        torque
    }

    /// The FE velocities closest to a continuous velocity field in the kinetic-energy
    /// norm: the M-orthogonal projection, M U = b with b the momentum vector of the
    /// continuous field (∫ρA N U_c dx, the hub's (J_r + δ) q̇1, the tip's m_tip u). It keeps
    /// every momentum the FE space can represent — in particular the angular momentum
    /// about the joint, rᵀM U = rᵀb — and its kinetic energy never exceeds the field's.
    /// `field` is the link's absolute transverse velocity U_c(x) = x q̇1 + ẇ(x) (m/s),
    /// `tip_velocity` the tip's u = l q̇1 + q̇6 (m/s). Returns v in the paper's coordinates.
    pub fn project_velocities(
        &mut self,
        q: &[f64],
        joint_rate: f64,
        field: &Polynomial,
        tip_velocity: f64,
    ) -> Vec<f64> {
        let delta = self.hub_extra(q);
        let mut b = self.mesh.load_vector(&field.scale(self.linear_density));
        b[0] += (self.hub_inertia + delta) * joint_rate;
        b[self.mesh.tip()] += self.tip_mass * tip_velocity;
        self.factor.solve_in_place(&mut b);
        let z0 = self.z[0];
        let s = delta * b[0] / (1.0 + delta * z0);
        for (u, z) in b.iter_mut().zip(&self.z) {
            *u -= s * z;
        }
        self.mesh.absolute_to_relative(&b)
    }

    /// Tip deflection q6 from q, m.
    pub fn tip_deflection(&self, q: &[f64]) -> f64 {
        q[self.mesh.tip()]
    }
}

/// A d for the model (into `out`, elastic entries; entry 0 zero) and δ = dᵀA d, for `d`
/// with entry 0 zero; `t` is scratch.
#[allow(clippy::too_many_arguments)]
fn a_times(
    model: Model,
    link_mass: &SymBand,
    geometric: Option<&SymBand>,
    tip_mass: f64,
    tip: usize,
    d: &[f64],
    t: &mut [f64],
    out: &mut [f64],
) -> f64 {
    match model {
        Model::Linear | Model::GeometricallyExact => {
            out.fill(0.0);
            0.0
        }
        Model::Paper | Model::Stiffened => {
            link_mass.mul_vec(d, out);
            out[tip] += tip_mass * d[tip];
            if let Some(kg) = geometric {
                kg.mul_vec(d, t);
                for i in 1..out.len() {
                    out[i] -= t[i];
                }
            }
            out[0] = 0.0;
            d.iter().zip(out.iter()).map(|(a, b)| a * b).sum()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arm() -> Arm {
        Arm::paper()
    }

    /// Dense M(q) and generalized forces in the paper's coordinates, independent of the
    /// banded/absolute machinery: M = Tᵀ M_abs T with T the relative→absolute map.
    fn dense_reference(eq: &mut ArmEquations, q: &[f64], v: &[f64], tau: f64) -> Vec<f64> {
        let n = eq.dofs();
        let mesh = *eq.mesh();
        let cols: Vec<Vec<f64>> = (0..n)
            .map(|j| {
                let mut e = vec![0.0; n];
                e[j] = 1.0;
                mesh.relative_to_absolute(&e)
            })
            .collect();
        let delta = eq.hub_extra(q);
        let mut m = vec![vec![0.0; n]; n];
        for i in 0..n {
            for j in 0..n {
                m[i][j] = eq.base_mass().bilinear(&cols[i], &cols[j]);
            }
        }
        m[0][0] += delta;
        // Q by finite differences of the Lagrangian L = T − V (relative coordinates):
        // Q_i = ∂L/∂q_i − (d/dt ∂L/∂v_i − Σ_j M_ij a_j) = ∂L/∂q_i − Σ_k ∂²L/∂v_i∂q_k v_k.
        let lag = |eq: &mut ArmEquations, q: &[f64], v: &[f64]| {
            eq.kinetic_energy(q, v) - eq.strain_energy(q)
        };
        let hstep = 1e-6;
        let mut rhs = vec![0.0; n];
        for i in 0..n {
            let mut qp = q.to_vec();
            let mut qm = q.to_vec();
            qp[i] += hstep;
            qm[i] -= hstep;
            let dl_dq = (lag(eq, &qp, v) - lag(eq, &qm, v)) / (2.0 * hstep);
            // Σ_k ∂/∂q_k (∂L/∂v_i) v_k = directional derivative of p_i along v.
            let p = |eq: &mut ArmEquations, q: &[f64]| {
                let mut vp = v.to_vec();
                let mut vm = v.to_vec();
                vp[i] += hstep;
                vm[i] -= hstep;
                (lag(eq, q, &vp) - lag(eq, q, &vm)) / (2.0 * hstep)
            };
            let eps = 1e-6;
            let qa: Vec<f64> = q.iter().zip(v).map(|(a, b)| a + eps * b).collect();
            let qb: Vec<f64> = q.iter().zip(v).map(|(a, b)| a - eps * b).collect();
            let dp = (p(eq, &qa) - p(eq, &qb)) / (2.0 * eps);
            rhs[i] = dl_dq - dp + if i == 0 { tau } else { 0.0 };
        }
        // Dense Gaussian elimination.
        let mut a: Vec<Vec<f64>> = m
            .iter()
            .zip(&rhs)
            .map(|(r, b)| {
                let mut r = r.clone();
                r.push(*b);
                r
            })
            .collect();
        for k in 0..n {
            let p = (k..n)
                .max_by(|&x, &y| a[x][k].abs().total_cmp(&a[y][k].abs()))
                .unwrap();
            a.swap(k, p);
            for i in k + 1..n {
                let f = a[i][k] / a[k][k];
                for j in k..=n {
                    a[i][j] -= f * a[k][j];
                }
            }
        }
        let mut x = vec![0.0; n];
        for i in (0..n).rev() {
            let s: f64 = (i + 1..n).map(|j| a[i][j] * x[j]).sum();
            x[i] = (a[i][n] - s) / a[i][i];
        }
        x
    }

    fn state(n: usize) -> (Vec<f64>, Vec<f64>) {
        let q: Vec<f64> = (0..n)
            .map(|i| {
                if i == 0 {
                    0.3
                } else {
                    0.01 * ((i as f64) * 0.7).sin()
                }
            })
            .collect();
        let v: Vec<f64> = (0..n)
            .map(|i| {
                if i == 0 {
                    1.5
                } else {
                    0.2 * ((i as f64) * 1.3).cos()
                }
            })
            .collect();
        (q, v)
    }

    #[test]
    fn accelerations_match_a_dense_solve_of_lagranges_equations() {
        for model in [Model::Linear, Model::Paper, Model::Stiffened] {
            let mut eq = ArmEquations::new(&arm(), 1.05, 4, model, None).unwrap();
            let (q, v) = state(eq.dofs());
            let mut acc = vec![0.0; eq.dofs()];
            eq.accelerations(&q, &v, Hub::Torque(0.07), &mut acc);
            let reference = dense_reference(&mut eq, &q, &v, 0.07);
            let scale = reference.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            for i in 0..acc.len() {
                assert!(
                    (acc[i] - reference[i]).abs() < 2e-5 * scale,
                    "{model:?} {i}: {} vs {}",
                    acc[i],
                    reference[i]
                );
            }
        }
    }

    #[test]
    fn kinetic_energy_is_eq_15_plus_foreshortening_by_quadrature() {
        // Independent of the matrices: integrate the point velocities of Eq. (2) over the
        // Hermite interpolant with a fine midpoint rule.
        let a = arm();
        let (m_tip, l, rho) = (1.05, a.length, a.linear_density);
        for model in [Model::Linear, Model::Paper, Model::Stiffened] {
            let mut eq = ArmEquations::new(&a, m_tip, 5, model, None).unwrap();
            let (q, v) = state(eq.dofs());
            let mesh = *eq.mesh();
            let mut d = q.clone();
            d[0] = 0.0;
            let mut dv = v.clone();
            dv[0] = 0.0;
            let (q1dot, k) = (v[0], 20_000);
            let mut t = 0.5 * a.hub_inertia * q1dot * q1dot;
            for i in 0..k {
                let x = (i as f64 + 0.5) * l / k as f64;
                let (w, wp) = mesh.eval_field(&d, x);
                let (wd, _) = mesh.eval_field(&dv, x);
                let mut e = (x * q1dot + wd).powi(2);
                if model != Model::Linear {
                    e += (q1dot * w).powi(2);
                }
                if model == Model::Stiffened {
                    e -= q1dot * q1dot * (l * l - x * x) / 2.0 * wp * wp;
                }
                t += 0.5 * rho * e * l / k as f64;
            }
            let (q6, q6dot) = (q[mesh.tip()], v[mesh.tip()]);
            let mut tip = (l * q1dot + q6dot).powi(2);
            if model != Model::Linear {
                tip += (q1dot * q6).powi(2);
            }
            t += 0.5 * m_tip * tip;
            if model == Model::Stiffened {
                // m_tip l q̇1² u(l), u(l) = −½∫w'²
                let int_wp2: f64 = (0..k)
                    .map(|i| {
                        mesh.eval_field(&d, (i as f64 + 0.5) * l / k as f64)
                            .1
                            .powi(2)
                            * l
                            / k as f64
                    })
                    .sum();
                t -= 0.5 * q1dot * q1dot * m_tip * l * int_wp2;
            }
            let ours = eq.kinetic_energy(&q, &v);
            assert!((ours - t).abs() < 1e-8 * t, "{model:?}: {ours} vs {t}");
        }
    }

    #[test]
    fn prescribed_acceleration_returns_the_torque_that_produces_it() {
        let mut eq = ArmEquations::new(
            &arm(),
            1.05,
            6,
            Model::Stiffened,
            Some(Damping {
                mass_coefficient: 0.2,
                stiffness_coefficient: 1e-4,
            }),
        )
        .unwrap();
        let (q, v) = state(eq.dofs());
        let mut acc = vec![0.0; eq.dofs()];
        let r = eq.accelerations(&q, &v, Hub::Acceleration(0.4), &mut acc);
        assert!((acc[0] - 0.4).abs() < 1e-15);
        let mut acc2 = vec![0.0; eq.dofs()];
        let r2 = eq.accelerations(&q, &v, Hub::Torque(r.torque), &mut acc2);
        assert!((r2.joint_acceleration - 0.4).abs() < 1e-10);
        for i in 0..acc.len() {
            assert!((acc[i] - acc2[i]).abs() < 1e-9 * (1.0 + acc[i].abs()));
        }
    }

    #[test]
    fn hub_reset_is_an_impulse_that_conserves_elastic_momenta() {
        // A joint impulse changes only the hub's momentum: the generalized momenta
        // conjugate to the elastic coordinates, M_rel v restricted to d, are unchanged.
        let mut eq = ArmEquations::new(&arm(), 0.55, 5, Model::Paper, None).unwrap();
        let (q, v0) = state(eq.dofs());
        let mut v = v0.clone();
        let impulse = eq.hub_velocity_reset(&q, &mut v, 0.0);
        assert!(v[0].abs() < 1e-300);
        let h0 = eq.angular_momentum(&q, &v0);
        let h1 = eq.angular_momentum(&q, &v);
        assert!((h1 - h0 - impulse).abs() < 1e-12 * (1.0 + h0.abs()));
        // elastic momenta: finite differences of T in ḋ_i
        for i in 1..eq.dofs() {
            let p = |eq: &mut ArmEquations, v: &[f64]| {
                let mut a = v.to_vec();
                let mut b = v.to_vec();
                a[i] += 1e-6;
                b[i] -= 1e-6;
                (eq.kinetic_energy(&q, &a) - eq.kinetic_energy(&q, &b)) / 2e-6
            };
            assert!((p(&mut eq, &v) - p(&mut eq, &v0)).abs() < 1e-8);
        }
    }

    #[test]
    fn a_tip_force_changes_the_momenta_by_its_generalized_force() {
        // Independent of the banded machinery: the momenta p = ∂T/∂v (central differences
        // of the quadratic T, exact to rounding) change by Q = Jᵀ F, Q₀ = l f⊥ − q6 f∥
        // (r × F about the joint, r = (l, q6) in the rotating frame), Q_tip = f⊥; with
        // the hub locked q̇1 is unchanged and Q₀ plus the returned hub impulse acts.
        for model in [Model::Linear, Model::Paper, Model::Stiffened] {
            let mut eq = ArmEquations::new(&arm(), 0.55, 5, model, None).unwrap();
            let n = eq.dofs();
            let tip = eq.mesh().tip();
            let l = eq.mesh().length;
            let (q, v0) = state(n);
            let force = [0.7, -1.9];
            // (offset 0: the tip; 0.13 m: a point of the end effector's face, Q₀ gains s f⊥)
            for (locked, offset) in [(false, 0.0), (true, 0.0), (false, 0.13), (true, -0.08)] {
                let mut dv = vec![0.0; n];
                let hub = if offset == 0.0 {
                    eq.tip_force_response(&q, force, locked, &mut dv)
                } else {
                    eq.contact_force_response(&q, force, offset, locked, &mut dv)
                };
                let v1: Vec<f64> = v0.iter().zip(&dv).map(|(a, b)| a + b).collect();
                let momentum = |eq: &mut ArmEquations, v: &[f64], i: usize| {
                    let (mut a, mut b) = (v.to_vec(), v.to_vec());
                    a[i] += 1e-3;
                    b[i] -= 1e-3;
                    (eq.kinetic_energy(&q, &a) - eq.kinetic_energy(&q, &b)) / 2e-3
                };
                for i in 0..n {
                    let dp = momentum(&mut eq, &v1, i) - momentum(&mut eq, &v0, i);
                    let expected = match i {
                        0 => (l + offset) * force[1] - q[tip] * force[0] + hub,
                        i if i == tip => force[1],
                        _ => 0.0,
                    };
                    assert!(
                        (dp - expected).abs() < 1e-9,
                        "{model:?} locked {locked} offset {offset} {i}: {dp} vs {expected}"
                    );
                }
                if locked {
                    assert!(dv[0].abs() < 1e-300);
                    assert!(hub != 0.0);
                } else {
                    assert!(hub.abs() < 1e-300);
                }
            }
        }
    }
}

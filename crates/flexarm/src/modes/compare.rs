//! The modes study: the finite-element frequencies of the arm against the exact ones,
//! with relative errors and observed orders, for the joint locked, the joint free and
//! optionally the steadily spinning arm. It is the object of `flexarm modes --json` and
//! of the Python `flexarm.modes`, which both call [`study`] and [`ModesStudy::json`].
//!
//! The observed order of mode i is p = ln(e(N/2)/e(N))/ln(N/(N/2)) from a second FE solve
//! at N/2 elements ([`observed_order`]); none when N < 2, or when the error at N is at or
//! below [`ROUND_OFF`] (the exact frequencies' own rounding).
//!
//! ```
//! use flexarm::model::Arm;
//! use flexarm::modes::{FeProblem, ModalBeam, Root, compare::compare, natural_frequencies};
//! let beam = ModalBeam::of_arm(&Arm::paper(), 0.55);
//! let exact = natural_frequencies(&beam, Root::Locked, 3)?;
//! let c = compare(&beam, FeProblem::Locked, exact, 8, 3)?;
//! // The Hermite cubic converges as h⁴ in the frequencies.
//! assert!(c.errors[0] > 0.0 && c.orders[0].is_some_and(|p| (p - 4.0).abs() < 0.2));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use super::cable::{CableHub, CableModes, CableModesError, ModeKind, cable_modes};
use super::{
    FeModes, FeModesError, FeProblem, ModalBeam, ModesError, Root, fe_modes, natural_frequencies,
    rotating_frequencies,
};
use crate::dynamics::cable::{CableEquations, CableOptions, default_axial_rigidity};
use crate::impulse::convergence::observed_order;
use crate::impulse::{Contact, ImpulseProblem};
use crate::model::Arm;
use serde_json::{Value, json};

/// Largest dimensionless spin λ = Ω sqrt(ρA l⁴/EI) (−) of a spinning study: the exact
/// rotating-beam solver's cost grows as λ² (≈ 1 s at λ = 100, 25 s at λ = 1000 for five
/// modes), and beyond λ ≈ 100 the centrifugally stiffened modes are far from what a mesh
/// of the allowed sizes resolves.
pub const MAX_SPIN_PARAMETER: f64 = 100.0;

/// Relative frequency errors (−) at or below this are the exact frequencies' own
/// rounding: no observed order is computed from them.
pub const ROUND_OFF: f64 = 1e-13;

impl ModalBeam {
    /// The beam of `arm` carrying the point mass `tip_mass` (kg) at its tip (the end
    /// effector, or the end effector and a captured object).
    pub fn of_arm(arm: &Arm, tip_mass: f64) -> Self {
        Self {
            length: arm.length,
            linear_density: arm.linear_density,
            flexural_rigidity: arm.flexural_rigidity(),
            hub_inertia: arm.hub_inertia,
            tip_mass,
        }
    }
}

/// The tip mass (kg) the arm of `problem` carries after the event, and whether it
/// includes a captured object: the end effector alone unless the event is a capture
/// (or `without_object`, the arm before the event), else end effector and object.
/// `None` when the arm captures a fixed environment: its tip is then held after the
/// event, a boundary condition the modes study does not model.
pub fn tip_mass_after_event(problem: &ImpulseProblem, without_object: bool) -> Option<(f64, bool)> {
    let end_effector = problem.arm.tip_mass;
    if without_object || !matches!(problem.event.contact, Contact::Capture) {
        return Some((end_effector, false));
    }
    problem.object.mass().map(|m| (end_effector + m, true))
}

/// The dimensionless spin λ (−) of `spin_rate` (rad/s) when a spinning study refuses
/// it (λ is NaN or above [`MAX_SPIN_PARAMETER`]); `None` when it is allowed. The largest
/// allowed spin rate is `MAX_SPIN_PARAMETER * beam.frequency_scale()` rad/s.
pub fn excessive_spin(beam: &ModalBeam, spin_rate: f64) -> Option<f64> {
    let lambda = beam.spin_parameter(spin_rate);
    (lambda.is_nan() || lambda > MAX_SPIN_PARAMETER).then_some(lambda)
}

/// One eigenproblem: the exact and the FE frequencies, their errors and orders.
#[derive(Debug, Clone)]
pub struct Comparison {
    /// The exact frequencies, Hz.
    pub exact: Vec<f64>,
    /// The FE modes at N elements.
    pub fe: FeModes,
    /// The relative errors (f_FE − f_exact)/f_exact (−), one per mode.
    pub errors: Vec<f64>,
    /// The observed orders (−) from N/2 and N elements, one per mode (module docs).
    pub orders: Vec<Option<f64>>,
}

impl Comparison {
    /// The comparison as JSON: `continuous` and `finite_element` (Hz), `relative_error`
    /// and `order` (null where there is none).
    pub fn json(&self) -> Value {
        json!({
            "continuous": self.exact,
            "finite_element": self.fe.frequencies_hz(),
            "relative_error": self.errors,
            "order": self.orders,
        })
    }
}

/// The FE frequencies of `problem` at `n` and `n/2` elements against the `exact` ones
/// (Hz, `count` of them, lowest first).
pub fn compare(
    beam: &ModalBeam,
    problem: FeProblem,
    exact: Vec<f64>,
    n: usize,
    count: usize,
) -> Result<Comparison, FeModesError> {
    let fe = fe_modes(beam, problem, n, count)?;
    let f = fe.frequencies_hz();
    let errors: Vec<f64> = f.iter().zip(&exact).map(|(a, b)| (a - b) / b).collect();
    let half = n / 2;
    let coarse = if half >= 1 {
        Some(fe_modes(beam, problem, half, count.min(2 * half))?.frequencies_hz())
    } else {
        None
    };
    let orders = (0..count)
        .map(|i| {
            let coarse = coarse.as_ref()?.get(i)?;
            if errors[i].abs() <= ROUND_OFF {
                return None;
            }
            observed_order(half, (coarse - exact[i]) / exact[i], n, errors[i])
        })
        .collect();
    Ok(Comparison {
        exact,
        fe,
        errors,
        orders,
    })
}

/// The joint-locked, joint-free and (optionally) spinning comparisons of one beam.
#[derive(Debug, Clone)]
pub struct ModesStudy {
    /// The beam studied (its `tip_mass` is the mass carried, kg).
    pub beam: ModalBeam,
    /// Whether the tip mass includes a captured object.
    pub object_carried: bool,
    /// N, the elements of the FE model.
    pub elements: usize,
    /// The link clamped to the hub.
    pub joint_locked: Comparison,
    /// The hub inertia on the root slope, the joint free.
    pub joint_free: Comparison,
    /// The arm spinning steadily at the spin rate (rad/s), hub driven, in-plane modes in
    /// the rotating frame.
    pub spinning: Option<(f64, Comparison)>,
    /// The geometrically exact link's modes on the same mesh (when asked for).
    pub geometrically_exact: Option<CableStudy>,
}

/// The geometrically exact link (ANCF cable, [`super::cable`]) on the study's mesh: the
/// same three problems about its relative equilibrium, its bending frequencies against the
/// FE (`linear`/`stiffened`) ones and its axial frequencies.
#[derive(Debug, Clone)]
pub struct CableStudy {
    /// Axial rigidity EA of the cable, N.
    pub axial_rigidity: f64,
    /// At rest, hub held.
    pub joint_locked: CableModes,
    /// At rest, hub free.
    pub joint_free: CableModes,
    /// Spinning steadily, hub driven (the study's spin rate).
    pub spinning: Option<CableModes>,
}

impl CableStudy {
    /// One problem as JSON: `bending` and `axial` (Hz), `bending_vs_finite_element` (the
    /// relative difference to `fe`'s frequencies), `transverse_fraction` (bending modes,
    /// then axial), `root_strain` and `tip_stretch` (m) of the equilibrium.
    fn problem_json(modes: &CableModes, fe: &FeModes) -> Value {
        let bending = modes.frequencies_hz(ModeKind::Bending);
        let versus: Vec<f64> = bending
            .iter()
            .zip(fe.frequencies_hz())
            .map(|(a, b)| (a - b) / b)
            .collect();
        json!({
            "bending": bending,
            "axial": modes.frequencies_hz(ModeKind::Axial),
            "bending_vs_finite_element": versus,
            "transverse_fraction": modes.modes.iter().map(|m| m.transverse_fraction).collect::<Vec<_>>(),
            "root_strain": modes.equilibrium.root_strain,
            "tip_stretch": modes.equilibrium.tip_stretch,
        })
    }
}

/// The cause of a failed [`study`].
#[derive(Debug, thiserror::Error)]
pub enum StudyCause {
    /// An exact (continuous-beam) solve failed.
    #[error(transparent)]
    Exact(#[from] ModesError),
    /// A finite-element solve failed.
    #[error(transparent)]
    Fe(#[from] FeModesError),
    /// A solve of the geometrically exact link failed.
    #[error(transparent)]
    Cable(CableModesError),
}

/// A failed [`study`]: which solve (e.g. `joint-locked FE modes`) and why.
#[derive(Debug, thiserror::Error)]
#[error("{step}: {cause}")]
pub struct StudyError {
    /// The solve that failed: `exact Locked frequencies`, `joint-locked FE modes`,
    /// `exact Free frequencies`, `joint-free FE modes`, `exact rotating-beam
    /// frequencies`, `spinning FE modes` or `geometrically exact modes`.
    pub step: &'static str,
    /// Its error.
    pub cause: StudyCause,
}

impl From<CableModesError> for StudyCause {
    fn from(e: CableModesError) -> Self {
        Self::Cable(e)
    }
}

/// The modes study of `beam` with `n` elements and `count` modes per problem, and with
/// `spin_rate` (rad/s, checked beforehand with [`excessive_spin`]) the spinning arm.
/// `object_carried` is only recorded. With `geometrically_exact` (the arm, for the cable's
/// EA, [`default_axial_rigidity`]) also the geometrically exact link's modes on the same
/// mesh ([`CableStudy`]; at most [`super::cable::MAX_CABLE_MODAL_ELEMENTS`] elements).
pub fn study(
    beam: ModalBeam,
    object_carried: bool,
    n: usize,
    count: usize,
    spin_rate: Option<f64>,
    geometrically_exact: Option<&Arm>,
) -> Result<ModesStudy, StudyError> {
    let failed = |step: &'static str| move |e: StudyCause| StudyError { step, cause: e };
    let exact = |root: Root, step: &'static str| {
        natural_frequencies(&beam, root, count).map_err(|e| failed(step)(e.into()))
    };
    let compared = |problem: FeProblem, exact: Vec<f64>, step: &'static str| {
        compare(&beam, problem, exact, n, count).map_err(|e| failed(step)(e.into()))
    };
    let joint_locked = compared(
        FeProblem::Locked,
        exact(Root::Locked, "exact Locked frequencies")?,
        "joint-locked FE modes",
    )?;
    let joint_free = compared(
        FeProblem::Free,
        exact(Root::Free, "exact Free frequencies")?,
        "joint-free FE modes",
    )?;
    let spinning = spin_rate
        .map(|spin_rate| {
            let exact = rotating_frequencies(&beam, spin_rate, count)
                .map_err(|e| failed("exact rotating-beam frequencies")(e.into()))?;
            compared(
                FeProblem::Spinning { spin_rate },
                exact,
                "spinning FE modes",
            )
            .map(|c| (spin_rate, c))
        })
        .transpose()?;
    let geometrically_exact = geometrically_exact
        .map(|arm| {
            let axial_rigidity = default_axial_rigidity(arm);
            let options = CableOptions {
                axial_rigidity: Some(axial_rigidity),
                damping: None,
            };
            let step = "geometrically exact modes";
            let mut eq = CableEquations::new(arm, beam.tip_mass, n, options)
                .map_err(|e| failed(step)(StudyCause::Cable(e.into())))?;
            let mut solve = |spin: f64, hub: CableHub| {
                cable_modes(&mut eq, spin, hub, count).map_err(|e| failed(step)(e.into()))
            };
            Ok(CableStudy {
                axial_rigidity,
                joint_locked: solve(0.0, CableHub::Driven)?,
                joint_free: solve(0.0, CableHub::Free)?,
                spinning: spin_rate.map(|w| solve(w, CableHub::Driven)).transpose()?,
            })
        })
        .transpose()?;
    Ok(ModesStudy {
        beam,
        object_carried,
        elements: n,
        joint_locked,
        joint_free,
        spinning,
        geometrically_exact,
    })
}

impl ModesStudy {
    /// The study as the JSON object of `flexarm modes --json`, named `scenario`:
    /// `elements`, `order_elements` (N/2, null when N < 2), `tip_mass` (kg),
    /// `object_carried`, `joint_locked` and `joint_free` ([`Comparison::json`], the latter
    /// with its `rigid_mode` when one was left out), when spinning, `spinning` (with
    /// `spin_rate` in rad/s and `spin_parameter` λ) and, with the cable,
    /// `geometrically_exact` (`axial_rigidity` in N and the problems of
    /// [`CableStudy`], each against the FE frequencies of the same problem).
    pub fn json(&self, scenario: &str) -> Value {
        let n = self.elements;
        let mut v = json!({
            "scenario": scenario,
            "elements": n,
            "order_elements": (n >= 2).then_some(n / 2),
            "tip_mass": self.beam.tip_mass,
            "object_carried": self.object_carried,
            "joint_locked": self.joint_locked.json(),
            "joint_free": self.joint_free.json(),
        });
        if let Some(r) = self.joint_free.fe.rigid_mode() {
            v["joint_free"]["rigid_mode"] = json!({
                "eigenvalue": r.eigenvalue,
                "dense_eigenvalue": r.dense_eigenvalue,
                "ratio": r.ratio,
                "alignment": r.alignment,
            });
        }
        if let Some((spin_rate, s)) = &self.spinning {
            let mut o = s.json();
            o["spin_rate"] = json!(spin_rate);
            o["spin_parameter"] = json!(self.beam.spin_parameter(*spin_rate));
            v["spinning"] = o;
        }
        if let Some(c) = &self.geometrically_exact {
            let mut o = json!({
                "axial_rigidity": c.axial_rigidity,
                "joint_locked": CableStudy::problem_json(&c.joint_locked, &self.joint_locked.fe),
                "joint_free": CableStudy::problem_json(&c.joint_free, &self.joint_free.fe),
            });
            if let (Some(cs), Some((_, s))) = (&c.spinning, &self.spinning) {
                o["spinning"] = CableStudy::problem_json(cs, &s.fe);
            }
            v["geometrically_exact"] = o;
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Object, ObjectInertia};

    #[test]
    fn the_tip_carries_the_captured_object() {
        let mut p = ImpulseProblem::paper();
        assert_eq!(tip_mass_after_event(&p, false), Some((0.55 + 0.5, true)));
        assert_eq!(tip_mass_after_event(&p, true), Some((0.55, false)));
        p.object = Object {
            inertia: ObjectInertia::Fixed,
            ..p.object
        };
        assert_eq!(tip_mass_after_event(&p, false), None);
        assert_eq!(tip_mass_after_event(&p, true), Some((0.55, false)));
    }

    #[test]
    fn orders_need_two_meshes_and_a_resolved_error() {
        let beam = ModalBeam::of_arm(&Arm::paper(), 0.55);
        let exact = natural_frequencies(&beam, Root::Locked, 2).unwrap();
        let one = compare(&beam, FeProblem::Locked, exact.clone(), 1, 2).unwrap();
        assert_eq!(one.orders, vec![None, None]);
        let c = compare(&beam, FeProblem::Locked, exact.clone(), 16, 2).unwrap();
        assert_eq!(c.errors.len(), 2);
        for (i, p) in c.orders.iter().enumerate() {
            assert!(c.errors[i] > ROUND_OFF, "{:?}", c.errors);
            assert!(p.is_some_and(|p| (p - 4.0).abs() < 0.5), "{p:?}");
        }
        let v = c.json();
        assert_eq!(v["continuous"][0].as_f64(), Some(exact[0]));
        assert_eq!(v["order"].as_array().map(Vec::len), Some(2));
    }

    /// With the cable the study adds its three problems, each against the FE frequencies of
    /// the same problem: equal at rest (to the cable's rounding floor), a few 1e-5 apart
    /// spinning at 20 rad/s (the real EA's stretch and Coriolis).
    #[test]
    fn the_study_adds_the_geometrically_exact_link() {
        let arm = Arm::paper();
        let beam = ModalBeam::of_arm(&arm, 1.05);
        let s = study(beam, true, 6, 2, Some(20.0), Some(&arm)).unwrap();
        let v = s.json("paper");
        let c = &v["geometrically_exact"];
        assert_eq!(c["axial_rigidity"], default_axial_rigidity(&arm));
        for part in ["joint_locked", "joint_free"] {
            for d in c[part]["bending_vs_finite_element"].as_array().unwrap() {
                assert!(d.as_f64().unwrap().abs() < 3e-11, "{part}: {d}");
            }
            assert_eq!(c[part]["axial"].as_array().map(Vec::len), Some(2));
        }
        let spin = &c["spinning"];
        assert!(spin["root_strain"].as_f64().unwrap() > 0.0);
        for d in spin["bending_vs_finite_element"].as_array().unwrap() {
            let d = d.as_f64().unwrap().abs();
            assert!(d > 1e-9 && d < 1e-3, "{d}");
        }
        let e = study(beam, true, 200, 2, None, Some(&arm)).unwrap_err();
        assert_eq!(e.step, "geometrically exact modes");
    }

    #[test]
    fn the_study_names_its_parts_and_refuses_fast_spins() {
        let beam = ModalBeam::of_arm(&Arm::paper(), 1.05);
        let limit = MAX_SPIN_PARAMETER * beam.frequency_scale();
        assert_eq!(excessive_spin(&beam, 0.5 * limit), None);
        assert!(excessive_spin(&beam, 2.0 * limit).is_some_and(|l| l > MAX_SPIN_PARAMETER));
        let s = study(beam, true, 10, 3, Some(1.0), None).unwrap();
        let v = s.json("paper");
        assert_eq!(v["scenario"], "paper");
        assert_eq!(v["order_elements"], 5);
        assert_eq!(v["tip_mass"], 1.05);
        assert_eq!(v["object_carried"], true);
        assert_eq!(v["spinning"]["spin_rate"], 1.0);
        assert!(v["joint_free"]["rigid_mode"].is_object());
        assert!(v.get("geometrically_exact").is_none());
        let e = study(
            ModalBeam::of_arm(&Arm::paper(), -1.0),
            false,
            10,
            3,
            None,
            None,
        )
        .unwrap_err();
        assert_eq!(e.step, "exact Locked frequencies");
    }
}

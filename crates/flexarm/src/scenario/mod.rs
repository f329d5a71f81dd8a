//! Scenario files (TOML, SI units): the raw file is parsed into a TOML table, read
//! through a checked section reader, every key is validated once here (type, range,
//! unit), and the result is the validated [`Scenario`] the rest of the crate trusts.
//!
//! The built-in default is the paper's experiment, `scenarios/paper-capture.toml`
//! (embedded in the library). Keys and ranges:
//!
//! | key | unit | range | default |
//! |---|---|---|---|
//! | `arm.length` | m | > 0 | required |
//! | `arm.linear_density` | kg/m | > 0 | required |
//! | `arm.youngs_modulus` | Pa | > 0 | required |
//! | `arm.area_moment` | m⁴ | > 0 | required |
//! | `arm.area` | m² | > 0 | none (informational) |
//! | `arm.hub_inertia` | kg m² | > 0 | required |
//! | `arm.tip_mass` | kg | ≥ 0 | required |
//! | `object.mass` | kg | ≥ 0 | required unless `fixed` |
//! | `object.fixed` | – | bool: an immovable environment | false |
//! | `object.velocity` | m/s, inertial | finite [x0, y0] | required |
//! | `pre_impact.joint_angle` | rad | finite | 0 |
//! | `pre_impact.joint_rate` | rad/s | finite | 0 |
//! | `pre_impact.deflection` | m/mᵏ | coefficients c_k of w(x) = Σ c_k xᵏ, c_0 = c_1 = 0; at most 100 | [] |
//! | `pre_impact.deflection_rate` | m/s/mᵏ | same form, c_0 = c_1 = 0; at most 100 | [] |
//! | `event.type` | – | "capture", "collision", "impulse" | "capture" |
//! | `event.restitution` | – | [0, 1], collision only | 0 |
//! | `event.tangential` | – | "frictionless", "stick", collision only | "frictionless" |
//! | `event.impulses.joint` | N m s | finite | 0 |
//! | `event.impulses.tip` | N s | finite | 0 |
//! | `event.impulses.object` | N s, inertial | finite [x0, y0] | [0, 0] |
//! | `event.impulses.distributed` | N s/m/mᵏ | coefficients of I_w(x); at most 100 | [] |
//! | `event.detachment.impulse` | N s | ≥ 0, along the object's approach | none |
//! | `event.detachment.static_friction` | – | [0, 1) (impulsive Coulomb law, see [`Detachment`]) | none |
//! | `discretization.elements` | – | integer in [1, 10⁷] | 10 |
//! | `simulation.duration` | s | > 0 | 10 |
//! | `simulation.sample_rate` | 1/s | > 0 (≤ 10⁷ samples in all) | 500 |
//! | `simulation.integrator` | – | "auto", "exact", "dopri5", "dop853", "radau5"; "exact" needs `model = "linear"` and a free hub ([`FiniteMotion::exact_unsupported`]) | "auto": exact where the scenario allows it, else RADAU5 |
//! | `simulation.rtol`, `simulation.atol` | –, state units | [1e-15, 1], [1e-20, 1e6]; the integrators' error control (RADAU5 works with Hairer's rtol' = 0.1 rtol^(2/3)), ignored by exact | 1e-8, 1e-10 |
//! | `simulation.model` | – | "linear", "paper", "stiffened" | "linear" |
//! | `simulation.initial_state` | – | "continuous", "finite_element", "projected" | "projected" (the finite motion converges at order ≈ 4 in N; "continuous", the paper's choice, at order 1) |
//! | `simulation.max_step` | s | > 0 | the whole span |
//! | `simulation.modes` | – | integer ≥ 1; flexible modes kept by the exact propagator per joint mode (modal truncation; all of them when at least the mesh's count) | all up to 20 elements, the lowest 40 beyond |
//! | `friction.coulomb_torque` | N m | ≥ 0 | required in `[friction]` |
//! | `friction.static_torque` | N m | ≥ coulomb_torque | coulomb_torque |
//! | `friction.viscous` | N m s/rad | ≥ 0 | 0 |
//! | `friction.stick_band` | rad/s | > 0 | 1e-3 |
//! | `damping.mass_coefficient` | 1/s | ≥ 0 | 0 |
//! | `damping.stiffness_coefficient` | s | ≥ 0 | 0 |
//! | `hub.motion` | – | "free", "spin_up" | "free" |
//! | `hub.spin_rate` | rad/s | finite (spin_up) | required for spin_up |
//! | `hub.spin_up_time` | s | > 0 (spin_up) | required for spin_up |
//! | `control.torque` | N m | finite | 0 |
//! | `control.stiffness`, `control.damping` | N m/rad, N m s/rad | ≥ 0 | 0 |
//! | `control.set_angle` | rad | finite | 0 |
//!
//! A section that is absent switches its effect off (no friction, no damping, no motor).

pub mod overrides;
mod reader;

use crate::dynamics::{
    Control, Damping, FiniteMotion, HubMotion, InitialState, Integrator, Model, SimulationSettings,
};
use crate::friction::{DEFAULT_STICK_BAND, Friction};
use crate::impulse::{Contact, Detachment, Event, ImpressedImpulses, ImpulseProblem, Tangential};
use crate::model::{Arm, ArmState, Object, ObjectInertia, Polynomial};
use reader::{Range, Section};
use std::fmt;
use std::path::Path;

/// The paper's experiment, as shipped in `scenarios/paper-capture.toml`.
pub const PAPER_SCENARIO: &str = include_str!("../../../../scenarios/paper-capture.toml");

/// Largest element count accepted from a file.
pub const MAX_ELEMENTS: u64 = 10_000_000;

/// A scenario error: the file, the dotted key and what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct ScenarioError {
    /// The file (or "built-in paper scenario").
    pub source_name: String,
    /// Dotted key path (empty when the error concerns the whole file).
    pub key: String,
    /// What is wrong, with the allowed range and unit.
    pub message: String,
}

impl ScenarioError {
    pub(crate) fn new(source: &str, key: String, message: impl Into<String>) -> Self {
        Self {
            source_name: source.to_string(),
            key,
            message: message.into(),
        }
    }
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.key.is_empty() {
            write!(f, "{}: {}", self.source_name, self.message)
        } else {
            write!(f, "{}: {}: {}", self.source_name, self.key, self.message)
        }
    }
}

/// A validated scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Where it came from (file path or "built-in paper scenario").
    pub source_name: String,
    /// The impulsive problem.
    pub problem: ImpulseProblem,
    /// Number of finite elements N.
    pub elements: usize,
    /// The finite motion after the event.
    pub motion: FiniteMotion,
}

impl Scenario {
    /// The built-in paper scenario.
    pub fn paper() -> Self {
        Self::from_toml_str(PAPER_SCENARIO, "built-in paper scenario")
            .expect("the embedded paper scenario is valid")
    }

    /// Reads and validates a scenario file.
    pub fn from_path(path: &Path) -> Result<Self, ScenarioError> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| ScenarioError::new(&name, String::new(), format!("cannot read: {e}")))?;
        Self::from_toml_str(&text, &name)
    }

    /// Parses and validates scenario text; `source_name` names it in errors.
    pub fn from_toml_str(text: &str, source_name: &str) -> Result<Self, ScenarioError> {
        let table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            let msg = e.message().replace('\n', " ");
            let at = e
                .span()
                .map(|s| {
                    let line = text[..s.start.min(text.len())].matches('\n').count() + 1;
                    format!(" (line {line})")
                })
                .unwrap_or_default();
            ScenarioError::new(
                source_name,
                String::new(),
                format!("invalid TOML{at}: {msg}"),
            )
        })?;
        Self::from_table(&table, source_name)
    }

    /// Validates an already parsed table (used by parameter sweeps, which edit it).
    pub fn from_table(table: &toml::Table, source_name: &str) -> Result<Self, ScenarioError> {
        let root = Section::root(source_name, table);
        root.finish(&[
            "arm",
            "object",
            "pre_impact",
            "event",
            "discretization",
            "simulation",
            "friction",
            "damping",
            "hub",
            "control",
        ])?;

        let arm_s = root
            .section("arm")?
            .ok_or_else(|| root.error("arm", "missing section [arm]"))?;
        let arm = read_arm(&arm_s)?;

        let object_s = root
            .section("object")?
            .ok_or_else(|| root.error("object", "missing section [object]"))?;
        let object = read_object(&object_s)?;

        let state = match root.section("pre_impact")? {
            Some(s) => read_state(&s)?,
            None => ArmState::at_rest(),
        };

        let event = match root.section("event")? {
            Some(s) => read_event(&s)?,
            None => Event::capture(),
        };

        let elements = match root.section("discretization")? {
            Some(s) => {
                s.finish(&["elements"])?;
                s.integer_or("elements", 10, 1, MAX_ELEMENTS)? as usize
            }
            None => 10,
        };

        if event.detachment.is_some() && object.velocity == [0.0, 0.0] {
            return Err(ScenarioError::new(
                source_name,
                "event.detachment".into(),
                "needs a moving object: the detachment impulse acts along object.velocity",
            ));
        }

        let motion = FiniteMotion {
            settings: match root.section("simulation")? {
                Some(s) => read_simulation(&s)?,
                None => SimulationSettings::default(),
            },
            friction: root
                .section("friction")?
                .map(|s| read_friction(&s))
                .transpose()?,
            damping: root
                .section("damping")?
                .map(|s| read_damping(&s))
                .transpose()?,
            hub: match root.section("hub")? {
                Some(s) => read_hub(&s)?,
                None => HubMotion::Free,
            },
            control: root
                .section("control")?
                .map(|s| read_control(&s))
                .transpose()?,
        };
        // Only `integrator = "exact"` on a scenario the exact propagator cannot serve
        // fails to resolve ("auto" falls back to DOP853).
        if let Err(reason) = motion.propagation() {
            return Err(ScenarioError::new(
                source_name,
                "simulation.integrator".into(),
                format!("= \"exact\": {reason}"),
            ));
        }

        Ok(Self {
            source_name: source_name.to_string(),
            problem: ImpulseProblem {
                arm,
                object,
                state,
                event,
            },
            elements,
            motion,
        })
    }
}

fn read_arm(s: &Section) -> Result<Arm, ScenarioError> {
    s.finish(&[
        "length",
        "linear_density",
        "youngs_modulus",
        "area_moment",
        "area",
        "hub_inertia",
        "tip_mass",
    ])?;
    Ok(Arm {
        length: s.number_required("length", Range::Positive, "m")?,
        linear_density: s.number_required("linear_density", Range::Positive, "kg/m")?,
        youngs_modulus: s.number_required("youngs_modulus", Range::Positive, "Pa")?,
        area_moment: s.number_required("area_moment", Range::Positive, "m^4")?,
        area: s.number_optional("area", Range::Positive, "m^2")?,
        hub_inertia: s.number_required("hub_inertia", Range::Positive, "kg m^2")?,
        tip_mass: s.number_required("tip_mass", Range::NonNegative, "kg")?,
    })
}

fn read_object(s: &Section) -> Result<Object, ScenarioError> {
    s.finish(&["mass", "velocity", "fixed"])?;
    let fixed = s.bool_or("fixed", false)?;
    let inertia = if fixed {
        if s.has("mass") {
            return Err(s.error("mass", "a fixed object has no mass: remove mass or fixed"));
        }
        ObjectInertia::Fixed
    } else {
        ObjectInertia::Mass(s.number_required("mass", Range::NonNegative, "kg")?)
    };
    Ok(Object {
        inertia,
        velocity: s.pair_required("velocity", "m/s")?,
    })
}

fn read_state(s: &Section) -> Result<ArmState, ScenarioError> {
    s.finish(&["joint_angle", "joint_rate", "deflection", "deflection_rate"])?;
    let clamped = |key: &str, unit: &str| -> Result<Polynomial, ScenarioError> {
        let p = s.polynomial(key, unit)?;
        if p.coefficient(0) != 0.0 || p.coefficient(1) != 0.0 {
            return Err(s.error(
                key,
                "violates the clamp at the hub: c_0 and c_1 must be 0 (w(0) = w'(0) = 0)",
            ));
        }
        Ok(p)
    };
    Ok(ArmState {
        joint_angle: s.number_or("joint_angle", 0.0, Range::Finite, "rad")?,
        joint_rate: s.number_or("joint_rate", 0.0, Range::Finite, "rad/s")?,
        deflection: clamped("deflection", "m/m^k")?,
        deflection_rate: clamped("deflection_rate", "m/s/m^k")?,
    })
}

fn read_event(s: &Section) -> Result<Event, ScenarioError> {
    s.finish(&[
        "type",
        "restitution",
        "tangential",
        "impulses",
        "detachment",
    ])?;
    let kind = s.choice_or("type", "capture", &["capture", "collision", "impulse"])?;
    let contact = if kind == "collision" {
        Contact::Collision {
            restitution: s.number_or("restitution", 0.0, Range::Closed(0.0, 1.0), "-")?,
            tangential: match s.choice_or(
                "tangential",
                "frictionless",
                &["frictionless", "stick"],
            )? {
                "stick" => Tangential::Stick,
                _ => Tangential::Frictionless,
            },
        }
    } else {
        // The keys are collision-only; the paper's file lists them for a capture too,
        // so they are range-checked and otherwise ignored.
        s.number_or("restitution", 0.0, Range::Closed(0.0, 1.0), "-")?;
        s.choice_or("tangential", "frictionless", &["frictionless", "stick"])?;
        if kind == "capture" {
            Contact::Capture
        } else {
            Contact::Free
        }
    };
    let impulses = match s.section("impulses")? {
        Some(i) => {
            i.finish(&["joint", "tip", "object", "distributed"])?;
            ImpressedImpulses {
                joint: i.number_or("joint", 0.0, Range::Finite, "N m s")?,
                tip: i.number_or("tip", 0.0, Range::Finite, "N s")?,
                object: i.pair_or("object", [0.0, 0.0], "N s")?,
                distributed: i.polynomial("distributed", "N s/m/m^k")?,
            }
        }
        None => ImpressedImpulses::default(),
    };
    let detachment = match s.section("detachment")? {
        Some(d) => {
            d.finish(&["impulse", "static_friction"])?;
            let impulse = d.number_optional("impulse", Range::NonNegative, "N s")?;
            let friction = d.number_optional("static_friction", Range::Closed(0.0, 0.999), "-")?;
            match (impulse, friction) {
                (Some(_), Some(_)) => {
                    return Err(d.error(
                        "static_friction",
                        "give either impulse or static_friction, not both",
                    ));
                }
                (Some(magnitude), None) => Some(Detachment::Impulse { magnitude }),
                (None, Some(coefficient)) => {
                    if contact != Contact::Capture {
                        return Err(d.error(
                            "static_friction",
                            "the friction model of detachment needs type = \"capture\"",
                        ));
                    }
                    Some(Detachment::Friction { coefficient })
                }
                (None, None) => {
                    return Err(
                        d.error("impulse", "missing: give impulse (N s) or static_friction")
                    );
                }
            }
        }
        None => None,
    };
    Ok(Event {
        contact,
        impulses,
        detachment,
    })
}

fn read_simulation(s: &Section) -> Result<SimulationSettings, ScenarioError> {
    s.finish(&[
        "duration",
        "sample_rate",
        "integrator",
        "rtol",
        "atol",
        "model",
        "initial_state",
        "max_step",
        "modes",
    ])?;
    let d = SimulationSettings::default();
    let duration = s.number_or("duration", d.duration, Range::Positive, "s")?;
    let sample_rate = s.number_or("sample_rate", d.sample_rate, Range::Positive, "1/s")?;
    if duration * sample_rate > 1e7 {
        return Err(s.error(
            "sample_rate",
            format!("= {sample_rate}: duration × sample_rate must be ≤ 1e7 samples"),
        ));
    }
    Ok(SimulationSettings {
        duration,
        sample_rate,
        integrator: match s.choice_or(
            "integrator",
            "auto",
            &["auto", "exact", "dopri5", "dop853", "radau5"],
        )? {
            "exact" => Integrator::Exact,
            "dopri5" => Integrator::Dopri5,
            "dop853" => Integrator::Dop853,
            "radau5" => Integrator::Radau5,
            _ => Integrator::Auto,
        },
        rtol: s.number_or("rtol", d.rtol, Range::Closed(1e-15, 1.0), "-")?,
        atol: s.number_or("atol", d.atol, Range::Closed(1e-20, 1e6), "state units")?,
        model: match s.choice_or("model", "linear", &["linear", "paper", "stiffened"])? {
            "paper" => Model::Paper,
            "stiffened" => Model::Stiffened,
            _ => Model::Linear,
        },
        initial_state: match s.choice_or(
            "initial_state",
            "projected",
            &["continuous", "finite_element", "projected"],
        )? {
            "finite_element" => InitialState::FiniteElement,
            "projected" => InitialState::Projected,
            _ => InitialState::Continuous,
        },
        max_step: s.number_optional("max_step", Range::Positive, "s")?,
        modes: match s.get("modes") {
            None => None,
            Some(_) => Some(s.integer_or("modes", 1, 1, 2 * MAX_ELEMENTS)? as usize),
        },
    })
}

fn read_friction(s: &Section) -> Result<Friction, ScenarioError> {
    s.finish(&["coulomb_torque", "static_torque", "viscous", "stick_band"])?;
    let coulomb = s.number_required("coulomb_torque", Range::NonNegative, "N m")?;
    let stat = s.number_or("static_torque", coulomb, Range::NonNegative, "N m")?;
    if stat < coulomb {
        return Err(s.error(
            "static_torque",
            format!("= {stat}: must be ≥ coulomb_torque = {coulomb} (N m)"),
        ));
    }
    Ok(Friction {
        coulomb_torque: coulomb,
        static_torque: stat,
        viscous: s.number_or("viscous", 0.0, Range::NonNegative, "N m s/rad")?,
        stick_band: s.number_or("stick_band", DEFAULT_STICK_BAND, Range::Positive, "rad/s")?,
    })
}

fn read_damping(s: &Section) -> Result<Damping, ScenarioError> {
    s.finish(&["mass_coefficient", "stiffness_coefficient"])?;
    Ok(Damping {
        mass_coefficient: s.number_or("mass_coefficient", 0.0, Range::NonNegative, "1/s")?,
        stiffness_coefficient: s.number_or(
            "stiffness_coefficient",
            0.0,
            Range::NonNegative,
            "s",
        )?,
    })
}

fn read_hub(s: &Section) -> Result<HubMotion, ScenarioError> {
    s.finish(&["motion", "spin_rate", "spin_up_time"])?;
    match s.choice_or("motion", "free", &["free", "spin_up"])? {
        "spin_up" => Ok(HubMotion::SpinUp {
            spin_rate: s.number_required("spin_rate", Range::Finite, "rad/s")?,
            spin_up_time: s.number_required("spin_up_time", Range::Positive, "s")?,
        }),
        _ => {
            for key in ["spin_rate", "spin_up_time"] {
                if s.has(key) {
                    return Err(s.error(key, "applies only to motion = \"spin_up\""));
                }
            }
            Ok(HubMotion::Free)
        }
    }
}

fn read_control(s: &Section) -> Result<Control, ScenarioError> {
    s.finish(&["torque", "stiffness", "damping", "set_angle"])?;
    Ok(Control {
        torque: s.number_or("torque", 0.0, Range::Finite, "N m")?,
        stiffness: s.number_or("stiffness", 0.0, Range::NonNegative, "N m/rad")?,
        damping: s.number_or("damping", 0.0, Range::NonNegative, "N m s/rad")?,
        set_angle: s.number_or("set_angle", 0.0, Range::Finite, "rad")?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn built_in_scenario_is_the_paper_experiment() {
        let s = Scenario::paper();
        assert_eq!(s.problem, ImpulseProblem::paper());
        assert_eq!(s.elements, 10);
    }

    fn error_of(text: &str) -> ScenarioError {
        Scenario::from_toml_str(text, "x.toml").unwrap_err()
    }

    fn with(section_edit: (&str, &str)) -> String {
        PAPER_SCENARIO.replace(section_edit.0, section_edit.1)
    }

    #[test]
    fn errors_name_the_key_and_the_range() {
        let e = error_of(&with(("length = 0.725", "length = -0.725")));
        assert_eq!(e.key, "arm.length");
        assert!(
            e.to_string()
                .starts_with("x.toml: arm.length: = -0.725: must be > 0"),
            "{e}"
        );
        let e = error_of(&with(("length = 0.725", "lenght = 0.725")));
        assert_eq!(e.key, "arm.lenght");
        let e = error_of(&with(("restitution = 0.0", "restitution = 1.5")));
        assert!(e.key == "event.restitution", "{e}");
        let e = error_of(&with(("\nmass = 0.5 ", "\nmass = nan ")));
        assert!(e.message.contains("finite"), "{e}");
        let e = error_of(&with(("elements = 10", "elements = 0")));
        assert_eq!(e.key, "discretization.elements");
        let e = error_of("[arm\nlength = 1");
        assert!(e.message.starts_with("invalid TOML (line 1)"), "{e}");
    }

    #[test]
    fn exact_integration_is_refused_where_it_cannot_serve() {
        let text = |integrator: &str, model: &str, hub: &str| {
            with((
                "integrator = \"auto\"",
                &format!("integrator = \"{integrator}\""),
            ))
            .replace("model = \"linear\"", &format!("model = \"{model}\""))
                + hub
        };
        let spin_up = "\n[hub]\nmotion = \"spin_up\"\nspin_rate = 1.0\nspin_up_time = 2.0\n";
        for (model, hub, needle) in [
            (
                "paper",
                "",
                "model = \"paper\" has a configuration-dependent",
            ),
            ("stiffened", "", "model = \"stiffened\""),
            ("linear", spin_up, "a prescribed hub motion"),
        ] {
            let e = error_of(&text("exact", model, hub));
            assert_eq!(e.key, "simulation.integrator", "{e}");
            assert!(
                e.to_string()
                    .starts_with("x.toml: simulation.integrator: = \"exact\": "),
                "{e}"
            );
            assert!(e.message.contains(needle), "{e}");
            assert!(!e.to_string().contains('\n'), "{e}");
        }
        // Allowed: exact on the linear model with a free hub; auto and the explicit
        // integrators on any model and hub.
        let s = Scenario::from_toml_str(&text("exact", "linear", ""), "x.toml").unwrap();
        assert_eq!(s.motion.settings.integrator, Integrator::Exact);
        for name in ["auto", "dopri5", "dop853"] {
            for (model, hub) in [("paper", ""), ("linear", spin_up)] {
                let s = Scenario::from_toml_str(&text(name, model, hub), "x.toml").unwrap();
                assert_eq!(s.motion.settings.integrator.name(), name);
            }
        }
        // Without the key: auto.
        let s = Scenario::from_toml_str(&with(("integrator = \"auto\"", "")), "x.toml").unwrap();
        assert_eq!(s.motion.settings.integrator, Integrator::Auto);
    }
}

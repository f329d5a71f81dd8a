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
//! | `arm.area` | m² | > 0 | none (EA of `geometrically_exact`; else informational) |
//! | `arm.hub_inertia` | kg m² | > 0 | required |
//! | `arm.tip_mass` | kg | ≥ 0 | required |
//! | `object.mass` | kg | ≥ 0 | required unless `fixed` |
//! | `object.fixed` | – | bool: an immovable environment (no `mass`) | false |
//! | `object.radius` | m | ≥ 0: the object is a sphere of this radius (its centre on the face's normal at the event); > 0 only with `event.tangential = "frictionless"`; only with a collision on a free object | 0 (a point) |
//! | `arm.face_half_width` | m | ≥ 0: the end effector's flat face along the link at the tip ([`crate::dynamics::recontact`]); > 0 makes the object's later returns onto it impacts (re-contact; the FE models, no wall, a free hub; `integrator = "exact"` with `model = "linear"`: its held phases on RADAU5); only with a collision on a free object | 0 (a point tip: no re-contact) |
//! | `object.velocity` | m/s, inertial | finite [x0, y0]; [0, 0] for a fixed object | required unless `fixed` ([0, 0]) |
//! | `pre_impact.joint_angle` | rad | finite | 0 |
//! | `pre_impact.joint_rate` | rad/s | finite; 0 with a prescribed hub motion (it starts from rest) | 0 |
//! | `pre_impact.deflection` | m/mᵏ | coefficients c_k of w(x) = Σ c_k xᵏ, c_0 = c_1 = 0; at most 100 | [] |
//! | `pre_impact.deflection_rate` | m/s/mᵏ | same form, c_0 = c_1 = 0; at most 100 | [] |
//! | `event.type` | – | "capture", "collision", "impulse" | "capture" |
//! | `event.restitution` | – | [0, 1]; only with `type = "collision"` | 0 |
//! | `event.tangential` | – | "frictionless", "stick", "coulomb"; only with `type = "collision"` | "frictionless" |
//! | `event.friction_coefficient` | – | μ in [0, 10⁶]; only with `tangential = "coulomb"`, where it is required | required for coulomb |
//! | `event.restitution_law` | – | "newton", "poisson", "energetic" (the sense of `restitution`, see [`crate::impulse::process`]); only with `tangential = "coulomb"` | "energetic" |
//! | `event.impulses.joint` | N m s | finite; 0 with a prescribed hub motion (the held hub absorbs it) | 0 |
//! | `event.impulses.tip` | N s | finite | 0 |
//! | `event.impulses.object` | N s, inertial | finite [x0, y0]; [0, 0] on a fixed object | [0, 0] |
//! | `event.impulses.distributed` | N s/m/mᵏ | coefficients of I_w(x); at most 100 | [] |
//! | `event.detachment.impulse` | N s | ≥ 0, along the object's approach | none |
//! | `event.detachment.static_friction` | – | [0, 1) (impulsive Coulomb law, see [`Detachment`]); `type = "capture"` only | none |
//! | `discretization.elements` | – | integer in [1, 10⁷] | 10 |
//! | `simulation.duration` | s | > 0 | 10 |
//! | `simulation.sample_rate` | 1/s | > 0 (≤ 10⁷ samples in all) | 500 |
//! | `simulation.integrator` | – | "auto", "exact", "dopri5", "dop853", "radau5"; "exact" needs `model = "linear"` and a free hub ([`FiniteMotion::exact_unsupported`]); with a wall or re-contact it runs the phases with the end effector held on its partner on RADAU5 ([`mod@crate::dynamics::simulate`]) | "auto": exact where the scenario allows it (walls and re-contact included), else RADAU5 |
//! | `simulation.rtol`, `simulation.atol` | –, state units | [1e-15, 1], [1e-20, 1e6]; the integrators' error control (RADAU5 works with Hairer's rtol' = 0.1 rtol^(2/3)); refused with `integrator = "exact"` (except with a wall or re-contact: then RADAU5's in the held phases), unused when `auto` resolves to exact (but there) | 1e-8, 1e-10 |
//! | `simulation.model` | – | "linear", "paper", "stiffened", "geometrically_exact" | "linear" |
//! | `simulation.initial_state` | – | "continuous", "finite_element", "projected" | "projected" (the finite motion converges at order ≈ 4 in N; "continuous", the paper's choice, at order 1) |
//! | `simulation.max_step` | s | > 0; refused with `integrator = "exact"` (except with a wall or re-contact, as rtol) | the whole span |
//! | `simulation.max_steps` | – | integer in [1, 10¹²]; the integrators' step budget for the whole run (accepted and rejected steps), exceeding it stops the run with a failure naming the key; refused with `integrator = "exact"` (except with a wall or re-contact, as rtol) | 10⁷ |
//! | `simulation.modes` | – | integer in [1, 2·10⁷]; flexible modes kept by the exact propagator per joint mode (modal truncation; all of them when at least the mesh's count; with re-contact after a plastic strike keep them all: the reduced model's sub-impacts differ, [`crate::dynamics::exact`]); refused when the scenario does not run the exact propagator | all up to 20 elements, the lowest 40 beyond |
//! | `friction.coulomb_torque` | N m | ≥ 0 | required in `[friction]` |
//! | `friction.static_torque` | N m | ≥ coulomb_torque | coulomb_torque |
//! | `friction.viscous` | N m s/rad | ≥ 0 | 0 |
//! | `friction.stick_band` | rad/s | > 0 | 1e-3 |
//! | `damping.mass_coefficient` | 1/s | ≥ 0; 0 with `model = "geometrically_exact"` (strain-rate damping only) | 0 |
//! | `damping.stiffness_coefficient` | s | ≥ 0 | 0 |
//! | `hub.motion` | – | "free", "spin_up" | "free" |
//! | `hub.spin_rate` | rad/s | finite (spin_up) | required for spin_up |
//! | `hub.spin_up_time` | s | > 0 (spin_up) | required for spin_up |
//! | `control.torque` | N m | finite | 0 |
//! | `control.stiffness`, `control.damping` | N m/rad, N m s/rad | ≥ 0 | 0 |
//! | `control.set_angle` | rad | finite; needs `control.stiffness` > 0 | 0 |
//! | `stop[i].kind` | – | "joint" (a hard stop of the hub angle; at most one) or "wall" (a plane the tip must not cross, [`crate::dynamics::walls`]; at most one; FE models only); both refused with `hub.motion = "spin_up"` | required |
//! | `stop[i].min_angle`, `stop[i].max_angle` | rad | finite, min < max, at least one given; the initial angle `pre_impact.joint_angle` within them | none |
//! | `stop[i].restitution` | – | [0, 1], Newton's coefficient on the hub rate ([`crate::dynamics::stops`]) | required |
//! | `stop[i].rest_rate` | rad/s | > 0, ≥ `friction.stick_band` with `[friction]`; a rebound slower than this ends in persistent contact | `friction.stick_band` with `[friction]`, else 1e-6 |
//! | `stop[i].point` (wall) | m | two finite numbers: a point of the wall (inertial); the joint (origin) strictly on the side `normal` points to | required |
//! | `stop[i].normal` (wall) | – | two finite numbers, not both 0 (normalized): towards the side the tip keeps; the tip at the start (`pre_impact`) on that side, gap ≥ 0 | required |
//! | `stop[i].restitution` (wall) | – | [0, 1], in the sense of `restitution_law` | required |
//! | `stop[i].friction_coefficient` (wall) | – | [0, 10⁶], Coulomb's μ of the tip on the wall, in the impacts | 0 |
//! | `stop[i].restitution_law` (wall) | – | "newton", "poisson", "energetic" ([`crate::impulse::process`]) | "energetic" |
//! | `stop[i].rest_speed` (wall) | m/s | > 0; a rebound off the wall slower than this ends in persistent contact | 1e-6 |
//!
//! A section that is absent switches its effect off (no friction, no damping, no motor).
//! `[friction]` and `[control]` are refused with `hub.motion = "spin_up"`: the
//! prescribed hub takes no torque from them.
//!
//! A key that the rest of the file makes ineffective is refused by name rather than
//! ignored (the conditions in the table's range column). And values valid one by one
//! can still make the model's derived quantities — EI, ρA l, the stiffness and mass
//! scales of the link and of one element, energies and momenta — leave the range
//! [1e-150, 1e150] in which the solvers can square them: such a file is refused
//! naming the keys involved, the most extreme first (the list is in the source of
//! `scenario::magnitudes`). Numbers in messages are printed as the shortest form
//! that reads back (`1e300`), and TOML syntax errors (duplicate keys, integers
//! beyond 64 bits) name the key on the offending line as well as the line.

mod magnitudes;
pub mod overrides;
mod reader;

use crate::dynamics::settings::{DEFAULT_REST_RATE, DEFAULT_REST_SPEED};
use crate::dynamics::walls::{Tip, fixed_object_wall};
use crate::dynamics::{
    Control, Damping, FiniteMotion, HubMotion, InitialState, Integrator, JointStop, Model,
    ObjectContact, Propagation, SimulationSettings, Wall,
};
use crate::friction::{DEFAULT_STICK_BAND, Friction};
use crate::impulse::{
    Contact, Detachment, Event, ImpressedImpulses, ImpulseProblem, RestitutionLaw, Tangential,
};
use crate::model::{Arm, ArmState, Object, ObjectInertia, Polynomial};
pub(crate) use reader::shown;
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
    /// The event's impulsive problem as the finite motion meets it (a driven hub held:
    /// [`FiniteMotion::event_problem`]); what `impulse`, `convergence` and `sweep` solve.
    pub fn event_problem(&self) -> ImpulseProblem {
        self.motion.event_problem(&self.problem)
    }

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
            let mut msg = e.message().replace('\n', " ");
            if msg.contains("as i128") {
                // toml's "invalid type: integer `…` as i128, expected any valid TOML value".
                msg = "integer out of range (TOML integers are 64-bit: at most 2^63 − 1 ≈ 9.2e18 in magnitude)".into();
            }
            let (at, key) = match e.span() {
                Some(s) => {
                    let start = s.start.min(text.len());
                    let line = text[..start].matches('\n').count() + 1;
                    (format!(" (line {line})"), key_at(text, start).unwrap_or_default())
                }
                None => (String::new(), String::new()),
            };
            ScenarioError::new(source_name, key, format!("invalid TOML{at}: {msg}"))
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
            "stop",
        ])?;

        let arm_s = root
            .section("arm")?
            .ok_or_else(|| root.error("arm", "missing section [arm]"))?;
        let arm = read_arm(&arm_s)?;
        let face_half_width = arm_s.number_optional("face_half_width", Range::NonNegative, "m")?;

        let object_s = root
            .section("object")?
            .ok_or_else(|| root.error("object", "missing section [object]"))?;
        let object = read_object(&object_s)?;
        let object_radius = object_s.number_optional("radius", Range::NonNegative, "m")?;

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

        let mut motion = FiniteMotion {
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
            joint_stop: None,
            wall: None,
            object_contact: None,
        };
        (motion.joint_stop, motion.wall) = read_stops(&root, &arm, &state, &motion)?;
        // A collision with a fixed object leaves it as a wall at the tip (`dynamics::walls`).
        let problem_for_wall = ImpulseProblem {
            arm: arm.clone(),
            object: object.clone(),
            state: state.clone(),
            event: event.clone(),
        };
        if let Some(w) = fixed_object_wall(&problem_for_wall, motion.settings.model) {
            if motion.wall.is_some() {
                return Err(ScenarioError::new(
                    source_name,
                    "stop.kind".into(),
                    "= \"wall\" with a collision on a fixed object (object.fixed = true), which is itself a wall at the tip for the finite motion: one wall per scenario; remove the [[stop]] wall or give the object a mass",
                ));
            }
            motion.wall = Some(w);
        }
        motion.object_contact = object_contact(
            &root,
            (&object, &event, &motion),
            face_half_width,
            object_radius,
        )?;
        // Only `integrator = "exact"` on a scenario the exact propagator cannot serve
        // fails to resolve ("auto" falls back to DOP853).
        let propagation = motion.propagation().map_err(|reason| {
            ScenarioError::new(
                source_name,
                "simulation.integrator".into(),
                format!("= \"exact\": {reason}"),
            )
        })?;
        no_silent_keys(&root, &object, &event, &state, &motion, propagation)?;
        if let (Model::GeometricallyExact, Some(d)) = (motion.settings.model, motion.damping) {
            if d.mass_coefficient != 0.0 {
                return Err(ScenarioError::new(
                    source_name,
                    "damping.mass_coefficient".into(),
                    format!(
                        "= {}: model = \"geometrically_exact\" takes only the stiffness \
                         coefficient (strain-rate damping, which exerts no moment about the \
                         joint); mass-proportional damping has no objective counterpart for a \
                         link in large rotation. Allowed: 0",
                        shown(d.mass_coefficient)
                    ),
                ));
            }
        }

        let scenario = Self {
            source_name: source_name.to_string(),
            problem: ImpulseProblem {
                arm,
                object,
                state,
                event,
            },
            elements,
            motion,
        };
        magnitudes::check(&scenario)?;
        Ok(scenario)
    }

    /// Overrides `discretization.elements` (a command's `--elements`), checked as the
    /// file's value is: an integer in [1, [`MAX_ELEMENTS`]], and the magnitudes that
    /// depend on the mesh (the element stiffness, mass and frequency scales, see
    /// `scenario::magnitudes`). On an error the scenario is left unchanged; the error
    /// names `discretization.elements`.
    pub fn set_elements(&mut self, elements: usize) -> Result<(), ScenarioError> {
        if elements == 0 || elements as u64 > MAX_ELEMENTS {
            return Err(ScenarioError::new(
                &self.source_name,
                "discretization.elements".into(),
                format!("= {elements}: must be an integer in [1, {MAX_ELEMENTS}]"),
            ));
        }
        let before = self.elements;
        self.elements = elements;
        if let Err(e) = magnitudes::check(self) {
            self.elements = before;
            return Err(e);
        }
        Ok(())
    }
}

/// Refuses keys that the rest of the scenario makes ineffective (each would be read
/// and then silently ignored), naming the key and what disables it. The keys read
/// within one section do this there (`event.restitution` with a capture,
/// `hub.spin_rate` with a free hub, `control.set_angle` without a stiffness).
/// The free object after a collision as a contact partner of the finite motion
/// (`arm.face_half_width` b, `object.radius` R; [`crate::dynamics::recontact`]), with the
/// event's contact law. None without a free object (a capture, a fixed or massless
/// object) or for the geometrically exact link; the keys are refused where they have no
/// effect or the model does not cover them.
fn object_contact(
    root: &Section,
    (object, event, motion): (&Object, &Event, &FiniteMotion),
    face_half_width: Option<f64>,
    radius: Option<f64>,
) -> Result<Option<ObjectContact>, ScenarioError> {
    let given = [
        ("arm.face_half_width", face_half_width),
        ("object.radius", radius),
    ];
    let first_given = given.iter().find(|(_, v)| v.is_some()).map(|(k, _)| *k);
    let (
        Contact::Collision {
            restitution,
            tangential,
        },
        ObjectInertia::Mass(mass),
    ) = (event.contact, object.inertia)
    else {
        return match first_given {
            Some(key) => Err(root.error(
                key,
                "applies only to a collision with a free object (event.type = \"collision\", object.mass > 0), whose later returns onto the end effector it shapes: remove it",
            )),
            None => Ok(None),
        };
    };
    if mass <= 0.0 {
        return match first_given {
            Some(key) => Err(root.error(
                key,
                "has no effect with object.mass = 0 (no object to meet again): remove it",
            )),
            None => Ok(None),
        };
    }
    let (b, r) = (face_half_width.unwrap_or(0.0), radius.unwrap_or(0.0));
    if motion.settings.model == Model::GeometricallyExact {
        return match first_given {
            Some(key) => Err(root.error(
                key,
                "re-contact with the object is modelled for the FE models (linear, paper, stiffened), not for model = \"geometrically_exact\": remove it",
            )),
            None => Ok(None),
        };
    }
    if r > 0.0 && tangential != Tangential::Frictionless {
        return Err(root.error(
            "object.radius",
            format!(
                "= {} m with event.tangential = \"{}\": a sphere under friction spins (its rotational inertia enters the tangential mobility, 1/m + R²/I), which the event's solvers do not model; use radius = 0 (a point object) or a frictionless collision",
                shown(r),
                match tangential {
                    Tangential::Stick => "stick",
                    _ => "coulomb",
                }
            ),
        ));
    }
    if b > 0.0 {
        if motion.wall.is_some() {
            return Err(root.error(
                "arm.face_half_width",
                "> 0 with a [[stop]] wall: the end effector has one contact partner besides the joint stops (the wall, or the free object); remove one",
            ));
        }
        if motion.hub != HubMotion::Free {
            return Err(root.error(
                "arm.face_half_width",
                "> 0 with hub.motion = \"spin_up\": a prescribed hub cannot take the impulse of a later impact; remove it",
            ));
        }
    }
    let (friction_coefficient, restitution_law) = crate::dynamics::walls::contact_law(tangential);
    Ok(Some(ObjectContact {
        mass,
        radius: r,
        face_half_width: b,
        restitution,
        friction_coefficient,
        restitution_law,
        rest_speed: DEFAULT_REST_SPEED,
    }))
}

fn no_silent_keys(
    root: &Section,
    object: &Object,
    event: &Event,
    state: &ArmState,
    motion: &FiniteMotion,
    propagation: Propagation,
) -> Result<(), ScenarioError> {
    if object.inertia == ObjectInertia::Fixed && event.impulses.object != [0.0, 0.0] {
        return Err(root.error(
            "event.impulses.object",
            "acts on a fixed object (object.fixed = true), which no impulse moves: remove it",
        ));
    }
    if motion.hub != HubMotion::Free {
        let driven = "with hub.motion = \"spin_up\" the hub follows its prescribed motion";
        for section in ["friction", "control"] {
            if root.get(section).is_some() {
                return Err(root.error(
                    section,
                    format!("{driven}, so no {section} torque acts on it: remove [{section}]"),
                ));
            }
        }
        if state.joint_rate != 0.0 {
            return Err(root.error(
                "pre_impact.joint_rate",
                format!("{driven}, starting from rest: the joint rate must be 0"),
            ));
        }
        if event.impulses.joint != 0.0 {
            return Err(root.error(
                "event.impulses.joint",
                format!("{driven} and is held during the event, which absorbs a joint impulse: remove it"),
            ));
        }
    }
    if let Some(sim) = root.section("simulation")? {
        let exact = propagation == Propagation::Exact;
        // The exact propagation runs the held contacts of a wall or the object on RADAU5,
        // with these keys.
        let held_contacts =
            motion.wall.is_some() || motion.object_contact.is_some_and(|c| c.active());
        if motion.settings.integrator == Integrator::Exact && !held_contacts {
            for key in ["rtol", "atol", "max_step", "max_steps"] {
                if sim.has(key) {
                    return Err(sim.error(
                        key,
                        "is not used by integrator = \"exact\" (a closed-form propagation): remove it or choose an integrator that steps",
                    ));
                }
            }
        }
        if sim.has("modes") && !exact {
            return Err(sim.error(
                "modes",
                format!(
                    "applies only to the exact propagator, and this scenario runs {}: remove it",
                    propagation.name()
                ),
            ));
        }
    }
    Ok(())
}

/// The dotted key of the line holding byte `offset` of a TOML text, for the errors of
/// the TOML parser (a duplicate key, an integer out of range), which give only a span:
/// the table header in effect joined with the key before `=`, or the header itself on
/// a header line. `None` when the line holds neither (a parse error inside a value).
fn key_at(text: &str, offset: usize) -> Option<String> {
    // A key segment as TOML writes it: bare, or quoted without control characters.
    let segment = |k: &str| {
        let bare = !k.is_empty()
            && k.bytes()
                .all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-');
        let quoted = k.len() >= 2
            && ((k.starts_with('"') && k.ends_with('"'))
                || (k.starts_with('\'') && k.ends_with('\'')))
            && !k.chars().any(char::is_control);
        bare || quoted
    };
    let dotted = |key: &str| -> Option<String> {
        let parts: Vec<&str> = key.split('.').map(str::trim).collect();
        parts.iter().all(|p| segment(p)).then(|| parts.join("."))
    };
    let header_of = |line: &str| -> Option<String> {
        let t = line.trim();
        let inner = t.strip_prefix("[[").and_then(|r| r.split("]]").next());
        dotted(inner.or_else(|| t.strip_prefix('[').and_then(|r| r.split(']').next()))?)
    };
    let line_start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let line = text[line_start..].lines().next().unwrap_or("");
    if let Some(header) = header_of(line) {
        return Some(header);
    }
    let table = text[..line_start]
        .lines()
        .rev()
        .find_map(header_of)
        .unwrap_or_default();
    let key = dotted(line.split_once('=')?.0)?;
    Some(if table.is_empty() {
        key
    } else {
        format!("{table}.{key}")
    })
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
        "face_half_width",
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
    s.finish(&["mass", "velocity", "fixed", "radius"])?;
    let fixed = s.bool_or("fixed", false)?;
    if fixed {
        if s.has("mass") {
            return Err(s.error("mass", "a fixed object has no mass: remove mass or fixed"));
        }
        // An immovable environment: a velocity would be a body of infinite mass moving
        // at it, whose kinetic energy no balance can count.
        let velocity = s.pair_or("velocity", [0.0, 0.0], "m/s")?;
        if velocity != [0.0, 0.0] {
            return Err(s.error(
                "velocity",
                format!(
                    "= [{}, {}] with object.fixed = true: a fixed object is immovable; give velocity = [0, 0] (or none), or a mass",
                    shown(velocity[0]),
                    shown(velocity[1])
                ),
            ));
        }
        return Ok(Object {
            inertia: ObjectInertia::Fixed,
            velocity,
        });
    }
    Ok(Object {
        inertia: ObjectInertia::Mass(s.number_required("mass", Range::NonNegative, "kg")?),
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

/// `event.tangential` values.
const TANGENTIAL_LAWS: &[&str] = &["frictionless", "stick", "coulomb"];
/// `event.restitution_law` values.
const RESTITUTION_LAWS: &[&str] = &["newton", "poisson", "energetic"];
/// Largest `event.friction_coefficient`: far beyond any measured μ (≲ 10), and small
/// enough that μ times any mobility the magnitude checks admit stays finite.
const MAX_FRICTION: f64 = 1e6;

fn read_event(s: &Section) -> Result<Event, ScenarioError> {
    s.finish(&[
        "type",
        "restitution",
        "tangential",
        "friction_coefficient",
        "restitution_law",
        "impulses",
        "detachment",
    ])?;
    let kind = s.choice_or("type", "capture", &["capture", "collision", "impulse"])?;
    // Range-checked first wherever they appear (a wrong value is named as such), then
    // refused where they have no effect.
    let restitution = s.number_or("restitution", 0.0, Range::Closed(0.0, 1.0), "-")?;
    let tangential = s.choice_or("tangential", "frictionless", TANGENTIAL_LAWS)?;
    let friction = s.number_optional(
        "friction_coefficient",
        Range::Closed(0.0, MAX_FRICTION),
        "-",
    )?;
    let law = match s.choice_or("restitution_law", "energetic", RESTITUTION_LAWS)? {
        "newton" => RestitutionLaw::Newton,
        "poisson" => RestitutionLaw::Poisson,
        _ => RestitutionLaw::Energetic,
    };
    let contact = if kind == "collision" {
        if tangential != "coulomb" {
            for key in ["friction_coefficient", "restitution_law"] {
                if s.has(key) {
                    return Err(s.error(
                        key,
                        format!(
                            "applies only to tangential = \"coulomb\" (here \"{tangential}\", {}): remove it or set tangential = \"coulomb\"",
                            if tangential == "stick" {
                                "whose law is Newton's with g_t⁺ = 0; a sticking contact under another law is coulomb with μ above the sticking threshold"
                            } else {
                                "where all three restitution laws coincide"
                            }
                        ),
                    ));
                }
            }
        }
        Contact::Collision {
            restitution,
            tangential: match tangential {
                "stick" => Tangential::Stick,
                "coulomb" => Tangential::Coulomb {
                    friction_coefficient: friction.ok_or_else(|| {
                        s.error(
                            "friction_coefficient",
                            "missing: tangential = \"coulomb\" needs the friction coefficient μ (−), in [0, 1e6]",
                        )
                    })?,
                    law,
                },
                _ => Tangential::Frictionless,
            },
        }
    } else {
        for key in [
            "restitution",
            "tangential",
            "friction_coefficient",
            "restitution_law",
        ] {
            if s.has(key) {
                return Err(s.error(
                    key,
                    format!(
                        "applies only to type = \"collision\" (here type = \"{kind}\"): remove it"
                    ),
                ));
            }
        }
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
            let friction = d.number_optional("static_friction", Range::HalfOpen(0.0, 1.0), "-")?;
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
        "max_steps",
        "modes",
    ])?;
    let d = SimulationSettings::default();
    let duration = s.number_or("duration", d.duration, Range::Positive, "s")?;
    let sample_rate = s.number_or("sample_rate", d.sample_rate, Range::Positive, "1/s")?;
    if duration * sample_rate > 1e7 {
        return Err(s.error(
            "sample_rate",
            format!(
                "= {}: duration × sample_rate must be ≤ 1e7 samples",
                shown(sample_rate)
            ),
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
        model: match s.choice_or(
            "model",
            "linear",
            &["linear", "paper", "stiffened", "geometrically_exact"],
        )? {
            "paper" => Model::Paper,
            "stiffened" => Model::Stiffened,
            "geometrically_exact" => Model::GeometricallyExact,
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
        max_steps: s.integer_or(
            "max_steps",
            d.max_steps,
            1,
            crate::dynamics::settings::MAX_STEPS_LIMIT,
        )?,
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
            format!(
                "= {}: must be ≥ coulomb_torque = {} (N m)",
                shown(stat),
                shown(coulomb)
            ),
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
    let control = Control {
        torque: s.number_or("torque", 0.0, Range::Finite, "N m")?,
        stiffness: s.number_or("stiffness", 0.0, Range::NonNegative, "N m/rad")?,
        damping: s.number_or("damping", 0.0, Range::NonNegative, "N m s/rad")?,
        set_angle: s.number_or("set_angle", 0.0, Range::Finite, "rad")?,
    };
    // The set angle enters only through the stiffness: k (θ_set − q1).
    if s.has("set_angle") && control.stiffness == 0.0 {
        return Err(s.error(
            "set_angle",
            "has no effect without control.stiffness > 0 (the torque is k (set_angle − q1)): give a stiffness or remove it",
        ));
    }
    Ok(control)
}

/// The contact partners of the finite motion, `[[stop]]`: at most one `kind = "joint"`
/// (a hard stop of the hub angle; both bounds go into it) and at most one `kind = "wall"`
/// (a plane the tip must not cross).
fn read_stops(
    root: &Section,
    arm: &Arm,
    state: &ArmState,
    motion: &FiniteMotion,
) -> Result<(Option<JointStop>, Option<Wall>), ScenarioError> {
    let items = root.array_of_tables("stop")?;
    let mut joint: Option<JointStop> = None;
    let mut wall: Option<Wall> = None;
    for s in &items {
        if !s.has("kind") {
            return Err(s.error("kind", "missing (required: \"joint\" or \"wall\")"));
        }
        if s.choice_or("kind", "joint", &["joint", "wall"])? == "wall" {
            if wall.is_some() {
                return Err(s.error(
                    "kind",
                    "a second wall: one wall per scenario is supported (the tip between two walls is not available yet)",
                ));
            }
            wall = Some(read_wall(s, arm, state, motion)?);
            continue;
        }
        s.finish(&["kind", "min_angle", "max_angle", "restitution", "rest_rate"])?;
        if joint.is_some() {
            return Err(s.error(
                "kind",
                "a second joint stop: the hub has one pair of stops; give both min_angle and max_angle in one [[stop]]",
            ));
        }
        if motion.hub != HubMotion::Free {
            return Err(s.error(
                "kind",
                "with hub.motion = \"spin_up\" the hub follows its prescribed motion, which no stop changes: remove the joint stop",
            ));
        }
        let min = s.number_optional("min_angle", Range::Finite, "rad")?;
        let max = s.number_optional("max_angle", Range::Finite, "rad")?;
        let restitution = s.number_required("restitution", Range::Closed(0.0, 1.0), "-")?;
        let default_rest = motion.friction.map_or(DEFAULT_REST_RATE, |f| f.stick_band);
        let rest_rate = s.number_or("rest_rate", default_rest, Range::Positive, "rad/s")?;
        if let Some(f) = motion.friction.filter(|f| rest_rate < f.stick_band) {
            return Err(s.error(
                "rest_rate",
                format!(
                    "= {}: must be ≥ friction.stick_band = {} (rad/s): a slower rebound is inside the Karnopp band, where friction sticks the joint at once",
                    shown(rest_rate),
                    shown(f.stick_band)
                ),
            ));
        }
        match (min, max) {
            (None, None) => {
                return Err(s.error(
                    "max_angle",
                    "missing: a joint stop needs min_angle, max_angle or both (rad)",
                ));
            }
            (Some(lo), Some(hi)) if lo >= hi => {
                return Err(s.error(
                    "max_angle",
                    format!("= {}: must be > min_angle = {} (rad)", shown(hi), shown(lo)),
                ));
            }
            _ => {}
        }
        // The event leaves q1 unchanged: the motion starts at pre_impact.joint_angle.
        let q1 = state.joint_angle;
        if let Some(hi) = max.filter(|&hi| q1 > hi) {
            return Err(s.error(
                "max_angle",
                format!(
                    "= {}: the hub starts beyond it (pre_impact.joint_angle = {} rad); must be ≥ the initial angle",
                    shown(hi),
                    shown(q1)
                ),
            ));
        }
        if let Some(lo) = min.filter(|&lo| q1 < lo) {
            return Err(s.error(
                "min_angle",
                format!(
                    "= {}: the hub starts beyond it (pre_impact.joint_angle = {} rad); must be ≤ the initial angle",
                    shown(lo),
                    shown(q1)
                ),
            ));
        }
        joint = Some(JointStop {
            min_angle: min,
            max_angle: max,
            restitution,
            rest_rate,
        });
    }
    Ok((joint, wall))
}

/// Largest `stop.friction_coefficient` (as `event.friction_coefficient`).
const MAX_WALL_FRICTION: f64 = MAX_FRICTION;

/// One `[[stop]] kind = "wall"`: the normal is normalized; the joint (the origin) and the
/// tip at the start must be on its allowed side (the link between them then is too, up
/// to its deflection: a half-plane is convex).
fn read_wall(
    s: &Section,
    arm: &Arm,
    state: &ArmState,
    motion: &FiniteMotion,
) -> Result<Wall, ScenarioError> {
    s.finish(&[
        "kind",
        "point",
        "normal",
        "restitution",
        "friction_coefficient",
        "restitution_law",
        "rest_speed",
    ])?;
    let point = s.pair_required("point", "m")?;
    let normal = s.pair_required("normal", "-")?;
    let restitution = s.number_required("restitution", Range::Closed(0.0, 1.0), "-")?;
    let friction_coefficient = s.number_or(
        "friction_coefficient",
        0.0,
        Range::Closed(0.0, MAX_WALL_FRICTION),
        "-",
    )?;
    let restitution_law = match s.choice_or("restitution_law", "energetic", RESTITUTION_LAWS)? {
        "newton" => RestitutionLaw::Newton,
        "poisson" => RestitutionLaw::Poisson,
        _ => RestitutionLaw::Energetic,
    };
    let rest_speed = s.number_or("rest_speed", DEFAULT_REST_SPEED, Range::Positive, "m/s")?;
    let norm = normal[0].hypot(normal[1]);
    if norm.is_nan() || norm <= 0.0 || !norm.is_finite() {
        return Err(s.error(
            "normal",
            "is zero: the wall's normal must be a nonzero vector towards the side where the tip stays",
        ));
    }
    if motion.settings.model == Model::GeometricallyExact {
        return Err(s.error(
            "kind",
            "= \"wall\" with simulation.model = \"geometrically_exact\": walls are available for the FE models (linear, paper, stiffened) only, not yet for the cable",
        ));
    }
    if motion.hub != HubMotion::Free {
        return Err(s.error(
            "kind",
            "= \"wall\" with hub.motion = \"spin_up\": the prescribed hub cannot take the wall's impulses; remove the wall",
        ));
    }
    let wall = Wall {
        point,
        normal: [normal[0] / norm, normal[1] / norm],
        restitution,
        friction_coefficient,
        restitution_law,
        rest_speed,
    };
    let joint_gap = -(wall.normal[0] * point[0] + wall.normal[1] * point[1]);
    if joint_gap <= 0.0 {
        return Err(s.error(
            "point",
            format!(
                "= [{}, {}]: the wall passes through or behind the joint (the joint is {} m on the wrong side along the normal); the joint must be on the side the normal points to",
                shown(point[0]),
                shown(point[1]),
                shown(-joint_gap)
            ),
        ));
    }
    // The event leaves the configuration unchanged: the tip starts where pre_impact puts it.
    let l = arm.length;
    let tip = Tip::new(l, state.joint_angle, state.deflection.eval(l));
    let gap = tip.gap(&wall);
    if gap < 0.0 {
        return Err(s.error(
            "point",
            format!(
                "= [{}, {}]: the tip starts {} m beyond the wall (pre_impact puts it at [{}, {}] m); the initial gap must be ≥ 0",
                shown(point[0]),
                shown(point[1]),
                shown(-gap),
                shown(tip.position[0]),
                shown(tip.position[1])
            ),
        ));
    }
    Ok(wall)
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
        let e = error_of(&with((
            "type = \"capture\"",
            "type = \"collision\"\nrestitution = 1.5",
        )));
        assert!(e.key == "event.restitution", "{e}");
        assert!(e.message.ends_with("must be in [0, 1] (-)"), "{e}");
        let e = error_of(&with(("\nmass = 0.5 ", "\nmass = nan ")));
        assert!(e.message.contains("finite"), "{e}");
        let e = error_of(&with(("elements = 10", "elements = 0")));
        assert_eq!(e.key, "discretization.elements");
        let e = error_of("[arm\nlength = 1");
        assert!(e.message.starts_with("invalid TOML (line 1)"), "{e}");
    }

    #[test]
    fn the_geometrically_exact_link_refuses_mass_proportional_damping_by_name() {
        let ge = with(("model = \"linear\"", "model = \"geometrically_exact\""));
        let e = error_of(&ge);
        assert_eq!(e.key, "damping.mass_coefficient", "{e}");
        assert!(e.message.starts_with("= 0.2: "), "{e}");
        assert!(e.message.ends_with("Allowed: 0"), "{e}");
        let s = Scenario::from_toml_str(
            &ge.replace("mass_coefficient = 0.2 ", "mass_coefficient = 0.0 "),
            "x.toml",
        )
        .unwrap();
        assert_eq!(s.motion.settings.model, Model::GeometricallyExact);
        // Without a [damping] section, or with exact integration refused as for the other
        // nonlinear models.
        let e = error_of(&ge.replace("integrator = \"auto\"", "integrator = \"exact\""));
        assert_eq!(e.key, "simulation.integrator", "{e}");
        assert!(e.message.contains("geometrically_exact"), "{e}");
    }

    #[test]
    fn exact_integration_is_refused_where_it_cannot_serve() {
        // (Without the paper's friction and control, which a spin-up refuses, and its
        // tolerances, which exact refuses.)
        let text = |integrator: &str, model: &str, hub: &str| {
            let base = with((
                "integrator = \"auto\"",
                &format!("integrator = \"{integrator}\""),
            ))
            .replace("model = \"linear\"", &format!("model = \"{model}\""))
            .replace("rtol = 1e-8\natol = 1e-10\n", "");
            let base = if hub.is_empty() {
                base
            } else {
                base[..base.find("[friction]").unwrap()].to_string()
            };
            base + hub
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

    #[test]
    fn keys_the_rest_of_the_file_disables_are_refused() {
        // Regression (issue 11): `restitution` with a capture was range-checked and then
        // ignored. Each case: the edit, the key named, a phrase of the reason.
        let spin_up = "[hub]\nmotion = \"spin_up\"\nspin_rate = 1.0\nspin_up_time = 2.0\n";
        let cases: Vec<(String, &str, &str)> = vec![
            (
                with((
                    "type = \"capture\"",
                    "type = \"capture\"\nrestitution = 0.0",
                )),
                "event.restitution",
                "applies only to type = \"collision\"",
            ),
            (
                with((
                    "type = \"capture\"",
                    "type = \"impulse\"\ntangential = \"stick\"",
                )),
                "event.tangential",
                "(here type = \"impulse\")",
            ),
            (
                with(("mass = 0.5 ", "fixed = true #"))
                    .replace("velocity = [0.0, -0.76]", "velocity = [0.0, 0.0]")
                    .replace("object = [0.0, 0.0]", "object = [0.0, 0.1]"),
                "event.impulses.object",
                "fixed object",
            ),
            (
                PAPER_SCENARIO.to_string() + "\n[control]\nset_angle = 0.3\n",
                "control.set_angle",
                "without control.stiffness",
            ),
            (
                PAPER_SCENARIO.to_string() + spin_up,
                "friction",
                "no friction torque",
            ),
            (
                PAPER_SCENARIO[..PAPER_SCENARIO.find("[friction]").unwrap()].to_string()
                    + "[control]\ntorque = 1.0\n"
                    + spin_up,
                "control",
                "no control torque",
            ),
            (
                PAPER_SCENARIO[..PAPER_SCENARIO.find("[friction]").unwrap()]
                    .replace("joint_rate = 0.0", "joint_rate = 0.5")
                    + spin_up,
                "pre_impact.joint_rate",
                "starting from rest",
            ),
            (
                PAPER_SCENARIO[..PAPER_SCENARIO.find("[friction]").unwrap()]
                    .replace("joint = 0.0", "joint = 0.01")
                    + spin_up,
                "event.impulses.joint",
                "held during the event",
            ),
            (
                with(("integrator = \"auto\"", "integrator = \"exact\"")),
                "simulation.rtol",
                "not used by integrator = \"exact\"",
            ),
            (
                with((
                    "integrator = \"auto\"",
                    "integrator = \"exact\"\nmax_step = 0.1",
                ))
                .replace("rtol = 1e-8\natol = 1e-10\n", ""),
                "simulation.max_step",
                "not used",
            ),
            (
                with((
                    "integrator = \"auto\"",
                    "integrator = \"dop853\"\nmodes = 5",
                )),
                "simulation.modes",
                "this scenario runs dop853",
            ),
            (
                with(("model = \"linear\"", "model = \"paper\"\nmodes = 5")),
                "simulation.modes",
                "this scenario runs radau5",
            ),
        ];
        for (text, key, says) in cases {
            let e = error_of(&text);
            assert_eq!(e.key, key, "{e}");
            assert!(e.message.contains(says), "{e}");
        }
        // Where they apply, the same keys are accepted.
        let ok = [
            with((
                "type = \"capture\"",
                "type = \"collision\"\nrestitution = 0.3",
            )),
            PAPER_SCENARIO.to_string() + "\n[control]\nstiffness = 1.0\nset_angle = 0.3\n",
            with(("integrator = \"auto\"", "integrator = \"auto\"\nmodes = 5")),
        ];
        for text in ok {
            Scenario::from_toml_str(&text, "x.toml").unwrap();
        }
    }

    #[test]
    fn a_fixed_object_is_immovable() {
        // Regression (issue 11): `fixed = true` with a velocity was accepted, and the
        // event's energy balance then gained the kinetic energy of an infinite mass.
        let fixed = with(("mass = 0.5 ", "fixed = true #"));
        let e = error_of(&fixed);
        assert_eq!(e.key, "object.velocity");
        assert!(
            e.message.contains("= [0, -0.76] with object.fixed = true"),
            "{e}"
        );
        let s = Scenario::from_toml_str(
            &fixed.replace("velocity = [0.0, -0.76]", "velocity = [0.0, 0.0]"),
            "x.toml",
        )
        .unwrap();
        assert_eq!(s.problem.object.inertia, ObjectInertia::Fixed);
        let s = Scenario::from_toml_str(&fixed.replace("velocity = [0.0, -0.76]", ""), "x.toml")
            .unwrap();
        assert!(s.problem.object.velocity.iter().all(|v| *v == 0.0));
    }

    #[test]
    fn documented_ranges_are_the_enforced_ones() {
        // Regression (issue 11): static_friction was documented [0, 1) but enforced
        // [0, 0.999]. The key table's bounds, at and just beyond each.
        let detach = |mu: &str| {
            with((
                "[discretization]",
                &format!("[event.detachment]\nstatic_friction = {mu}\n\n[discretization]"),
            ))
        };
        for ok in ["0", "0.9995", "0.9999999999999999"] {
            Scenario::from_toml_str(&detach(ok), "x.toml").unwrap();
        }
        let e = error_of(&detach("1.0"));
        assert_eq!(e.key, "event.detachment.static_friction");
        assert!(e.message.contains("must be in [0, 1)"), "{e}");
        let e = error_of(&with(("elements = 10", "elements = 10000001")));
        assert!(
            e.message
                .contains("= 10000001: must be an integer in [1, 1e7]"),
            "{e}"
        );
        let e = error_of(&with(("integrator = \"auto\"", "modes = 20000001")));
        assert!(e.message.contains("[1, 2e7]"), "{e}");
    }

    #[test]
    fn toml_errors_name_the_key_as_well_as_the_line() {
        // Regression (issue 11): duplicate keys and integers beyond 64 bits gave only
        // "invalid TOML (line 16): duplicate key".
        let e = error_of(&with(("\nmass = 0.5 ", "\nmass = 0.5\nmass = 0.6 ")));
        assert_eq!(e.key, "object.mass", "{e}");
        assert!(e.message.contains("duplicate key"), "{e}");
        let e = error_of(&with(("elements = 10", "elements = 99999999999999999999")));
        assert_eq!(e.key, "discretization.elements", "{e}");
        assert!(e.message.contains("integer out of range"), "{e}");
        let e = error_of(&(PAPER_SCENARIO.to_string() + "\n[arm]\nlength = 1.0\n"));
        assert_eq!(e.key, "arm", "{e}");
        let e = error_of("[arm]\n  \"odd key\" . x = 1\n\"odd key\".x = 2\n");
        assert_eq!(e.key, "arm.\"odd key\".x", "{e}");
    }

    #[test]
    fn derived_quantities_beyond_double_precision_are_refused_by_name() {
        // Regression (issue 11): "matrix is not positive definite (pivot NaN at row 0)"
        // for length = 1e300 and 1e-300, "simulation: integrator" for velocity = 1e200.
        let cases = [
            (
                ("length = 0.725", "length = 1e300"),
                "arm.length",
                "= 1e300",
            ),
            (
                ("length = 0.725", "length = 1e-300"),
                "arm.length",
                "is below 1e-150",
            ),
            (
                ("velocity = [0.0, -0.76]", "velocity = [0.0, 1e200]"),
                "object.velocity",
                "exceeds 1e150",
            ),
            (
                ("\nmass = 0.5 ", "\nmass = 1e308 "),
                "object.mass",
                "= 1e308",
            ),
            // Each value moderate, the product not: ½ m v² = 5e151 J.
            (
                ("velocity = [0.0, -0.76]", "velocity = [0.0, 1e76]"),
                "object.velocity",
                "the object's kinetic energy",
            ),
            (
                ("deflection = []", "deflection = [0, 0, 1e200]"),
                "pre_impact.deflection",
                "largest |c_k| 1e200",
            ),
            (
                ("youngs_modulus = 6.5e10", "youngs_modulus = 1e-145"),
                "arm.youngs_modulus",
                "the flexural rigidity EI",
            ),
            (
                ("elements = 10", "elements = 10000000"),
                "arm.youngs_modulus",
                "the element stiffness 12EI/h³",
            ),
        ];
        for ((from, to), key, says) in cases {
            let text = with((from, to));
            let text = if key == "arm.youngs_modulus" && to.starts_with("elements") {
                // EI = 1e128 N m² is representable, and so is 3EI/l³; on 1e7 elements
                // 12EI/h³ = 3e150 N/m is not.
                text.replace("youngs_modulus = 6.5e10", "youngs_modulus = 1e130")
                    .replace("area_moment = 2.67e-10", "area_moment = 1e-2")
            } else {
                text
            };
            let e = error_of(&text);
            assert_eq!(e.key, key, "{e}");
            assert!(e.message.contains(says), "{e}");
            assert!(e.message.contains("[1e-150, 1e150]"), "{e}");
        }
        // Extreme but representable: accepted.
        for (from, to) in [
            ("\nmass = 0.5 ", "\nmass = 1e20 "),
            ("\nmass = 0.5 ", "\nmass = 1e-20 "),
            ("hub_inertia = 1.3233e-4", "hub_inertia = 1e20"),
            ("length = 0.725", "length = 1e-6"),
        ] {
            Scenario::from_toml_str(&with((from, to)), "x.toml").unwrap();
        }
    }
}

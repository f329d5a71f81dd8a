//! Shared helpers of the reference tests: a small deterministic generator of random
//! valid impulsive problems (no external RNG, so the cases are the same everywhere).
#![allow(dead_code)]

use flexarm::dynamics::{SimulationRun, simulate};
use flexarm::impulse::{Contact, Event, ImpressedImpulses, ImpulseProblem, Tangential};
use flexarm::model::{Arm, ArmState, Object, ObjectInertia, Polynomial};
use flexarm::scenario::Scenario;

/// SplitMix64.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn pick<T: Copy>(&mut self, items: &[T]) -> T {
        items[(self.next_u64() % items.len() as u64) as usize]
    }
}

/// Which impressed impulses a random problem may carry.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Impulses {
    None,
    All,
}

/// A random clamped polynomial field on [0, l] with |values| of order `amplitude`.
pub fn clamped_field(rng: &mut Rng, l: f64, amplitude: f64) -> Polynomial {
    Polynomial::new(vec![
        0.0,
        0.0,
        rng.uniform(-1.0, 1.0) * amplitude / (l * l),
        rng.uniform(-1.0, 1.0) * amplitude / (l * l * l),
        rng.uniform(-0.5, 0.5) * amplitude / (l * l * l * l),
    ])
}

/// A random valid problem: general angle, deformed and moving link, a moving object,
/// any contact law, and impressed impulses if asked for.
pub fn random_problem(rng: &mut Rng, impulses: Impulses) -> ImpulseProblem {
    let l = rng.uniform(0.3, 1.5);
    let arm = Arm {
        length: l,
        linear_density: rng.uniform(0.3, 2.0),
        youngs_modulus: 6.5e10,
        area_moment: rng.uniform(1e-10, 5e-10),
        area: None,
        hub_inertia: rng.uniform(1e-4, 0.05),
        tip_mass: rng.uniform(0.05, 1.0),
    };
    let state = ArmState {
        joint_angle: rng.uniform(-3.1, 3.1),
        joint_rate: rng.uniform(-2.0, 2.0),
        deflection: clamped_field(rng, l, 0.05 * l),
        deflection_rate: clamped_field(rng, l, 0.5),
    };
    let object = Object {
        inertia: ObjectInertia::Mass(rng.uniform(0.05, 2.0)),
        velocity: [rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)],
    };
    let contact = match rng.next_u64() % 3 {
        0 => Contact::Capture,
        1 => Contact::Collision {
            restitution: rng.uniform(0.0, 1.0),
            tangential: Tangential::Frictionless,
        },
        _ => Contact::Collision {
            restitution: rng.uniform(0.0, 1.0),
            tangential: Tangential::Stick,
        },
    };
    let impulses = match impulses {
        Impulses::None => ImpressedImpulses::default(),
        Impulses::All => ImpressedImpulses {
            joint: rng.uniform(-0.02, 0.02),
            tip: rng.uniform(-0.1, 0.1),
            object: [rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1)],
            distributed: Polynomial::new(vec![rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1) / l]),
        },
    };
    ImpulseProblem {
        arm,
        object,
        state,
        event: Event {
            contact,
            impulses,
            detachment: None,
        },
    }
}

/// |a − b| ≤ tol·(1 + |a| + |b|).
pub fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs() + b.abs())
}

/// Gaussian elimination with partial pivoting on a small dense system.
pub fn dense_solve(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Vec<f64> {
    let n = b.len();
    for k in 0..n {
        let p = (k..n)
            .max_by(|&i, &j| a[i][k].abs().total_cmp(&a[j][k].abs()))
            .unwrap();
        a.swap(k, p);
        b.swap(k, p);
        for i in k + 1..n {
            let f = a[i][k] / a[k][k];
            for j in k..n {
                a[i][j] -= f * a[k][j];
            }
            b[i] -= f * b[k];
        }
    }
    let mut x = vec![0.0; n];
    for i in (0..n).rev() {
        let s: f64 = (i + 1..n).map(|j| a[i][j] * x[j]).sum();
        x[i] = (b[i] - s) / a[i][i];
    }
    x
}

/// The scenario of a TOML text (panics with the error: a test's own fixture).
pub fn scenario(text: &str) -> Scenario {
    Scenario::from_toml_str(text, "test").unwrap_or_else(|e| panic!("{e}"))
}

/// The finite motion of a scenario's TOML text.
pub fn run(text: &str) -> SimulationRun {
    let s = scenario(text);
    simulate(&s.problem, s.elements, &s.motion, &mut |_| {}).expect("runs")
}

/// The `[arm]` table of the paper's link and end effector (l = 0.725 m, ρA = 0.874 kg/m,
/// E = 6.5e10 Pa, I = 2.67e-10 m⁴, m_e = 0.55 kg) on a rotor of `hub_inertia` kg m², with
/// an end-effector face of half-width `face_half_width` m (the key left out when 0).
pub fn paper_link(hub_inertia: f64, face_half_width: f64) -> String {
    let face = if face_half_width != 0.0 {
        format!("face_half_width = {face_half_width}\n")
    } else {
        String::new()
    };
    format!(
        "[arm]\nlength = 0.725\nlinear_density = 0.874\nyoungs_modulus = 6.5e10\n\
         area_moment = 2.67e-10\nhub_inertia = {hub_inertia}\ntip_mass = 0.55\n{face}"
    )
}

/// The paper's link (as [`paper_link`], no face) on a rotor of `hub_inertia` kg m² set
/// turning at `joint_rate` rad/s by an impulse, with no object: the `[arm]`, `[object]`,
/// `[pre_impact]` and `[event]` tables of a scenario whose finite motion is the rotor's
/// (the wall and re-contact tests add `[simulation]` and their stops).
pub fn impulse_rotor(hub_inertia: f64, joint_rate: &str) -> String {
    format!(
        "{}[object]\nmass = 0.0\nvelocity = [0.0, 0.0]\n\n[pre_impact]\njoint_rate = {joint_rate}\n\n\
         [event]\ntype = \"impulse\"\n",
        paper_link(hub_inertia, 0.0)
    )
}

//! Speed of the finite motion.
//!
//! * `rhs/N` — one evaluation of the equations of motion (accelerations of all
//!   2N + 1 coordinates), for N = 10 … 1000: O(N);
//! * `paper_experiment_10s` — the paper's scenario (10 elements, 10 s, friction and
//!   damping on) with DOP853 (the baseline of the ratios);
//! * `paper_experiment_10s_dopri5` — the same with DOPRI5;
//! * `paper_experiment_10s_exact` — the same with the exact propagator (what `flexarm
//!   simulate` does: `integrator = "auto"`), its joint modes' decompositions found in the
//!   process's cache after the first run (as for every point of a sweep but the first);
//! * `paper_experiment_10s_exact_cold` — the same with the cache emptied before each run
//!   (one process, one run: `flexarm simulate`);
//! * `free_undamped_10s/dop853`, `free_undamped_10s_exact/{exact,exact_cold}` — the
//!   frictionless, undamped run (no control) with DOP853 at rtol 1e-10, atol 1e-12 and
//!   with the exact propagator (cached and cold decomposition; 100 samples, DOP853's 3);
//! * `paper_experiment_10s_exact_mesh/N` — the paper's scenario with the exact propagator on
//!   N = 20 (full basis), 40, 200 and 1000 elements (the lowest 40 modes), cold (the cache
//!   emptied before each run);
//! * `stiffened_10s/{dop853,radau5}` — the paper's scenario with `model = "stiffened"`
//!   (not piecewise linear), both at the default rtol 1e-8, atol 1e-10;
//! * `stiffened_10s_radau5_mesh/N` — the same with RADAU5 on N = 20, 40 and 200 elements;
//! * `kane_spin_up_20s/{dop853,radau5}` — `scenarios/kane-spin-up.toml` (prescribed hub,
//!   `stiffened`, 10 elements, rtol 1e-8); `kane_spin_up_20s_radau5_mesh/N` the same with
//!   RADAU5 on N = 100 elements;
//! * `contacts_0_3s/{wall,wall40,recontact}/{exact,radau5,dop853}` — 0.3 s of
//!   `scenarios/wall-strike.toml` (the tip strikes a wall: trains of sub-impacts ending
//!   held; 10 elements, `wall40` on 40) and of `scenarios/recontact.toml` (the ball struck
//!   again and again by the face, 10 elements), at the scenarios' rtol; `exact` is the exact
//!   propagation with its held phases on RADAU5, cold (the cache emptied before each run);
//! * `bending_forces/{strain,band}/N` — K d and K ḋ in strain form (what the right-hand
//!   side uses) against the band product by diagonals, N = 10 and 1000.
//!
//! Run: `cargo bench -p flexarm --bench finite_motion`.

use divan::Bencher;
use flexarm::dynamics::exact::clear_decomposition_cache;
use flexarm::dynamics::{ArmEquations, Damping, Hub, Integrator, Model, simulate};
use flexarm::model::Arm;
use flexarm::scenario::Scenario;

fn main() {
    divan::main();
}

/// One whole finite-motion run of `s`; its final joint angle (rad).
fn final_joint_angle(s: &Scenario) -> f64 {
    simulate(&s.problem, s.elements, &s.motion, &mut |_| {})
        .unwrap()
        .summary
        .final_joint_angle
}

#[divan::bench(args = [10, 30, 100, 300, 1000])]
fn rhs(b: Bencher, n: usize) {
    let damping = Some(Damping {
        mass_coefficient: 0.2,
        stiffness_coefficient: 2e-5,
    });
    let mut eq = ArmEquations::new(&Arm::paper(), 1.05, n, Model::Paper, damping).unwrap();
    let dofs = eq.dofs();
    let q: Vec<f64> = (0..dofs).map(|i| 1e-3 * (i as f64).sin()).collect();
    let v: Vec<f64> = (0..dofs).map(|i| 1e-2 * (i as f64).cos()).collect();
    let mut acc = vec![0.0; dofs];
    b.bench_local(|| {
        eq.accelerations(
            divan::black_box(&q),
            divan::black_box(&v),
            Hub::Torque(0.01),
            &mut acc,
        )
        .joint_acceleration
    });
}

#[divan::bench(sample_count = 5)]
fn paper_experiment_10s(b: Bencher) {
    let mut s = Scenario::paper();
    s.motion.settings.integrator = Integrator::Dop853;
    b.bench(|| final_joint_angle(&s));
}

#[divan::bench(sample_count = 5)]
fn paper_experiment_10s_dopri5(b: Bencher) {
    let mut s = Scenario::paper();
    s.motion.settings.integrator = flexarm::dynamics::Integrator::Dopri5;
    b.bench(|| final_joint_angle(&s));
}

#[divan::bench(sample_count = 200)]
fn paper_experiment_10s_exact(b: Bencher) {
    let mut s = Scenario::paper();
    s.motion.settings.integrator = Integrator::Exact;
    b.bench(|| final_joint_angle(&s));
}

#[divan::bench(sample_count = 50)]
fn paper_experiment_10s_exact_cold(b: Bencher) {
    let mut s = Scenario::paper();
    s.motion.settings.integrator = Integrator::Exact;
    b.bench(|| {
        clear_decomposition_cache();
        final_joint_angle(&s)
    });
}

#[divan::bench(args = [20, 40, 200, 1000], sample_count = 5)]
fn paper_experiment_10s_exact_mesh(b: Bencher, elements: usize) {
    let mut s = Scenario::paper();
    s.motion.settings.integrator = Integrator::Exact;
    s.elements = elements;
    b.bench(|| {
        clear_decomposition_cache();
        final_joint_angle(&s)
    });
}

#[divan::bench(args = ["dop853", "radau5"], sample_count = 3)]
fn stiffened_10s(b: Bencher, integrator: &str) {
    let mut s = Scenario::paper();
    s.motion.settings.model = Model::Stiffened;
    s.motion.settings.integrator = match integrator {
        "radau5" => Integrator::Radau5,
        _ => Integrator::Dop853,
    };
    b.bench(|| final_joint_angle(&s));
}

#[divan::bench(args = [20, 40, 200], sample_count = 3)]
fn stiffened_10s_radau5_mesh(b: Bencher, elements: usize) {
    let mut s = Scenario::paper();
    s.motion.settings.model = Model::Stiffened;
    s.motion.settings.integrator = Integrator::Radau5;
    s.elements = elements;
    b.bench(|| final_joint_angle(&s));
}

#[divan::bench(args = ["dop853", "radau5"], sample_count = 3)]
fn kane_spin_up_20s(b: Bencher, integrator: &str) {
    let mut s = Scenario::from_path(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/kane-spin-up.toml"
    )))
    .unwrap();
    s.motion.settings.integrator = match integrator {
        "radau5" => Integrator::Radau5,
        _ => Integrator::Dop853,
    };
    b.bench(|| final_joint_angle(&s));
}

#[divan::bench(args = [100], sample_count = 3)]
fn kane_spin_up_20s_radau5_mesh(b: Bencher, elements: usize) {
    let mut s = Scenario::from_path(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/kane-spin-up.toml"
    )))
    .unwrap();
    s.motion.settings.integrator = Integrator::Radau5;
    s.elements = elements;
    b.bench(|| final_joint_angle(&s));
}

/// The frictionless, undamped paper scenario (no control), rtol 1e-10, atol 1e-12.
fn free_undamped(integrator: Integrator) -> Scenario {
    let mut s = Scenario::paper();
    s.motion.friction = None;
    s.motion.damping = None;
    s.motion.control = None;
    s.motion.settings.rtol = 1e-10;
    s.motion.settings.atol = 1e-12;
    s.motion.settings.integrator = integrator;
    s
}

#[divan::bench(args = ["dop853"], sample_count = 3)]
fn free_undamped_10s(b: Bencher, _integrator: &str) {
    let s = free_undamped(Integrator::Dop853);
    b.bench(|| final_joint_angle(&s));
}

/// The exact runs of `free_undamped_10s` (more samples than DOP853's 3: each takes
/// milliseconds).
#[divan::bench(args = ["exact", "exact_cold"], sample_count = 100)]
fn free_undamped_10s_exact(b: Bencher, case: &str) {
    let s = free_undamped(Integrator::Exact);
    let cold = case == "exact_cold";
    b.bench(|| {
        if cold {
            clear_decomposition_cache();
        }
        final_joint_angle(&s)
    });
}

#[divan::bench(
    args = [
        "wall/exact",
        "wall/radau5",
        "wall/dop853",
        "wall40/exact",
        "wall40/radau5",
        "recontact/exact",
        "recontact/radau5",
        "recontact/dop853",
    ],
    sample_count = 3
)]
fn contacts_0_3s(b: Bencher, case: &str) {
    let (scenario, integrator) = case.split_once('/').unwrap();
    let file = if scenario == "recontact" {
        "recontact.toml"
    } else {
        "wall-strike.toml"
    };
    let path = format!("{}/../../scenarios/{file}", env!("CARGO_MANIFEST_DIR"));
    let mut s = Scenario::from_path(std::path::Path::new(&path)).unwrap();
    if scenario == "wall40" {
        s.elements = 40;
    }
    s.motion.settings.duration = 0.3;
    s.motion.settings.integrator = match integrator {
        "exact" => Integrator::Exact,
        "radau5" => Integrator::Radau5,
        _ => Integrator::Dop853,
    };
    b.bench(|| {
        clear_decomposition_cache();
        final_joint_angle(&s)
    });
}

/// The elastic forces K d and K ḋ of one right-hand side: the strain form the equations
/// use (`Mesh::bending_forces`) against the band product by diagonals it replaced.
#[divan::bench(args = ["strain/10", "band/10", "strain/1000", "band/1000"])]
fn bending_forces(b: Bencher, case: &str) {
    let (form, n) = case.split_once('/').unwrap();
    let mesh = flexarm::beam::Mesh::new(0.725, n.parse().unwrap());
    let dofs = mesh.dofs();
    let d: Vec<f64> = (0..dofs).map(|i| 1e-3 * (i as f64).sin()).collect();
    let v: Vec<f64> = (0..dofs).map(|i| 1e-2 * (i as f64).cos()).collect();
    let (mut kd, mut kv) = (vec![0.0; dofs], vec![0.0; dofs]);
    if form == "strain" {
        b.bench_local(|| {
            mesh.bending_forces(
                17.355,
                divan::black_box(&d),
                divan::black_box(&v),
                &mut kd,
                &mut kv,
            )
        });
    } else {
        let k = flexarm::beam::DiaMatrix::from_sym(&mesh.stiffness_matrix(17.355));
        b.bench_local(|| {
            k.mul_vec2(divan::black_box(&d), divan::black_box(&v), &mut kd, &mut kv);
            kd[0]
        });
    }
}

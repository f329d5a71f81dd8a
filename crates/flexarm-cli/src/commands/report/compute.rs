//! Everything the report shows, computed from the built-in paper scenario and the shipped
//! spin-up, wall-strike and re-contact scenarios; the independent pieces run in parallel on rayon's
//! pool.

use anyhow::{Context, Result, anyhow};
use flexarm::dynamics::{
    FiniteMotion, InitialState, Integrator, Model, SimulationRun, SimulationSettings, simulate,
};
use flexarm::impulse::convergence::{ConvergenceStudy, study};
use flexarm::impulse::{Contact, Detachment, ImpulseProblem, Outcome, solve_continuous, solve_fe};
use flexarm::modes::{FeProblem, ModalBeam, Root, fe_modes, natural_frequencies};
use flexarm::reference::TABLE_1;
use flexarm::reference::exact::exact_fe_capture_f64;
use flexarm::scenario::Scenario;
use rayon::prelude::*;
use std::time::Instant;

/// The Kane–Ryan–Banerjee spin-up benchmark, shipped with the project.
pub const KANE_SCENARIO: &str = include_str!("../../../../../scenarios/kane-spin-up.toml");

/// The wall strike (the tip onto a wall at 0.76 m/s), shipped with the project.
pub const WALL_SCENARIO: &str = include_str!("../../../../../scenarios/wall-strike.toml");

/// Element counts of the wall strike's mesh study (with `--quick`, the first
/// [`QUICK_WALL_COUNTS`] of them).
pub const WALL_COUNTS: [usize; 4] = [10, 20, 40, 80];

/// How many of [`WALL_COUNTS`] the wall strike's study runs with `--quick`.
pub const QUICK_WALL_COUNTS: usize = 2;

/// Simulated time of the wall strike's runs, s (its last impact comes at 0.255–0.263 s on
/// 10 to 80 elements; the arm then turns away).
pub const WALL_DURATION: f64 = 0.3;

/// The re-contact scenario (the tip strikes a free ball plastically; the ball's later
/// returns onto the end effector's face are impacts), shipped with the project.
pub const RECONTACT_SCENARIO: &str = include_str!("../../../../../scenarios/recontact.toml");

/// Element counts of the re-contact study (with `--quick`, the first
/// [`QUICK_RECONTACT_COUNTS`] of them), every mode kept. The scenario's exact propagation
/// (its held phases on RADAU5) takes 0.13, 0.33 and 1.6 s on N = 10, 20 and 40 (0.3 s of
/// motion, one core, release build; 5.2 s on 80); DOP853 took about four times the steps
/// per doubling of N (1.2 s at N = 10, 9 s at N = 20, 59 s at N = 40).
pub const RECONTACT_COUNTS: [usize; 3] = [10, 20, 40];

/// How many of [`RECONTACT_COUNTS`] the re-contact study runs with `--quick`.
pub const QUICK_RECONTACT_COUNTS: usize = 1;

/// Simulated time of the re-contact runs, s.
pub const RECONTACT_DURATION: f64 = 0.3;

/// The restitution of the re-contact variant (its event and its re-contacts), run on the
/// coarsest mesh of the study.
pub const RECONTACT_RESTITUTION: f64 = 0.3;

/// The detachment model of variant (d): the paper's μ = 0.05 with the library's
/// impulsive-Coulomb law |I_det| = μ |Λ|.
pub const DETACHMENT: Detachment = Detachment::Friction {
    coefficient: DETACHMENT_COEFFICIENT,
};

/// The paper's static friction coefficient between rail car and object, μ (−).
pub const DETACHMENT_COEFFICIENT: f64 = 0.05;

/// Element counts of the convergence figure.
pub const CONVERGENCE_COUNTS: [usize; 11] =
    [5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10_000];

/// Element counts of the finite-motion mesh study (with `--quick`, the first
/// [`QUICK_MESH_COUNTS`] of them).
pub const MESH_COUNTS: [usize; 6] = [5, 10, 20, 40, 80, 200];

/// How many of [`MESH_COUNTS`] the mesh study runs with `--quick`.
pub const QUICK_MESH_COUNTS: usize = 3;

/// The initial states of the mesh study, the paper's choice first.
pub const MESH_INITIAL_STATES: [InitialState; 3] = [
    InitialState::Continuous,
    InitialState::FiniteElement,
    InitialState::Projected,
];

/// The initial states of the mesh study of the stiffened model (with RADAU5): the
/// default of user scenarios.
pub const MESH_STIFFENED_STATES: [InitialState; 1] = [InitialState::Projected];

/// Approach speeds of the model-choice scan, m/s (the table: 0.1 … 10 m/s).
pub const SCAN_SPEEDS: [f64; 5] = [0.1, 0.76, 1.5, 3.0, 10.0];

/// Simulated time of each run of the speed scan, s.
pub const SCAN_DURATION: f64 = 1.0;

/// The models of the speed scan, the reference first.
pub const SCAN_MODELS: [Model; 4] = [
    Model::GeometricallyExact,
    Model::Linear,
    Model::Stiffened,
    Model::Paper,
];

/// Simulated time of the paper-scenario runs with `--quick` (all but the mesh study's), s.
pub const QUICK_DURATION: f64 = 2.0;

/// Modes per eigenproblem in the modal table.
pub const MODE_COUNT: usize = 5;

/// One row of Table 1.
pub struct Table1Entry {
    /// Number of elements.
    pub elements: usize,
    /// Printed q̇1⁺ (rad/s) and q̇6⁺ (m/s).
    pub printed: (&'static str, &'static str),
    /// Our FE solution.
    pub ours: Outcome,
    /// The exact FE solution (rational arithmetic), (q̇1⁺, q̇6⁺).
    pub exact: (f64, f64),
}

/// Exact and FE frequencies of one eigenproblem, Hz.
pub struct ModeTable {
    /// Continuous (exact) frequencies.
    pub exact: Vec<f64>,
    /// FE frequencies.
    pub fe: Vec<f64>,
}

/// The modal analysis of the arm after the capture.
pub struct Modal {
    /// The beam (tip mass m_e + m_ob).
    pub beam: ModalBeam,
    /// FE elements.
    pub elements: usize,
    /// Joint locked.
    pub locked: ModeTable,
    /// Joint free.
    pub free: ModeTable,
}

/// A finite-motion run and its wall time.
pub struct Run {
    /// Legend and table label.
    pub label: String,
    /// The samples and summary.
    pub run: SimulationRun,
    /// Wall time of the `simulate` call (run in parallel with others), s.
    pub wall: f64,
}

/// The finite motion of the paper scenario on successively finer meshes, for each
/// initial state, with the exact propagator.
pub struct MeshStudy {
    /// Element counts, increasing.
    pub counts: Vec<usize>,
    /// Simulated time, s (the scenario's, also with `--quick`).
    pub duration: f64,
    /// The linear model with the exact propagator: per initial state (in
    /// [`MESH_INITIAL_STATES`] order), one run per count.
    pub runs: Vec<(InitialState, Vec<Run>)>,
    /// The stiffened model with RADAU5: per initial state (in [`MESH_STIFFENED_STATES`]
    /// order), one run per count.
    pub stiffened: Vec<(InitialState, Vec<Run>)>,
}

impl MeshStudy {
    /// Every run of the study, the linear model's first.
    pub fn all_runs(&self) -> impl Iterator<Item = &Run> {
        self.runs
            .iter()
            .chain(&self.stiffened)
            .flat_map(|(_, runs)| runs)
    }
}

/// The wall strike on successively finer meshes.
pub struct WallStudy {
    /// Element counts, increasing.
    pub counts: Vec<usize>,
    /// Simulated time, s.
    pub duration: f64,
    /// One run per count, in order.
    pub runs: Vec<Run>,
}

/// The re-contact scenario on successively finer meshes, and its variant with restitution
/// [`RECONTACT_RESTITUTION`].
pub struct RecontactStudy {
    /// Element counts, increasing.
    pub counts: Vec<usize>,
    /// Simulated time, s.
    pub duration: f64,
    /// One run per count, in order (the scenario's restitution).
    pub runs: Vec<Run>,
    /// The variant's restitution e (−).
    pub restitution: f64,
    /// The variant on the first count (None when the scenario's event is no collision
    /// with a free object, or already has that restitution).
    pub variant: Option<Run>,
}

/// The impulsive event, solved four ways.
pub struct Events {
    /// Continuous (Eq. 26), no detachment.
    pub continuous: Outcome,
    /// FE with the scenario's elements, no detachment.
    pub fe: Outcome,
    /// Continuous with the detachment impulse (Eq. 27).
    pub continuous_detached: Outcome,
    /// FE with the detachment impulse.
    pub fe_detached: Outcome,
}

/// Everything in the report.
pub struct Results {
    /// The paper scenario.
    pub scenario: Scenario,
    /// The spin-up benchmark scenario.
    pub kane: Scenario,
    /// The wall-strike scenario.
    pub wall_strike: Scenario,
    /// Whether the simulations were shortened.
    pub quick: bool,
    /// Simulated time of the paper-scenario runs, s.
    pub duration: f64,
    /// Table 1.
    pub table1: Vec<Table1Entry>,
    /// The convergence study over [`CONVERGENCE_COUNTS`].
    pub convergence: ConvergenceStudy,
    /// Modes after the capture.
    pub modal: Modal,
    /// The event's outcomes.
    pub events: Events,
    /// Variants (a)–(d) of the finite motion.
    pub variants: Vec<Run>,
    /// The paper and stiffened models on the default scenario (linear is variant (a); the
    /// geometrically exact link, which takes the damping's stiffness part only, is compared
    /// in the speed scan, where every model does).
    pub models: Vec<Run>,
    /// The speed scan: per [`SCAN_SPEEDS`] entry, the runs of [`SCAN_MODELS`] in order.
    pub scan: Vec<Vec<Run>>,
    /// The finite motion over [`MESH_COUNTS`] for each initial state.
    pub mesh: MeshStudy,
    /// The wall strike over [`WALL_COUNTS`].
    pub walls: WallStudy,
    /// The re-contact scenario.
    pub recontact_scenario: Scenario,
    /// The re-contact study over [`RECONTACT_COUNTS`].
    pub recontact: RecontactStudy,
    /// The spin-up benchmark: paper, stiffened and geometrically exact models.
    pub kane_runs: Vec<Run>,
    /// First cantilever frequency of the benchmark's beam, rad/s.
    pub kane_first_frequency: f64,
    /// Wall time of all the computations, s.
    pub compute_wall: f64,
    /// Threads of the pool.
    pub threads: usize,
}

impl Results {
    /// The default run, variant (a).
    pub fn default_run(&self) -> &Run {
        &self.variants[0]
    }
}

/// One finite-motion job.
struct Job {
    label: String,
    problem: ImpulseProblem,
    elements: usize,
    motion: FiniteMotion,
}

impl Job {
    fn run(self) -> Result<Run> {
        let started = Instant::now();
        let run = simulate(&self.problem, self.elements, &self.motion, &mut |_| {})
            .map_err(|e| anyhow!("simulation \"{}\": {e}", self.label))?;
        Ok(Run {
            label: self.label,
            run,
            wall: started.elapsed().as_secs_f64(),
        })
    }
}

/// The motion `motion` with `model`, for the model comparisons: the nonlinear models
/// cannot be propagated exactly (where the scenario asks for "exact" they take what
/// "auto" gives them, RADAU5), and the geometrically exact link takes only the stiffness
/// (strain-rate) part of the Rayleigh damping.
fn with_model(motion: &FiniteMotion, model: Model) -> FiniteMotion {
    let mut m = *motion;
    m.settings.model = model;
    if m.propagation().is_err() {
        m.settings.integrator = Integrator::Auto;
    }
    if model == Model::GeometricallyExact {
        if let Some(d) = m.damping.as_mut() {
            d.mass_coefficient = 0.0;
        }
        // The explicit integrators follow its axial modes: the stiff one does not.
        if matches!(
            m.settings.integrator,
            Integrator::Dop853 | Integrator::Dopri5
        ) {
            m.settings.integrator = Integrator::Radau5;
        }
    }
    m
}

/// The speed scan's jobs: the scenario's capture at each of [`SCAN_SPEEDS`] (the object's
/// approach direction kept), no friction, the damping's stiffness part only (the same for
/// every model), [`SCAN_DURATION`] s, each of [`SCAN_MODELS`].
fn scan_jobs(s: &Scenario) -> Vec<Job> {
    let v = s.problem.object.velocity;
    let speed = v[0].hypot(v[1]);
    let dir = if speed > 0.0 {
        [v[0] / speed, v[1] / speed]
    } else {
        [0.0, -1.0]
    };
    let mut motion = s.motion;
    motion.friction = None;
    if let Some(d) = motion.damping.as_mut() {
        d.mass_coefficient = 0.0;
    }
    motion.settings.duration = SCAN_DURATION.min(motion.settings.duration);
    let mut jobs = Vec::new();
    for speed in SCAN_SPEEDS {
        let mut problem = s.problem.clone();
        problem.object.velocity = [dir[0] * speed, dir[1] * speed];
        for model in SCAN_MODELS {
            jobs.push(Job {
                label: format!("{} at {speed} m/s", model.name()),
                problem: problem.clone(),
                elements: s.elements,
                motion: with_model(&motion, model),
            });
        }
    }
    jobs
}

/// The finite-motion jobs: variants (a)–(d), then the models, then the benchmark.
fn jobs(s: &Scenario, kane: &Scenario, duration: f64) -> (Vec<Job>, usize, usize) {
    let mut motion = s.motion;
    motion.settings.duration = duration;
    let job = |label: &str, problem: ImpulseProblem, motion: FiniteMotion| Job {
        label: label.to_string(),
        problem,
        elements: s.elements,
        motion,
    };
    let mut no_friction = motion;
    no_friction.friction = None;
    let mut no_damping = motion;
    no_damping.damping = None;
    let mut detached = s.problem.clone();
    detached.event.detachment = Some(DETACHMENT);
    let for_model = |model: Model| with_model(&motion, model);
    let variants = vec![
        job("(a) default: friction + damping", s.problem.clone(), motion),
        job("(b) no friction", s.problem.clone(), no_friction),
        job("(c) no damping", s.problem.clone(), no_damping),
        job("(d) detachment impulse, μ = 0.05", detached, motion),
    ];
    let models = vec![
        job("paper (Eq. 15)", s.problem.clone(), for_model(Model::Paper)),
        job("stiffened", s.problem.clone(), for_model(Model::Stiffened)),
    ];
    // The benchmark always runs its whole 20 s: the divergence needs the spin rate to
    // pass the first cantilever frequency, about 10 s into the spin-up.
    let kane_job = |label: &str, model: Model| {
        let m = with_model(&kane.motion, model);
        Job {
            label: label.to_string(),
            problem: kane.problem.clone(),
            elements: kane.elements,
            motion: m,
        }
    };
    let benchmark = vec![
        kane_job("paper (Eq. 15)", Model::Paper),
        kane_job("stiffened", Model::Stiffened),
        kane_job("geometrically_exact", Model::GeometricallyExact),
    ];
    let (nv, nm) = (variants.len(), models.len());
    let mut all = variants;
    all.extend(models);
    all.extend(benchmark);
    (all, nv, nm)
}

/// The mesh-study jobs, the largest meshes first (they take longest; at each count the
/// stiffened model's RADAU5 runs before the linear model's exact ones), each tagged with
/// its series: `k` < [`MESH_INITIAL_STATES`]`.len()` the linear model's initial state
/// `k`, then the stiffened model's [`MESH_STIFFENED_STATES`]. Also the counts.
///
/// The study runs the scenario's whole duration also with `--quick`: the joint comes to
/// rest after the quick runs' end, and the exact propagator (linear) and RADAU5, whose
/// step count does not grow with N (stiffened), make the coarse meshes of the quick
/// study cheap.
fn mesh_jobs(s: &Scenario, quick: bool) -> (Vec<(usize, Job)>, Vec<usize>) {
    let counts: Vec<usize> = if quick {
        MESH_COUNTS[..QUICK_MESH_COUNTS].to_vec()
    } else {
        MESH_COUNTS.to_vec()
    };
    let mut jobs = Vec::new();
    let linear = MESH_INITIAL_STATES.len();
    for &elements in counts.iter().rev() {
        for (k, &initial_state) in MESH_STIFFENED_STATES.iter().enumerate() {
            let mut motion = s.motion;
            motion.settings.model = Model::Stiffened;
            motion.settings.integrator = Integrator::Radau5;
            motion.settings.initial_state = initial_state;
            jobs.push((
                linear + k,
                Job {
                    label: format!(
                        "stiffened, {}, N = {elements}",
                        initial_state_name(initial_state)
                    ),
                    problem: s.problem.clone(),
                    elements,
                    motion,
                },
            ));
        }
        for (k, &initial_state) in MESH_INITIAL_STATES.iter().enumerate() {
            let mut motion = s.motion;
            motion.settings.integrator = Integrator::Exact;
            motion.settings.initial_state = initial_state;
            jobs.push((
                k,
                Job {
                    label: format!("{}, N = {elements}", initial_state_name(initial_state)),
                    problem: s.problem.clone(),
                    elements,
                    motion,
                },
            ));
        }
    }
    (jobs, counts)
}

/// The scenario-file name of an initial state.
pub fn initial_state_name(state: InitialState) -> &'static str {
    match state {
        InitialState::Continuous => "continuous",
        InitialState::FiniteElement => "finite_element",
        InitialState::Projected => "projected",
    }
}

/// Runs the mesh study in parallel.
fn mesh(s: &Scenario, quick: bool) -> Result<MeshStudy> {
    let (jobs, counts) = mesh_jobs(s, quick);
    let done = jobs
        .into_par_iter()
        .map(|(k, job)| Ok((k, job.run()?)))
        .collect::<Result<Vec<_>>>()?;
    let mut runs: Vec<(InitialState, Vec<Run>)> = MESH_INITIAL_STATES
        .iter()
        .chain(&MESH_STIFFENED_STATES)
        .map(|&state| (state, Vec::new()))
        .collect();
    for (k, run) in done {
        runs[k].1.push(run);
    }
    for (_, row) in &mut runs {
        row.sort_by_key(|run| run.run.summary.elements);
    }
    let stiffened = runs.split_off(MESH_INITIAL_STATES.len());
    Ok(MeshStudy {
        counts,
        duration: s.motion.settings.duration,
        runs,
        stiffened,
    })
}

/// The wall strike over [`WALL_DURATION`] s on each of [`WALL_COUNTS`] (with `--quick`
/// the first [`QUICK_WALL_COUNTS`]), in parallel, the largest mesh first (it takes
/// longest: RADAU5's work grows with N).
fn walls(s: &Scenario, quick: bool) -> Result<WallStudy> {
    let counts: Vec<usize> = if quick {
        WALL_COUNTS[..QUICK_WALL_COUNTS].to_vec()
    } else {
        WALL_COUNTS.to_vec()
    };
    let mut motion = s.motion;
    motion.settings.duration = WALL_DURATION.min(motion.settings.duration);
    let mut runs = counts
        .iter()
        .rev()
        .map(|&elements| Job {
            label: format!("wall strike, N = {elements}"),
            problem: s.problem.clone(),
            elements,
            motion,
        })
        .collect::<Vec<_>>()
        .into_par_iter()
        .map(Job::run)
        .collect::<Result<Vec<_>>>()?;
    runs.sort_by_key(|run| run.run.summary.elements);
    Ok(WallStudy {
        counts,
        duration: motion.settings.duration,
        runs,
    })
}

/// The scenario `s` with restitution `e` at its collision and in its re-contacts (None
/// when its event is no collision with a free object, or already has that restitution).
fn with_restitution(s: &Scenario, e: f64) -> Option<(ImpulseProblem, FiniteMotion)> {
    let Contact::Collision {
        restitution,
        tangential,
    } = s.problem.event.contact
    else {
        return None;
    };
    let mut contact = s.motion.object_contact?;
    // (Exact comparison: the same value read from the file is no variant.)
    if restitution.to_bits() == e.to_bits() || !contact.active() {
        return None;
    }
    let mut problem = s.problem.clone();
    problem.event.contact = Contact::Collision {
        restitution: e,
        tangential,
    };
    contact.restitution = e;
    let mut motion = s.motion;
    motion.object_contact = Some(contact);
    Some((problem, motion))
}

/// The re-contact scenario over [`RECONTACT_DURATION`] s on each of [`RECONTACT_COUNTS`]
/// (with `--quick` the first [`QUICK_RECONTACT_COUNTS`]) with the scenario's integrator,
/// and its variant with restitution [`RECONTACT_RESTITUTION`] on the first count, in
/// parallel, the largest mesh first (DOP853's work grows about as N³).
fn recontact(s: &Scenario, quick: bool) -> Result<RecontactStudy> {
    let counts: Vec<usize> = if quick {
        RECONTACT_COUNTS[..QUICK_RECONTACT_COUNTS].to_vec()
    } else {
        RECONTACT_COUNTS.to_vec()
    };
    let mut motion = s.motion;
    motion.settings.duration = RECONTACT_DURATION.min(motion.settings.duration);
    let mut jobs: Vec<(bool, Job)> = counts
        .iter()
        .rev()
        .map(|&elements| {
            (
                false,
                Job {
                    label: format!("re-contact, N = {elements}"),
                    problem: s.problem.clone(),
                    elements,
                    // Every mode: a truncated basis (the default beyond 20 elements) lacks
                    // the high modes that make the sub-impacts' fine structure.
                    motion: FiniteMotion {
                        settings: SimulationSettings {
                            modes: Some(2 * elements + 1),
                            ..motion.settings
                        },
                        ..motion
                    },
                },
            )
        })
        .collect();
    if let (Some(&elements), Some((problem, mut variant))) =
        (counts.first(), with_restitution(s, RECONTACT_RESTITUTION))
    {
        variant.settings.duration = motion.settings.duration;
        jobs.push((
            true,
            Job {
                label: format!("re-contact, e = {RECONTACT_RESTITUTION}, N = {elements}"),
                problem,
                elements,
                motion: variant,
            },
        ));
    }
    let done = jobs
        .into_par_iter()
        .map(|(is_variant, job)| Ok((is_variant, job.run()?)))
        .collect::<Result<Vec<_>>>()?;
    let mut runs = Vec::new();
    let mut variant = None;
    for (is_variant, run) in done {
        if is_variant {
            variant = Some(run);
        } else {
            runs.push(run);
        }
    }
    runs.sort_by_key(|run| run.run.summary.elements);
    Ok(RecontactStudy {
        counts,
        duration: motion.settings.duration,
        runs,
        restitution: RECONTACT_RESTITUTION,
        variant,
    })
}

/// Table 1 with our FE solution and the exact one.
fn table1(problem: &ImpulseProblem) -> Result<Vec<Table1Entry>> {
    TABLE_1
        .par_iter()
        .map(|row| {
            let ours = solve_fe(problem, row.elements)
                .with_context(|| format!("FE solution with {} elements", row.elements))?
                .outcome;
            Ok(Table1Entry {
                elements: row.elements,
                printed: (row.joint_rate, row.tip_rate),
                ours,
                exact: exact_fe_capture_f64(row.elements),
            })
        })
        .collect()
}

/// The modes of the arm carrying end effector and object.
fn modal(s: &Scenario) -> Result<Modal> {
    let arm = &s.problem.arm;
    let object = s
        .problem
        .object
        .mass()
        .context("the paper scenario's object has a mass")?;
    let beam = ModalBeam::of_arm(arm, arm.tip_mass + object);
    let table = |root: Root, problem: FeProblem| -> Result<ModeTable> {
        Ok(ModeTable {
            exact: natural_frequencies(&beam, root, MODE_COUNT)
                .with_context(|| format!("exact {root:?} frequencies"))?,
            fe: fe_modes(&beam, problem, s.elements, MODE_COUNT)
                .with_context(|| format!("FE {root:?} frequencies"))?
                .frequencies_hz(),
        })
    };
    let (locked, free) = rayon::join(
        || table(Root::Locked, FeProblem::Locked),
        || table(Root::Free, FeProblem::Free),
    );
    Ok(Modal {
        beam,
        elements: s.elements,
        locked: locked?,
        free: free?,
    })
}

/// The event with and without the detachment impulse.
fn events(s: &Scenario) -> Result<Events> {
    let p = &s.problem;
    let mut detached = p.clone();
    detached.event.detachment = Some(DETACHMENT);
    Ok(Events {
        continuous: solve_continuous(p)?.outcome,
        fe: solve_fe(p, s.elements)?.outcome,
        continuous_detached: solve_continuous(&detached)?.outcome,
        fe_detached: solve_fe(&detached, s.elements)?.outcome,
    })
}

/// Computes everything, in parallel.
pub fn all(quick: bool) -> Result<Results> {
    let started = Instant::now();
    let scenario = Scenario::paper();
    let kane = Scenario::from_toml_str(KANE_SCENARIO, "scenarios/kane-spin-up.toml")?;
    let wall_strike = Scenario::from_toml_str(WALL_SCENARIO, "scenarios/wall-strike.toml")?;
    let recontact_scenario =
        Scenario::from_toml_str(RECONTACT_SCENARIO, "scenarios/recontact.toml")?;
    let duration = if quick {
        QUICK_DURATION.min(scenario.motion.settings.duration)
    } else {
        scenario.motion.settings.duration
    };
    let (mut jobs, nv, nm) = jobs(&scenario, &kane, duration);
    let nk = jobs.len() - nv - nm;
    jobs.extend(scan_jobs(&scenario));
    let ((runs, (mesh, (walls, recontacts))), (table, (convergence, (modal, events)))) =
        rayon::join(
            || {
                rayon::join(
                    || {
                        jobs.into_par_iter()
                            .map(Job::run)
                            .collect::<Result<Vec<_>>>()
                    },
                    || {
                        rayon::join(
                            || mesh(&scenario, quick),
                            || {
                                rayon::join(
                                    || walls(&wall_strike, quick),
                                    || recontact(&recontact_scenario, quick),
                                )
                            },
                        )
                    },
                )
            },
            || {
                rayon::join(
                    || table1(&scenario.problem),
                    || {
                        rayon::join(
                            || {
                                study(&scenario.problem, &CONVERGENCE_COUNTS)
                                    .context("convergence study")
                            },
                            || rayon::join(|| modal(&scenario), || events(&scenario)),
                        )
                    },
                )
            },
        );
    let arm = &kane.problem.arm;
    let cantilever = ModalBeam::of_arm(arm, arm.tip_mass);
    let kane_first_frequency = std::f64::consts::TAU
        * natural_frequencies(&cantilever, Root::Locked, 1).context("benchmark frequency")?[0];
    let mut runs = runs?;
    let scan_runs = runs.split_off(nv + nm + nk);
    let mut scan = Vec::new();
    let mut rest = scan_runs.into_iter();
    loop {
        let chunk: Vec<Run> = rest.by_ref().take(SCAN_MODELS.len()).collect();
        if chunk.is_empty() {
            break;
        }
        scan.push(chunk);
    }
    let kane_runs = runs.split_off(nv + nm);
    let models = runs.split_off(nv);
    Ok(Results {
        scenario,
        kane,
        wall_strike,
        quick,
        duration,
        table1: table?,
        convergence: convergence?,
        modal: modal?,
        events: events.context("impulsive event")?,
        variants: runs,
        models,
        scan,
        mesh: mesh.context("mesh study of the finite motion")?,
        walls: walls.context("wall strike")?,
        recontact_scenario,
        recontact: recontacts.context("re-contact")?,
        kane_runs,
        kane_first_frequency,
        compute_wall: started.elapsed().as_secs_f64(),
        threads: rayon::current_num_threads(),
    })
}

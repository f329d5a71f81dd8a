//! Prints, as one JSON object, the state (q, v) from which `flexarm simulate` starts the
//! finite motion after the scenario's event, for an external reference model
//! (`tools/reference/exudyn_link.py` builds its Exudyn ANCF model from it).
//!
//! ```text
//! cargo run --release -p flexarm --example initial_state -- SCENARIO \
//!     [--elements N] [--velocity VX,VY] [--initial-state projected|continuous|finite_element]
//! ```
//!
//! * `--elements N` overrides `discretization.elements`;
//! * `--velocity VX,VY` overrides `[object] velocity` (m/s, inertial, before the event);
//! * `--initial-state` overrides `[simulation] initial_state`.
//!
//! Output keys: `q`, `v` (n = 2N + 1 entries each, the library's layout of
//! [`flexarm::beam::Mesh`]: index 0 the hub angle q1 (rate), then for node j = 1..N the
//! elastic deflection w_j at index 2j − 1 and the elastic slope w'_j at index 2j, in the
//! hub-fixed frame), `node_x` (x_j of nodes 0..N, m), `elements`, `initial_state`,
//! `object_velocity`, and the scenario's `arm`, `object`, `event` and `hub` as the
//! library serializes them. The post-event tip mass (a captured object joins the tip
//! mass) is `arm.tip_mass` plus the object's mass for a capture.

use flexarm::beam::Mesh;
use flexarm::dynamics::{InitialState, initial_state};
use flexarm::scenario::Scenario;
use std::path::PathBuf;
use std::process::ExitCode;

fn usage() -> ExitCode {
    eprintln!(
        "usage: initial_state SCENARIO [--elements N] [--velocity VX,VY] \
         [--initial-state projected|continuous|finite_element]"
    );
    ExitCode::from(2)
}

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let mut path: Option<PathBuf> = None;
    let mut elements: Option<usize> = None;
    let mut velocity: Option<[f64; 2]> = None;
    let mut start: Option<InitialState> = None;
    while let Some(a) = args.next() {
        match a.as_str() {
            "--elements" => match args.next().and_then(|s| s.parse().ok()) {
                Some(n) if n >= 1 => elements = Some(n),
                _ => return usage(),
            },
            "--velocity" => {
                let parsed: Option<Vec<f64>> = args
                    .next()
                    .map(|s| s.split(',').map(|x| x.trim().parse().ok()).collect())
                    .and_then(|v: Option<Vec<f64>>| v);
                match parsed.as_deref() {
                    Some([x, y]) => velocity = Some([*x, *y]),
                    _ => return usage(),
                }
            }
            "--initial-state" => {
                start = match args.next().as_deref() {
                    Some("projected") => Some(InitialState::Projected),
                    Some("continuous") => Some(InitialState::Continuous),
                    Some("finite_element") => Some(InitialState::FiniteElement),
                    _ => return usage(),
                }
            }
            "-h" | "--help" => {
                usage();
                return ExitCode::SUCCESS;
            }
            _ if path.is_none() && !a.starts_with("--") => path = Some(PathBuf::from(a)),
            _ => return usage(),
        }
    }
    let Some(path) = path else { return usage() };
    let mut scenario = match Scenario::from_path(&path) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("initial_state: {e}");
            return ExitCode::from(2);
        }
    };
    if let Some(v) = velocity {
        scenario.problem.object.velocity = v;
    }
    if let Some(s) = start {
        scenario.motion.settings.initial_state = s;
    }
    let n = elements.unwrap_or(scenario.elements);
    let (q, v) = match initial_state(&scenario.problem, n, &scenario.motion) {
        Ok(x) => x,
        Err(e) => {
            eprintln!("initial_state: {e}");
            return ExitCode::from(1);
        }
    };
    let mesh = Mesh::new(scenario.problem.arm.length, n);
    let node_x: Vec<f64> = (0..=n).map(|j| mesh.node_x(j)).collect();
    let out = serde_json::json!({
        "scenario": path.display().to_string(),
        "elements": n,
        "initial_state": scenario.motion.settings.initial_state,
        "object_velocity": scenario.problem.object.velocity,
        "arm": scenario.problem.arm,
        "object": scenario.problem.object,
        "event": scenario.problem.event,
        "hub": scenario.motion.hub,
        "node_x": node_x,
        "q": q,
        "v": v,
    });
    println!("{out}");
    ExitCode::SUCCESS
}

//! `flexarm simulate`: the finite motion after the event (the paper's Section 5,
//! Figs. 2–3), written to an output directory.
//!
//! Files (the result set; all or nothing, see below):
//!
//! * `trajectory.csv`: a header row, then one row per sample (the scenario's
//!   `simulation.sample_rate`, t = 0 to `simulation.duration`). Columns and units:
//!
//!   | column | unit | |
//!   |---|---|---|
//!   | `t` | s | time after the event |
//!   | `joint_angle` | rad | q1 |
//!   | `joint_rate` | rad/s | q̇1 |
//!   | `tip_deflection` | m | q6, in the rotating frame |
//!   | `tip_rate` | m/s | q̇6 |
//!   | `kinetic_energy` | J | arm, and the object after a collision |
//!   | `strain_energy` | J | link |
//!   | `angular_momentum` | kg m²/s | about the joint |
//!   | `friction_torque` | N m | on the hub (the holding torque while stuck) |
//!   | `stuck` | 0/1 | 1 while the joint is stuck |
//!   | `motor_torque` | N m | control law, or the torque driving a prescribed hub |
//!   | `root_moment` | N m | M(0) = EI w''(0) |
//!   | `tip_shear` | N | transverse force of the link on the tip mass |
//!   | `object_x`, `object_y` | m | object position (the sphere's centre), inertial |
//!   | `energy_balance` | J | E − W − E(0), zero up to integration error |
//!   | `momentum_balance` | kg m²/s | H − A − H(0), zero up to integration error |
//!   | `impacts` | – | impacts on the joint stops, the wall and the object so far (`[[stop]]`, `arm.face_half_width`; 0 without) |
//!   | `stop_torque` | N m | a joint stop's reaction on the hub while it holds the joint, plus the wall's moment about the joint while it holds the tip; 0 otherwise |
//!
//!   Numbers are printed in Rust's shortest round-trip form (plain, or with an
//!   exponent outside [1e-4, 1e15)), so they read back bit for bit.
//! * `summary.json`: the library's [`Summary`] (the method used, `integrator`: "exact",
//!   "dopri5", "dop853" or "radau5", with `integrator = "auto"` resolved; what `tolerances` meant;
//!   solver statistics, `phases` and `events`, extremes, drifts and balance errors,
//!   `failure`, `warnings`), plus `scenario`, `duration_s`, `sample_rate` and `command_wall_time_s`.
//!   Its `samples` is the number of `trajectory.csv`'s rows; `final_time`, the time
//!   reached, is that of the last row when the run completes.
//! * `tip-deflection`, `joint-angle`, `energy`, `friction` as PNG and SVG: the tip
//!   deflection (mm) over the first second (the paper's Fig. 2), the joint angle (deg)
//!   with the stuck intervals marked (Fig. 3), the energies (J) and the friction
//!   torque (N m).
//! * With joint stops (`[[stop]]`): `stop-gap` (the gaps θ_max − q1, q1 − θ_min in mrad);
//!   with a wall, `wall-gap` (the tip's gap n·(r − p) in mm); with re-contact with the
//!   object (`arm.face_half_width` > 0), `object-gap` (the object's gap e⊥·(c − r) − R to
//!   the end effector's face in mm); and, when the run has impacts, `impacts` (the impact
//!   train: the stop impulse |ι| or the normal impulse Λ_n on the wall or the object of
//!   each impact against its time on a log axis, rebounds and plastic ones per partner).
//!
//! `--integrator NAME` overrides the scenario's `simulation.integrator`; `exact` on a
//! scenario the exact propagator cannot serve (`model = "paper"` or `"stiffened"`, a
//! prescribed hub) is refused before anything is written, as a scenario file saying so is.
//!
//! When the integration stops early, everything computed up to there is still written,
//! and the command returns an [`Incomplete`] error, which `main` maps to exit status 1.
//!
//! The output directory has one writer: a second `simulate` (or any command) into it
//! while this one runs fails at once with exit status 2. The result set is written into
//! a hidden sibling directory and swapped in whole at the end ([`crate::output`]): after
//! any interruption, DIR holds the previous run's complete set or this run's. So DIR must
//! hold nothing but these files (a foreign file is refused, not replaced). Off a terminal,
//! a heartbeat line on stderr every few seconds shows a long run is alive
//! ([`crate::heartbeat`]).

use super::{apply_elements, check_elements, load_scenario};
use crate::format::num;
use crate::heartbeat::{self, Heartbeat};
use crate::output::{OutputDir, write_atomic};
use crate::plot::{Chart, Scale, Series, Style, write_png_and_svg};
use anyhow::{Result, anyhow, bail};
use clap::builder::{PossibleValuesParser, TypedValueParser};
use flexarm::dynamics::recontact;
use flexarm::dynamics::settings::{JointStop, ObjectContact, Wall};
use flexarm::dynamics::stops::ImpactRegime;
use flexarm::dynamics::walls::Tip;
use flexarm::dynamics::{Integrator, Sample, SimulationRun, SimulationSettings, Summary, simulate};
use flexarm::friction::Friction;
// A CSV cell: shortest round-trip form, an exponent for very small or large magnitudes.
use flexarm::sweep::number as csv_number;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde_json::json;
use std::fmt::{self, Write as _};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// The integration stopped before the end; the partial output was written.
#[derive(Debug, Clone, PartialEq)]
pub struct Incomplete {
    /// Time reached, s.
    pub time: f64,
    /// Why it stopped.
    pub reason: String,
    /// Samples written.
    pub samples: usize,
    /// The output directory.
    pub dir: PathBuf,
}

impl fmt::Display for Incomplete {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "integration stopped at t = {} s: {}; wrote {} samples to {}",
            short(self.time, 6),
            self.reason,
            self.samples,
            self.dir.display()
        )
    }
}

impl std::error::Error for Incomplete {}

/// The CSV columns, in order (units in the module docs).
pub const COLUMNS: [&str; 19] = Sample::COLUMNS;

/// The plots, by file stem.
pub const PLOTS: [&str; 4] = ["tip-deflection", "joint-angle", "energy", "friction"];

/// The plots of a run with stops (`[[stop]]`) or re-contact with the object, by file
/// stem: the impact train (written when the run has impacts), the gaps to the joint stops,
/// the tip's gap to the wall and the object's gap to the end effector's face (each when
/// the scenario has them).
pub const STOP_PLOTS: [&str; 4] = ["impacts", "stop-gap", "wall-gap", "object-gap"];

/// The names of the files a result set may hold (all but the stop plots for a complete
/// run without stops).
pub fn result_files() -> Vec<String> {
    let mut files = vec!["trajectory.csv".to_string(), "summary.json".to_string()];
    for stem in PLOTS.iter().chain(&STOP_PLOTS) {
        files.push(format!("{stem}.png"));
        files.push(format!("{stem}.svg"));
    }
    files
}

/// The values of `--integrator`, as in `simulation.integrator`.
pub const INTEGRATORS: [Integrator; 5] = [
    Integrator::Auto,
    Integrator::Exact,
    Integrator::Dopri5,
    Integrator::Dop853,
    Integrator::Radau5,
];

/// The parser of `--integrator NAME`: one of the [`INTEGRATORS`] by its scenario-file name.
pub fn integrator_parser() -> impl TypedValueParser<Value = Integrator> {
    PossibleValuesParser::new(INTEGRATORS.map(Integrator::name)).map(|name| {
        INTEGRATORS
            .into_iter()
            .find(|i| i.name() == name)
            .expect("clap accepts only the possible values")
    })
}

/// Runs the command.
pub fn run(
    path: Option<&Path>,
    out: &Path,
    elements: Option<usize>,
    integrator: Option<Integrator>,
    quiet: bool,
) -> Result<()> {
    let started = Instant::now();
    if let Some(n) = elements {
        check_elements(n)?;
    }
    let mut scenario = load_scenario(path)?;
    let n = apply_elements(&mut scenario, elements)?;
    if let Some(integrator) = integrator {
        scenario.motion.settings.integrator = integrator;
        if let Err(reason) = scenario.motion.propagation() {
            bail!(
                "--integrator {}: {}: {reason}",
                integrator.name(),
                scenario.source_name
            );
        }
    }
    // Fail before the integration, not after it, when the output cannot go anywhere.
    let mut dir = OutputDir::lock(out)?;
    let staging = dir.stage("simulate", &result_files())?;
    let settings = scenario.motion.settings;

    let bar = progress_bar(settings.duration, quiet);
    // The time reached, as f64 bits, for the heartbeat.
    let reached = Arc::new(AtomicU64::new(0));
    let beat = {
        let reached = Arc::clone(&reached);
        let duration = short(settings.duration, 6);
        Heartbeat::start(quiet, move |elapsed| {
            let t = f64::from_bits(reached.load(Ordering::Relaxed));
            format!(
                "flexarm simulate: running for {}, t = {} s of {duration} s reached",
                heartbeat::elapsed(elapsed),
                short(t, 6)
            )
        })
    };
    let result = simulate(&scenario.problem, n, &scenario.motion, &mut |t| {
        reached.store(t.to_bits(), Ordering::Relaxed);
        bar.set_position(millis(t));
        bar.set_message(format!("t = {t:.3} s"));
    });
    drop(beat);
    bar.finish_and_clear();
    // The library's error repeats its source in its message: print it once.
    let run = result.map_err(|e| anyhow!("{}: simulation: {e}", scenario.source_name))?;
    let s = &run.summary;

    let new = staging.path();
    let csv = trajectory_csv(&run.samples);
    write_atomic(&new.join("trajectory.csv"), csv.as_bytes())?;
    let span = Span::of(&run, settings.duration, path.is_none());
    let charts = [
        tip_chart(&run.samples, &span),
        joint_chart(&run.samples, &span),
        energy_chart(&run.samples, &span),
        friction_chart(&run.samples, &span, scenario.motion.friction),
    ];
    let mut not_plotted = Vec::new();
    for (chart, stem) in charts.into_iter().zip(PLOTS) {
        let written = match drawable(chart) {
            Some(chart) => write_png_and_svg(&chart, new, stem),
            None => Err(anyhow!("no finite values")),
        };
        if let Err(e) = written {
            // A run cut short may leave nothing drawable; a complete run must plot.
            if s.failure.is_none() {
                return Err(e);
            }
            for ext in ["png", "svg"] {
                let _ = std::fs::remove_file(new.join(format!("{stem}.{ext}")));
            }
            not_plotted.push(format!("{stem} ({e:#})"));
        }
    }
    let mut plotted: Vec<&str> = PLOTS
        .into_iter()
        .filter(|p| !not_plotted.iter().any(|n| n.starts_with(*p)))
        .collect();
    let motion = &scenario.motion;
    let object = motion.object_contact.filter(|c| c.active());
    if motion.joint_stop.is_some() || motion.wall.is_some() || object.is_some() {
        let charts = [
            impact_chart(s),
            motion
                .joint_stop
                .map(|stop| gap_chart(&run.samples, &span, stop)),
            motion.wall.map(|wall| {
                wall_gap_chart(&run.samples, &span, &wall, scenario.problem.arm.length)
            }),
            object.map(|c| object_gap_chart(&run.samples, &span, &c, scenario.problem.arm.length)),
        ];
        for (chart, stem) in charts.into_iter().zip(STOP_PLOTS) {
            if let Some(chart) = chart.and_then(drawable) {
                write_png_and_svg(&chart, new, stem)?;
                plotted.push(stem);
            }
        }
    }
    let wall = started.elapsed().as_secs_f64();
    let mut v = serde_json::to_value(s)?;
    v["scenario"] = json!(scenario.source_name);
    v["elements"] = json!(n);
    v["duration_s"] = json!(settings.duration);
    v["sample_rate"] = json!(settings.sample_rate);
    v["command_wall_time_s"] = json!(wall);
    let text = serde_json::to_string_pretty(&v)? + "\n";
    write_atomic(&new.join("summary.json"), text.as_bytes())?;
    dir.commit(staging)?;

    let written = Written {
        plotted: &plotted,
        not_plotted: &not_plotted,
    };
    print_summary(&scenario.source_name, s, &settings, wall, out, &written);
    for w in &s.warnings {
        eprintln!("warning: {w}");
    }
    match &s.failure {
        Some(f) => Err(Incomplete {
            time: f.time,
            reason: f.reason.clone(),
            samples: run.samples.len(),
            dir: out.to_path_buf(),
        }
        .into()),
        None => Ok(()),
    }
}

/// The time axes of the plots.
struct Span {
    /// End of the whole-run plots, s: the duration, or where a failed run stopped.
    end: f64,
    /// End of the tip-deflection plot, s: the first second, at most `end`.
    tip: f64,
    /// Title suffix: where a failed run stopped (empty otherwise).
    note: String,
    /// Whether this is the paper's experiment (its figures are cited).
    paper: bool,
}

impl Span {
    fn of(run: &SimulationRun, duration: f64, paper: bool) -> Self {
        let (end, note) = match &run.summary.failure {
            Some(f) => {
                let reached = run.samples.last().map_or(0.0, |s| s.t).max(f.time);
                let end = if reached > 0.0 { reached } else { duration };
                (end, format!(" (stopped at t = {} s)", short(f.time, 4)))
            }
            None => (duration, String::new()),
        };
        Self {
            end,
            tip: end.min(1.0),
            note,
            paper,
        }
    }

    fn title(&self, text: &str, figure: &str) -> String {
        let figure = if self.paper {
            format!(" (paper's Fig. {figure})")
        } else {
            String::new()
        };
        format!("{text}{figure}{}", self.note)
    }
}

/// A curve through the samples; with markers when there are few of them (a run
/// stopped early), so that even a single sample shows.
fn curve(label: &str, points: impl IntoIterator<Item = (f64, f64)>) -> Series {
    let points: Vec<(f64, f64)> = points.into_iter().collect();
    let style = if points.len() < 50 {
        Style::LineMarkers
    } else {
        Style::Line
    };
    Series::new(label, points, style)
}

/// The chart without its series that have no finite point; None if none is left.
fn drawable(mut chart: Chart) -> Option<Chart> {
    chart
        .series
        .retain(|s| s.points.iter().any(|(x, y)| x.is_finite() && y.is_finite()));
    (!chart.series.is_empty()).then_some(chart)
}

/// A number with `digits` significant digits, without trailing zeros.
fn short(x: f64, digits: usize) -> String {
    let s = num(x, digits);
    if s.contains('.') && !s.contains('e') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

fn millis(t: f64) -> u64 {
    if t.is_finite() && t > 0.0 {
        (t * 1e3).round() as u64
    } else {
        0
    }
}

/// A bar over simulated time on stderr; hidden when stderr is not a terminal or with
/// `--quiet`. The library reports the time reached at each joint-mode switch and at
/// the end, so the bar moves in jumps; the spinner and clock show it is working.
fn progress_bar(duration: f64, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(millis(duration)), ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template(&format!(
        "{{spinner}} simulating [{{elapsed}}] {{wide_bar}} {{msg}} of {} s",
        short(duration, 6)
    )) {
        bar.set_style(style);
    }
    bar.set_message("t = 0.000 s");
    bar.enable_steady_tick(Duration::from_millis(100));
    bar
}

/// The trajectory as CSV text.
fn trajectory_csv(samples: &[Sample]) -> String {
    let mut out = String::with_capacity(200 * (samples.len() + 1));
    out.push_str(&COLUMNS.join(","));
    out.push('\n');
    for s in samples {
        let numbers = s.numbers();
        let (before, after) = numbers.split_at(Sample::STUCK_COLUMN);
        let cells: Vec<String> = before
            .iter()
            .map(|&x| csv_number(x))
            .chain(std::iter::once(u8::from(s.stuck).to_string()))
            .chain(after.iter().map(|&x| csv_number(x)))
            .collect();
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

/// Tip deflection (mm) over the first second: the paper's Fig. 2.
fn tip_chart(samples: &[Sample], span: &Span) -> Chart {
    let slack = 1e-9 * span.tip.max(1.0);
    let points = samples
        .iter()
        .take_while(|s| s.t <= span.tip + slack)
        .map(|s| (s.t, 1e3 * s.tip_deflection));
    let what = if span.tip >= 1.0 {
        "first second".to_string()
    } else {
        format!("first {} s", short(span.tip, 4))
    };
    Chart::new(
        span.title(&format!("Tip deflection, {what} after the event"), "2"),
        "time t (s)",
        "tip deflection q₆ (mm)",
    )
    .with_series(curve("tip deflection q₆", points))
    .with_x_range(0.0, span.tip)
}

/// Joint angle (deg) over the run, the stuck samples drawn over it: the paper's Fig. 3.
fn joint_chart(samples: &[Sample], span: &Span) -> Chart {
    let deg = |s: &Sample| s.joint_angle.to_degrees();
    let all = samples.iter().map(|s| (s.t, deg(s)));
    // NaN between the stuck intervals leaves gaps in the overlay.
    let stuck = samples
        .iter()
        .map(|s| (s.t, if s.stuck { deg(s) } else { f64::NAN }));
    let mut chart = Chart::new(
        span.title("Joint angle after the event", "3"),
        "time t (s)",
        "joint angle q₁ (deg)",
    )
    .with_series(curve("joint angle q₁", all))
    .with_x_range(0.0, span.end);
    if samples.iter().any(|s| s.stuck) {
        chart = chart.with_series(curve("joint stuck", stuck));
    }
    chart
}

/// Kinetic, strain and total energy (J) over the run.
fn energy_chart(samples: &[Sample], span: &Span) -> Chart {
    Chart::new(
        format!("Energy of the arm and object{}", span.note),
        "time t (s)",
        "energy (J)",
    )
    .with_series(curve(
        "kinetic",
        samples.iter().map(|s| (s.t, s.kinetic_energy)),
    ))
    .with_series(curve(
        "strain",
        samples.iter().map(|s| (s.t, s.strain_energy)),
    ))
    .with_series(Series::dashed(
        "total",
        samples
            .iter()
            .map(|s| (s.t, s.kinetic_energy + s.strain_energy)),
    ))
    .with_x_range(0.0, span.end)
}

/// Friction torque (N m) over the run, with the breakaway levels ± τ_s.
fn friction_chart(samples: &[Sample], span: &Span, friction: Option<Friction>) -> Chart {
    let mut chart = Chart::new(
        format!(
            "Joint friction torque (holding torque while stuck){}",
            span.note
        ),
        "time t (s)",
        "friction torque (N m)",
    )
    .with_series(curve(
        "friction torque",
        samples.iter().map(|s| (s.t, s.friction_torque)),
    ))
    .with_x_range(0.0, span.end);
    if let Some(f) = friction.filter(|f| f.static_torque > 0.0) {
        let ts = f.static_torque;
        // One series, two lines: the NaN point separates them.
        chart = chart.with_series(Series::dashed(
            "± breakaway torque",
            [
                (0.0, ts),
                (span.end, ts),
                (f64::NAN, f64::NAN),
                (0.0, -ts),
                (span.end, -ts),
            ],
        ));
    }
    chart
}

/// The impact train: |ι| (N m s) of each impact on the joint stops, and the normal impulse
/// Λ_n (N s) of each on the wall or the object, against its time, on a logarithmic axis (an
/// accumulating series is a straight line there), one series per partner and one for the
/// plastic impacts that hold; None without impacts.
fn impact_chart(s: &Summary) -> Option<Chart> {
    if s.impacts.is_empty() {
        return None;
    }
    let mut chart = Chart::new(
        format!("Impacts: {} (impulse per impact)", s.impacts.len()),
        "time t (s)",
        "impulse: stop |ι| (N m s), wall or object Λ_n (N s)",
    )
    .with_y_scale(Scale::Log10);
    let groups = [
        ("upper stop, rebound", "joint_max", ImpactRegime::Rebound),
        ("lower stop, rebound", "joint_min", ImpactRegime::Rebound),
        (
            "upper stop, held (plastic)",
            "joint_max",
            ImpactRegime::Held,
        ),
        (
            "lower stop, held (plastic)",
            "joint_min",
            ImpactRegime::Held,
        ),
    ];
    let wall = [
        ("wall, rebound", "wall", false),
        ("wall, held (plastic)", "wall", true),
        ("object, rebound", "object", false),
        ("object, held (plastic)", "object", true),
    ];
    let joint = groups
        .iter()
        .map(|&(label, partner, regime)| (label, partner, Some(regime)));
    let wall = wall
        .iter()
        .map(|&(label, partner, held)| (label, partner, held.then_some(ImpactRegime::Held)));
    for (label, partner, regime) in joint.chain(wall) {
        let points: Vec<(f64, f64)> = s
            .impacts
            .iter()
            .filter(|i| {
                i.partner == partner
                    && match (partner, regime) {
                        ("wall" | "object", None) => i.regime != ImpactRegime::Held,
                        (_, r) => Some(i.regime) == r,
                    }
            })
            .map(|i| (i.time, i.normal_impulse.abs()))
            .filter(|p| p.1 > 0.0)
            .collect();
        if !points.is_empty() {
            chart = chart.with_series(Series::markers(label, points));
        }
    }
    Some(chart)
}

/// The gaps θ_max − q1 and q1 − θ_min (mrad) over the run: zero at each impact and while
/// the joint is held.
fn gap_chart(samples: &[Sample], span: &Span, stop: JointStop) -> Chart {
    let mut chart = Chart::new(
        format!("Gaps to the joint stops{}", span.note),
        "time t (s)",
        "gap (mrad)",
    )
    .with_x_range(0.0, span.end);
    if let Some(max) = stop.max_angle {
        chart = chart.with_series(curve(
            "upper: θ_max − q₁",
            samples.iter().map(|s| (s.t, 1e3 * (max - s.joint_angle))),
        ));
    }
    if let Some(min) = stop.min_angle {
        chart = chart.with_series(curve(
            "lower: q₁ − θ_min",
            samples.iter().map(|s| (s.t, 1e3 * (s.joint_angle - min))),
        ));
    }
    chart
}

/// The tip's gap to the wall n·(r − p) (mm) over the run, r = R(q1)(l, q6): zero at each
/// impact and while the tip is held.
fn wall_gap_chart(samples: &[Sample], span: &Span, wall: &Wall, length: f64) -> Chart {
    Chart::new(
        format!("Gap of the tip to the wall{}", span.note),
        "time t (s)",
        "gap n·(r − p) (mm)",
    )
    .with_x_range(0.0, span.end)
    .with_series(curve(
        "tip",
        samples.iter().map(|s| {
            let gap = Tip::new(length, s.joint_angle, s.tip_deflection).gap(wall);
            (s.t, 1e3 * gap)
        }),
    ))
}

/// The object's gap to the end effector's face e⊥·(c − r) − R (mm) over the run
/// (`dynamics::recontact`): zero at each impact and while the object is held.
fn object_gap_chart(
    samples: &[Sample],
    span: &Span,
    contact: &ObjectContact,
    length: f64,
) -> Chart {
    Chart::new(
        format!("Gap of the object to the end effector's face{}", span.note),
        "time t (s)",
        "gap e⊥·(c − r) − R (mm)",
    )
    .with_x_range(0.0, span.end)
    .with_series(curve(
        "object",
        samples.iter().map(|s| {
            let tip = Tip::new(length, s.joint_angle, s.tip_deflection);
            (s.t, 1e3 * recontact::gap(&tip, contact, s.object_position))
        }),
    ))
}

/// The work of the run: phases and events of the exact propagator, or the steps and
/// right-hand-side evaluations of an explicit integrator.
fn solver_line(s: &Summary) -> String {
    if s.integrator == "exact" {
        let modes = s
            .modes
            .map_or(String::new(), |m| format!(", lowest {m} modes kept"));
        format!(
            "exact propagation: {} phases, {} events, {} stick/slip switches{modes}",
            s.phases, s.events, s.stick_slip_switches
        )
    } else if s.integrator == "radau5" {
        format!(
            "radau5: {} accepted steps, {} rejected, {} RHS evaluations, {} Jacobians, {} factorizations, {} stick/slip switches",
            s.accepted_steps,
            s.rejected_steps,
            s.rhs_evaluations,
            s.jacobian_evaluations,
            s.factorizations,
            s.stick_slip_switches
        )
    } else {
        format!(
            "{} accepted steps, {} rejected, {} RHS evaluations, {} stick/slip switches",
            s.accepted_steps, s.rejected_steps, s.rhs_evaluations, s.stick_slip_switches
        )
    }
}

/// The plots of a result set: written (by stem), and not plotted (with why).
struct Written<'a> {
    plotted: &'a [&'a str],
    not_plotted: &'a [String],
}

fn print_summary(
    source: &str,
    s: &Summary,
    settings: &SimulationSettings,
    wall: f64,
    out: &Path,
    written: &Written<'_>,
) {
    let model = serde_json::to_value(s.model)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default();
    let mut text = String::new();
    let _ = writeln!(
        text,
        "Finite motion of {source}: {} elements, {model} model, {}, {} s at {} samples/s",
        s.elements,
        s.integrator,
        short(settings.duration, 6),
        short(settings.sample_rate, 6)
    );
    let rows = [
        (
            "final joint angle",
            format!(
                "{} rad ({}°) at t = {} s",
                num(s.final_joint_angle, 6),
                num(s.final_joint_angle.to_degrees(), 5),
                short(s.final_time, 6)
            ),
        ),
        (
            "peak tip deflection",
            format!(
                "{} mm (between the samples; {} mm at them)",
                num(1e3 * s.peak_tip_deflection, 5),
                num(1e3 * s.peak_tip_deflection_sampled, 5)
            ),
        ),
        (
            "settle time",
            match s.settle_time {
                Some(t) => format!("{} s (the joint stays stuck from then on)", num(t, 5)),
                None => "– (the joint is not stuck at the end)".into(),
            },
        ),
        ("solver", solver_line(s)),
        (
            "energy balance error",
            format!(
                "{} (relative; momentum {})",
                num(s.energy_balance_error, 3),
                num(s.momentum_balance_error, 3)
            ),
        ),
        (
            "wall time",
            format!(
                "{} s ({} s integrating)",
                num(wall, 3),
                num(s.wall_time_s, 3)
            ),
        ),
    ];
    for (k, v) in rows {
        let _ = writeln!(text, "  {k:<21}{v}");
    }
    if let Some(last) = s.impacts.last() {
        let energy: f64 = s.impacts.iter().map(|i| i.energy_lost).sum();
        let _ = writeln!(
            text,
            "  {:<21}{} on the {}, the last at t = {} s ({} J dissipated); {}",
            "impacts",
            s.impacts.len(),
            match (
                s.impacts.iter().any(|i| i.partner == "object"),
                s.impacts.iter().any(|i| i.partner != "object"),
            ) {
                (true, true) => "stops and the object",
                (true, false) => "object",
                _ => "stops",
            },
            num(last.time, 6),
            num(energy, 3),
            match (s.held_from, s.tip_held_from, s.object_held_from) {
                (Some(t), _, _) => format!("held at the stop from t = {} s", num(t, 6)),
                (None, Some(t), _) => format!("the tip held on the wall from t = {} s", num(t, 6)),
                (None, None, Some(t)) => format!(
                    "the object held on the end effector's face from t = {} s",
                    num(t, 6)
                ),
                (None, None, None) => "not held at the end".into(),
            }
        );
    }
    if let Some(f) = &s.failure {
        let _ = writeln!(
            text,
            "  {:<21}at t = {} s: {}",
            "stopped early",
            short(f.time, 6),
            f.reason
        );
    }
    let mut files = vec!["trajectory.csv".to_string()];
    files.extend(written.plotted.iter().map(|p| format!("{p}.png/.svg")));
    files.push("summary.json".into());
    let _ = writeln!(
        text,
        "  {:<21}{}: {}",
        "wrote",
        out.display(),
        files.join(", ")
    );
    for n in written.not_plotted {
        let _ = writeln!(text, "  {:<21}{n}", "not plotted");
    }
    print!("{text}");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_numbers_round_trip() {
        for x in [
            0.0,
            -0.0,
            1.0,
            -0.123456789012345,
            1e-300,
            -3.5e-7,
            2.5e20,
            1e-5,
            f64::MIN_POSITIVE,
            f64::MAX,
            std::f64::consts::PI,
        ] {
            let text = csv_number(x);
            assert_eq!(
                text.parse::<f64>().unwrap().to_bits(),
                x.to_bits(),
                "{text}"
            );
            assert!(text.len() < 26, "{text}");
        }
    }

    #[test]
    fn the_solver_line_gives_the_work_of_the_method_used() {
        let mut scenario = flexarm::scenario::Scenario::paper();
        scenario.motion.settings.duration = 0.01;
        scenario.motion.settings.integrator = Integrator::Dop853;
        let mut s = simulate(&scenario.problem, 2, &scenario.motion, &mut |_| {})
            .unwrap()
            .summary;
        assert_eq!(s.integrator, "dop853");
        assert_eq!(
            solver_line(&s),
            format!(
                "{} accepted steps, {} rejected, {} RHS evaluations, {} stick/slip switches",
                s.accepted_steps, s.rejected_steps, s.rhs_evaluations, s.stick_slip_switches
            )
        );
        (s.integrator, s.phases, s.events, s.stick_slip_switches) = ("exact", 7, 6, 5);
        assert_eq!(
            solver_line(&s),
            "exact propagation: 7 phases, 6 events, 5 stick/slip switches"
        );
    }

    #[test]
    fn the_integrator_option_takes_the_scenario_names() {
        let cmd = clap::Command::new("t").arg(
            clap::Arg::new("integrator")
                .long("integrator")
                .value_parser(integrator_parser()),
        );
        for i in INTEGRATORS {
            let m = cmd
                .clone()
                .try_get_matches_from(["t", "--integrator", i.name()])
                .unwrap();
            assert_eq!(m.get_one::<Integrator>("integrator"), Some(&i));
        }
        for bad in ["rk4", "Exact", ""] {
            assert!(
                cmd.clone()
                    .try_get_matches_from(["t", "--integrator", bad])
                    .is_err(),
                "{bad}"
            );
        }
    }

    #[test]
    fn the_stop_message_says_where_why_and_what_was_written() {
        let e = Incomplete {
            time: 0.0123456789,
            reason: "step size too small".into(),
            samples: 7,
            dir: PathBuf::from("out/x"),
        };
        assert_eq!(
            e.to_string(),
            "integration stopped at t = 0.0123457 s: step size too small; wrote 7 samples to out/x"
        );
    }
}

//! `flexarm modes`: natural frequencies of the arm after the scenario's event, exact
//! (continuous beam) and finite-element side by side, with errors and observed orders;
//! optionally the spinning arm and mode-shape plots.
//!
//! The study itself (the comparisons, the JSON object) is the library's
//! [`flexarm::modes::compare`]; this module adds the tables and the plots.
//!
//! `--spin-rate Ω` is refused when the dimensionless spin λ = Ω sqrt(ρA l⁴/EI) exceeds
//! [`MAX_SPIN_PARAMETER`]: the exact rotating-beam solver's cost grows as λ² (≈ 1 s at
//! λ = 100, 25 s at λ = 1000 for five modes), and beyond λ ≈ 100 the centrifugally
//! stiffened modes are far from what a mesh of the allowed sizes resolves. `--out DIR` is
//! locked for the run like every output directory ([`crate::output`]).

use super::{apply_elements, load_scenario};
use crate::format::{num, opt, table};
use crate::plot::{Chart, Series, write_png_and_svg};
use anyhow::{Context, Result, bail};
use flexarm::dynamics::equations::Model;
use flexarm::modes::cable::{CableModes, ModeKind};
use flexarm::modes::compare::{
    Comparison, MAX_SPIN_PARAMETER, excessive_spin, study, tip_mass_after_event,
};
use flexarm::modes::{FeModes, ModalBeam, Root, mode_shape};
use std::path::{Path, PathBuf};

/// Arguments of `flexarm modes`.
#[derive(Debug, clap::Args)]
pub struct ModesArgs {
    /// Scenario file (TOML); the paper's experiment when omitted.
    scenario: Option<PathBuf>,
    /// Number of finite elements (overrides discretization.elements; at most 1000, the dense
    /// eigen-solver's limit).
    #[arg(long)]
    elements: Option<usize>,
    /// Number of modes per problem.
    #[arg(long, default_value_t = 5)]
    count: usize,
    /// Print one JSON object instead of tables.
    #[arg(long)]
    json: bool,
    /// The arm before the event: only the end effector at the tip, even after a capture.
    #[arg(long)]
    without_object: bool,
    /// Also the in-plane modes of the arm spinning steadily at OMEGA rad/s, hub driven
    /// (rotating frame, centrifugal stiffening).
    #[arg(long, value_name = "OMEGA", allow_negative_numbers = true)]
    spin_rate: Option<f64>,
    /// Write the mode-shape plots mode-shapes-locked.{png,svg} and mode-shapes-free.{png,svg}
    /// into DIR (no plots without it).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

/// One eigenproblem's rows of the text tables: mode, exact, FE, error, order.
fn rows(c: &Comparison) -> Vec<Vec<String>> {
    let fe = c.fe.frequencies_hz();
    (0..c.exact.len())
        .map(|i| {
            vec![
                (i + 1).to_string(),
                num(c.exact[i], 10),
                num(fe[i], 10),
                num(c.errors[i], 3),
                opt(c.orders[i], 3),
            ]
        })
        .collect()
}

/// Runs the command.
pub fn run(args: &ModesArgs) -> Result<()> {
    if args.count == 0 {
        bail!("--count 0: give at least one mode");
    }
    if let Some(omega) = args.spin_rate {
        if !(omega.is_finite() && omega >= 0.0) {
            bail!("--spin-rate {omega}: must be a finite, non-negative spin rate in rad/s");
        }
    }
    let mut scenario = load_scenario(args.scenario.as_deref())?;
    let n = apply_elements(&mut scenario, args.elements)?;
    let source = &scenario.source_name;
    let Some((tip_mass, carried)) = tip_mass_after_event(&scenario.problem, args.without_object)
    else {
        bail!(
            "{source}: the arm captures a fixed environment, so its tip is held after the event \
             (a boundary condition `modes` does not model); use --without-object for the free arm"
        );
    };
    let arm = &scenario.problem.arm;
    let beam = ModalBeam::of_arm(arm, tip_mass);
    if let Some(omega) = args.spin_rate {
        if let Some(lambda) = excessive_spin(&beam, omega) {
            bail!(
                "--spin-rate {omega}: the dimensionless spin λ = Ω sqrt(ρA l⁴/EI) = {} of \
                 {source} exceeds {MAX_SPIN_PARAMETER}, the most the rotating-beam solver \
                 resolves (its cost grows as λ²; at most Ω = {} rad/s for this arm)",
                num(lambda, 4),
                num(MAX_SPIN_PARAMETER * beam.frequency_scale(), 4)
            );
        }
    }
    let _lock = args
        .out
        .as_deref()
        .map(crate::output::OutputDir::lock)
        .transpose()?;
    let count = args.count;
    let cable = (scenario.motion.settings.model == Model::GeometricallyExact).then_some(arm);
    let modes = study(beam, carried, n, count, args.spin_rate, cable).map_err(|e| {
        let cause = anyhow::Error::new(e.cause);
        cause.context(format!("{source}: {}", e.step))
    })?;
    let (beam, locked, free) = (&modes.beam, &modes.joint_locked, &modes.joint_free);
    if let Some(dir) = &args.out {
        write_plots(beam, locked, free, dir)?;
    }
    let rigid = free.fe.rigid_mode().copied();
    if args.json {
        println!("{}", modes.json(source));
        return Ok(());
    }

    let carried_text = if carried {
        format!(
            "end effector {} kg + captured object {} kg",
            num(arm.tip_mass, 6),
            num(tip_mass - arm.tip_mass, 6)
        )
    } else {
        format!("end effector {} kg", num(arm.tip_mass, 6))
    };
    println!(
        "Natural frequencies of {source} {} (tip mass {} kg: {carried_text}); FE with {n} elements",
        if args.without_object {
            "before the event"
        } else {
            "after the event"
        },
        num(tip_mass, 6),
    );
    if n >= 2 {
        println!(
            "observed order p = ln(e(N/2)/e(N))/ln(N/(N/2)) from a second FE solve at N/2 = {} elements",
            n / 2
        );
    }
    let header = [
        "mode",
        "exact (Hz)",
        "FE (Hz)",
        "relative error",
        "observed order",
    ];
    println!("\nJoint locked (link clamped to the hub)");
    print!("{}", table(&header, &rows(locked)));
    println!(
        "\nJoint free (hub inertia J_r = {} kg m² on the root slope)",
        num(arm.hub_inertia, 6)
    );
    print!("{}", table(&header, &rows(free)));
    if let Some(r) = rigid {
        println!(
            "rigid mode left out: ω₀² = {} rad²/s² ({} of ω₁²; dense solver {} rad²/s²), misalignment with w = x: {}",
            num(r.eigenvalue, 3),
            num(r.ratio, 3),
            num(r.dense_eigenvalue, 3),
            num((1.0 - r.alignment).abs(), 2),
        );
    }
    if let Some((spin_rate, s)) = &modes.spinning {
        println!(
            "\nSpinning at Ω = {} rad/s (λ = Ω sqrt(ρA l⁴/EI) = {}), hub driven: in-plane modes in the rotating frame",
            num(*spin_rate, 6),
            num(beam.spin_parameter(*spin_rate), 6)
        );
        let header = [
            "mode",
            "FE (Hz)",
            "exact rotating beam (Hz)",
            "relative error",
            "observed order",
        ];
        let fe = s.fe.frequencies_hz();
        let rows: Vec<Vec<String>> = (0..count)
            .map(|i| {
                vec![
                    (i + 1).to_string(),
                    num(fe[i], 10),
                    num(s.exact[i], 10),
                    num(s.errors[i], 3),
                    opt(s.orders[i], 3),
                ]
            })
            .collect();
        print!("{}", table(&header, &rows));
    }
    if let Some(c) = &modes.geometrically_exact {
        println!(
            "\nGeometrically exact link (ANCF cable, EA = {} N) on the same mesh, about its \
             relative equilibrium; bending against the FE frequencies of the same problem",
            num(c.axial_rigidity, 6)
        );
        let mut parts = vec![
            ("joint locked", &c.joint_locked, &locked.fe),
            ("joint free", &c.joint_free, &free.fe),
        ];
        if let (Some(cs), Some((_, s))) = (&c.spinning, &modes.spinning) {
            parts.push(("spinning, hub driven", cs, &s.fe));
        }
        for (what, cm, fe) in parts {
            print_cable(what, cm, fe);
        }
    }
    if let Some(dir) = &args.out {
        println!(
            "\nmode shapes written to {}",
            dir.join("mode-shapes-{locked,free}.{png,svg}").display()
        );
    }
    Ok(())
}

/// One problem of the geometrically exact link: bending (with the difference to the FE
/// model) and axial frequencies side by side, and the equilibrium's stretch.
fn print_cable(what: &str, modes: &CableModes, fe: &FeModes) {
    let eq = &modes.equilibrium;
    println!(
        "\n{what}: root strain {}, elongation {} m",
        num(eq.root_strain, 4),
        num(eq.tip_stretch, 4)
    );
    let bending = modes.frequencies_hz(ModeKind::Bending);
    let axial = modes.frequencies_hz(ModeKind::Axial);
    let fe = fe.frequencies_hz();
    let rows: Vec<Vec<String>> = (0..bending.len())
        .map(|i| {
            vec![
                (i + 1).to_string(),
                num(bending[i], 10),
                num((bending[i] - fe[i]) / fe[i], 3),
                axial.get(i).map_or_else(|| "-".to_string(), |f| num(*f, 8)),
            ]
        })
        .collect();
    let header = ["mode", "bending (Hz)", "vs FE", "axial (Hz)"];
    print!("{}", table(&header, &rows));
}

/// Points per mode-shape curve.
const SAMPLES: usize = 400;

/// `(x, w(x)/max|w|)` over the link.
fn normalized(length: f64, w: impl Fn(f64) -> f64) -> Vec<(f64, f64)> {
    let points: Vec<(f64, f64)> = (0..=SAMPLES)
        .map(|k| {
            let x = length * k as f64 / SAMPLES as f64;
            (x, w(x))
        })
        .collect();
    let peak = points.iter().fold(0.0_f64, |m, p| m.max(p.1.abs()));
    points.into_iter().map(|(x, w)| (x, w / peak)).collect()
}

fn shapes_chart(beam: &ModalBeam, root: Root, c: &Comparison, what: &str) -> Result<Chart> {
    let fe = c.fe.frequencies_hz();
    let mut chart = Chart::new(
        format!(
            "Mode shapes, joint {what} ({} elements, tip mass {} kg)",
            c.fe.mesh().elements,
            num(beam.tip_mass, 4)
        ),
        "position along the link x (m)",
        "deflection w/max|w| (−)",
    );
    for (i, &f) in c.exact.iter().enumerate() {
        let exact = mode_shape(beam, root, f)
            .with_context(|| format!("exact shape of mode {} ({f} Hz)", i + 1))?;
        chart = chart
            .with_series(Series::line(
                format!("mode {}, FE: {} Hz", i + 1, num(fe[i], 6)),
                normalized(beam.length, |x| c.fe.displacement(i, x)),
            ))
            .with_series(Series::dashed(
                format!("mode {}, exact: {} Hz", i + 1, num(f, 6)),
                normalized(beam.length, |x| exact.displacement(x)),
            ));
    }
    Ok(chart)
}

fn write_plots(beam: &ModalBeam, locked: &Comparison, free: &Comparison, dir: &Path) -> Result<()> {
    let chart = shapes_chart(beam, Root::Locked, locked, "locked")?;
    write_png_and_svg(&chart, dir, "mode-shapes-locked")?;
    let chart = shapes_chart(beam, Root::Free, free, "free")?;
    write_png_and_svg(&chart, dir, "mode-shapes-free")
}

//! `flexarm report`: the reproduction of the paper as one self-contained HTML page,
//! `DIR/index.html` (default `out/report`). DIR is locked for the run, and the page is
//! written into a hidden sibling directory swapped in whole at the end
//! ([`crate::output`]), so DIR holds the previous page or the new one; it must hold
//! nothing else.
//!
//! Everything is computed from the built-in paper scenario ([`Scenario::paper`]) when
//! the command runs, the independent pieces in parallel ([`compute`]):
//!
//! 1. title, citation, what flexarm computes, version and date;
//! 2. the parameters: given in the paper, derived, and — marked — assumed;
//! 3. Table 1: the paper's printed values, ours and the exact FE values (rational
//!    arithmetic), with the agreement in every printed digit marked;
//! 4. the convergence of the FE impulsive solution to Eq. (26), 5 to 10⁴ elements;
//! 5. exact and FE natural frequencies after the capture, joint locked and free;
//! 6. the finite motion (Figs. 2–3) for four variants: default, no friction, no
//!    damping, with the detachment impulse;
//! 7. the convergence of the finite motion in the number of elements (5 to 40, exact
//!    propagator) for each initial state, against the paper's "5–10 elements";
//! 8. energy, balance residuals, and the event's momentum and energy;
//! 9. the three kinetic-energy models, and the Kane–Ryan–Banerjee spin-up;
//! 10. the sub-impacts of a tip striking a wall (`scenarios/wall-strike.toml`, the first
//!     [`compute::WALL_DURATION`] s on 10 to 80 elements): the impact trains, the gap,
//!     and their convergence in N;
//! 11. the re-contact of a struck ball with the end effector's face
//!     (`scenarios/recontact.toml`, the first [`compute::RECONTACT_DURATION`] s on
//!     [`compute::RECONTACT_COUNTS`] elements with the scenario's integrator, and a
//!     variant with restitution [`compute::RECONTACT_RESTITUTION`]): the impacts on the
//!     ball, their train, and what converges in N.
//!
//! The figures are inline SVG from [`crate::plot::render_svg`]; the style sheet is
//! inline, a content-security policy forbids any network load, and a few lines of
//! script check after layout that every figure drew something (the headless-browser
//! test reads the result). `--quick` shortens the paper-scenario simulations to
//! [`compute::QUICK_DURATION`] s, the mesh study to N ≤ 20, the wall strike to
//! N ≤ 20 and the re-contact to N = 10.
//!
//! [`Scenario::paper`]: flexarm::scenario::Scenario::paper

mod compute;
mod html;
mod sections;

use crate::output::{OutputDir, write_atomic};
use anyhow::Result;
use std::path::PathBuf;
use std::time::{Instant, SystemTime, UNIX_EPOCH};

/// Arguments of `flexarm report`.
#[derive(Debug, clap::Args)]
pub struct ReportArgs {
    /// Output directory; the page is DIR/index.html.
    #[arg(long, value_name = "DIR", default_value = "out/report")]
    out: PathBuf,
    /// Shorter finite-motion runs (2 s instead of 10 s; the mesh study and the wall
    /// strike to N ≤ 20), for tests and previews.
    #[arg(long)]
    quick: bool,
}

/// Runs the command.
pub fn run(args: &ReportArgs) -> Result<()> {
    let started = Instant::now();
    // Fail before the computations, not after them, when the page cannot go anywhere.
    let mut dir = OutputDir::lock(&args.out)?;
    let staging = dir.stage("report", &["index.html".to_string()])?;
    let results = compute::all(args.quick)?;
    let page = render(&results, env!("CARGO_PKG_VERSION"), &report_date())?;
    write_atomic(&staging.path().join("index.html"), page.as_bytes())?;
    dir.commit(staging)?;
    let path = args.out.join("index.html");
    println!(
        "wrote {} ({} kB) in {:.2} s (computations {:.2} s on {} threads{})",
        path.display(),
        page.len().div_ceil(1000),
        started.elapsed().as_secs_f64(),
        results.compute_wall,
        results.threads,
        if args.quick { ", quick mode" } else { "" }
    );
    Ok(())
}

/// The page from the results.
fn render(r: &compute::Results, version: &str, date: &str) -> Result<String> {
    let mut body = sections::header(r, version, date);
    body.push_str(&sections::parameters(r));
    body.push_str(&sections::table1(r));
    body.push_str(&sections::convergence(r)?);
    body.push_str(&sections::modes(r));
    body.push_str(&sections::finite_motion(r)?);
    body.push_str(&sections::mesh_convergence(r));
    body.push_str(&sections::diagnostics(r)?);
    body.push_str(&sections::model_choice(r)?);
    body.push_str(&sections::sub_impacts(r)?);
    body.push_str(&sections::recontact(r)?);
    body.push_str(&sections::footer(r, version));
    Ok(html::page(
        "flexarm: impulsive dynamics of a flexible arm (Kövecses & Cleghorn 2004), reproduction report",
        &body,
    ))
}

/// Today's date (UTC), or that of `SOURCE_DATE_EPOCH` for a reproducible page.
fn report_date() -> String {
    let secs = std::env::var("SOURCE_DATE_EPOCH")
        .ok()
        .and_then(|s| s.trim().parse::<i64>().ok())
        .unwrap_or_else(|| {
            SystemTime::now()
                .duration_since(UNIX_EPOCH)
                .map_or(0, |d| d.as_secs() as i64)
        });
    civil_date(secs.div_euclid(86_400))
}

/// The proleptic Gregorian date `days` after 1970-01-01, as YYYY-MM-DD (H. Hinnant's
/// `civil_from_days`).
fn civil_date(days: i64) -> String {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!("{year:04}-{month:02}-{day:02}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn civil_dates() {
        assert_eq!(civil_date(0), "1970-01-01");
        assert_eq!(civil_date(59), "1970-03-01");
        assert_eq!(civil_date(11_016), "2000-02-29");
        assert_eq!(civil_date(12_053), "2003-01-01");
        assert_eq!(civil_date(-1), "1969-12-31");
        assert_eq!(civil_date(20_819), "2027-01-01");
    }
}

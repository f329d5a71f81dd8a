//! `flexarm impulse`: both solutions of the scenario's event side by side.

use super::{apply_elements, load_scenario};
use crate::format::{num, table};
use anyhow::{Context, Result};
use flexarm::impulse::{Outcome, solve_continuous, solve_fe};
use serde_json::json;
use std::path::Path;

/// Runs the command.
pub fn run(path: Option<&Path>, elements: Option<usize>, as_json: bool) -> Result<()> {
    let mut scenario = load_scenario(path)?;
    let n = apply_elements(&mut scenario, elements)?;
    let problem = &scenario.event_problem();
    let cont = solve_continuous(problem)
        .with_context(|| format!("{}: continuous solution", scenario.source_name))?;
    let fe = solve_fe(problem, n)
        .with_context(|| format!("{}: finite-element solution", scenario.source_name))?;
    if as_json {
        let mut c = serde_json::to_value(&cont.outcome)?;
        c["deflection_rate"] = json!(cont.deflection_rate.coefficients);
        let mut f = serde_json::to_value(&fe.outcome)?;
        f["elements"] = json!(n);
        println!("{}", json!({"continuous": c, "finite_element": f}));
        return Ok(());
    }
    println!(
        "Impulsive event of {} ({n} elements for the FE model)\n",
        scenario.source_name
    );
    print!("{}", side_by_side(&cont.outcome, &fe.outcome, n));
    if let Some(t) = impact_table(&cont.outcome, &fe.outcome, n) {
        println!(
            "\nimpact process (Coulomb friction, impulses on the object in the rotating frame):"
        );
        print!("{t}");
    }
    if !cont.deflection_rate.is_zero() {
        let c: Vec<String> = cont
            .deflection_rate
            .coefficients
            .iter()
            .map(|c| num(*c, 8))
            .collect();
        println!(
            "\ncontinuous interior deflection rate after the event (Eq. 25): ẇ⁺(x) coefficients [{}] (m/s per m^k)",
            c.join(", ")
        );
    }
    Ok(())
}

/// The Coulomb impact process of both solutions, when the event has one.
fn impact_table(c: &Outcome, f: &Outcome, n: usize) -> Option<String> {
    let (ci, fi) = (c.impact?, f.impact?);
    let mut rows = vec![
        vec![
            "regime".into(),
            "–".into(),
            ci.regime.name().into(),
            fi.regime.name().into(),
            String::new(),
        ],
        vec![
            "restitution law".into(),
            "–".into(),
            ci.restitution_law.name().into(),
            fi.restitution_law.name().into(),
            String::new(),
        ],
    ];
    for (q, u, a, b) in [
        (
            "normal impulse Λ_n",
            "N s",
            ci.normal_impulse,
            fi.normal_impulse,
        ),
        (
            "tangential impulse Λ_t",
            "N s",
            ci.tangential_impulse,
            fi.tangential_impulse,
        ),
        (
            "compression impulse",
            "N s",
            ci.compression_impulse,
            fi.compression_impulse,
        ),
        ("energy lost", "J", ci.energy_lost, fi.energy_lost),
    ] {
        rows.push(vec![
            q.into(),
            u.into(),
            num(a, 10),
            num(b, 10),
            num(b - a, 3),
        ]);
    }
    let fe_head = format!("finite element (N = {n})");
    Some(table(
        &[
            "quantity",
            "unit",
            "continuous",
            &fe_head,
            "FE − continuous",
        ],
        &rows,
    ))
}

fn side_by_side(c: &Outcome, f: &Outcome, n: usize) -> String {
    let rows: Vec<(&str, &str, f64, f64)> = vec![
        ("joint rate q̇1⁺", "rad/s", c.joint_rate, f.joint_rate),
        ("tip rate q̇6⁺", "m/s", c.tip_rate, f.tip_rate),
        (
            "object velocity x0",
            "m/s",
            c.object_velocity[0],
            f.object_velocity[0],
        ),
        (
            "object velocity y0",
            "m/s",
            c.object_velocity[1],
            f.object_velocity[1],
        ),
        (
            "contact impulse x0",
            "N s",
            c.contact_impulse[0],
            f.contact_impulse[0],
        ),
        (
            "contact impulse y0",
            "N s",
            c.contact_impulse[1],
            f.contact_impulse[1],
        ),
        (
            "joint reaction x0",
            "N s",
            c.joint_reaction_impulse[0],
            f.joint_reaction_impulse[0],
        ),
        (
            "joint reaction y0",
            "N s",
            c.joint_reaction_impulse[1],
            f.joint_reaction_impulse[1],
        ),
        (
            "kinetic energy before",
            "J",
            c.energy_before,
            f.energy_before,
        ),
        ("kinetic energy after", "J", c.energy_after, f.energy_after),
        (
            "angular momentum before",
            "kg m²/s",
            c.angular_momentum_before,
            f.angular_momentum_before,
        ),
        (
            "angular momentum after",
            "kg m²/s",
            c.angular_momentum_after,
            f.angular_momentum_after,
        ),
    ];
    let fe_head = format!("finite element (N = {n})");
    table(
        &[
            "quantity",
            "unit",
            "continuous",
            &fe_head,
            "FE − continuous",
        ],
        &rows
            .into_iter()
            .map(|(q, u, a, b)| vec![q.into(), u.into(), num(a, 10), num(b, 10), num(b - a, 3)])
            .collect::<Vec<_>>(),
    )
}

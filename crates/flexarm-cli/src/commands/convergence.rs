//! `flexarm convergence`: the FE impulsive solution against the continuous one.

use super::{apply_elements, check_elements, load_scenario};
use crate::format::{num, opt, table};
use anyhow::{Context, Result, bail};
use flexarm::impulse::convergence::{ConvergenceStudy, study};
use flexarm::reference::{CONTINUOUS_TIP_RATE, ROUND_OFF_ROWS, TABLE_1, agrees_in_printed_digits};
use serde_json::json;
use std::path::Path;

/// Runs the command.
pub fn run(path: Option<&Path>, elements: &[usize], as_json: bool) -> Result<()> {
    if elements.is_empty() {
        bail!("--elements: give at least one element count");
    }
    for &n in elements {
        check_elements(n)?;
    }
    let scenario = load_scenario(path)?;
    for &n in elements {
        apply_elements(&mut scenario.clone(), Some(n))?;
    }
    let result = study(&scenario.event_problem(), elements)
        .with_context(|| format!("{}: convergence study", scenario.source_name))?;
    let paper = path.is_none();
    if as_json {
        let mut v = serde_json::to_value(&result)?;
        if paper {
            v["paper_table_1"] =
                json!(TABLE_1.iter().map(|r| json!({
                "elements": r.elements, "joint_rate": r.joint_rate, "tip_rate": r.tip_rate
            })).collect::<Vec<_>>());
        }
        println!("{v}");
        return Ok(());
    }
    print_text(&scenario.source_name, &result, paper);
    Ok(())
}

fn print_text(source: &str, s: &ConvergenceStudy, paper: bool) {
    let c = &s.continuous;
    if paper {
        println!(
            "Table 1 of Kövecses & Cleghorn (2004): FE solutions of the impulsive motion (capture), paper's printed values beside ours\n"
        );
        let rows: Vec<Vec<String>> = s
            .finite_element
            .iter()
            .map(|r| {
                let printed = TABLE_1.iter().find(|t| t.elements == r.elements);
                let mark = |ours: f64, p: Option<&str>, check: bool| match p {
                    Some(p) if !check => format!("{p} (round-off)"),
                    Some(p) if agrees_in_printed_digits(ours, p) => format!("{p} ✓"),
                    Some(p) => format!("{p} ✗"),
                    None => "–".into(),
                };
                let check_joint = !ROUND_OFF_ROWS.contains(&r.elements);
                vec![
                    r.elements.to_string(),
                    num(r.outcome.joint_rate, 10),
                    mark(
                        r.outcome.joint_rate,
                        printed.map(|t| t.joint_rate),
                        check_joint,
                    ),
                    num(r.outcome.tip_rate, 10),
                    mark(r.outcome.tip_rate, printed.map(|t| t.tip_rate), true),
                    opt(r.error.tip_rate, 3),
                    opt(r.order.tip_rate, 3),
                ]
            })
            .collect();
        print!(
            "{}",
            table(
                &[
                    "elements",
                    "q̇1⁺ ours (rad/s)",
                    "q̇1⁺ paper",
                    "q̇6⁺ ours (m/s)",
                    "q̇6⁺ paper",
                    "q̇6⁺ error",
                    "order"
                ],
                &rows
            )
        );
        println!(
            "\ncontinuous (Eq. 26): q̇1⁺ = {}, q̇6⁺ = {} m/s (paper: 0 and {CONTINUOUS_TIP_RATE})",
            num(c.joint_rate, 10),
            num(c.tip_rate, 10)
        );
        println!(
            "The paper's 15- and 20-element joint rates are at its solver's round-off; ours are the exact FE values (checked in exact rational arithmetic).\n"
        );
    } else {
        println!("Convergence of the FE impulsive solution for {source}\n");
    }
    let rows: Vec<Vec<String>> = s
        .finite_element
        .iter()
        .map(|r| {
            vec![
                r.elements.to_string(),
                num(r.outcome.joint_rate, 10),
                opt(r.error.joint_rate, 3),
                opt(r.order.joint_rate, 3),
                num(r.outcome.tip_rate, 10),
                opt(r.error.tip_rate, 3),
                opt(r.order.tip_rate, 3),
                opt(r.richardson.tip_rate, 10),
                num(r.outcome.energy_after, 8),
            ]
        })
        .collect();
    print!(
        "{}",
        table(
            &[
                "elements",
                "q̇1⁺ (rad/s)",
                "error",
                "order",
                "q̇6⁺ (m/s)",
                "error",
                "order",
                "Richardson q̇6⁺",
                "energy after (J)"
            ],
            &rows
        )
    );
    println!(
        "continuous    q̇1⁺ = {} rad/s, q̇6⁺ = {} m/s, object velocity = ({}, {}) m/s, energy after = {} J",
        num(c.joint_rate, 10),
        num(c.tip_rate, 10),
        num(c.object_velocity[0], 8),
        num(c.object_velocity[1], 8),
        num(c.energy_after, 8)
    );
}

//! `sweep.csv`: its columns, the text of a row, and reading back the rows of an
//! interrupted run (the resume rules are in the [module docs](super)).

use anyhow::{Result, bail};
use flexarm::dynamics::Summary;
use flexarm::impulse::Outcome;
use flexarm::sweep::{outcome_values, simulation_values};

pub use flexarm::sweep::{OUTCOME_COLUMNS, SIMULATION_COLUMNS, number};

/// Units of the output columns (prefix `continuous_`/`fe_` removed; `_x`/`_y`,
/// `_before`/`_after` matched by prefix).
const OUTPUT_UNITS: [(&str, &str); 12] = [
    ("joint_rate", "rad/s"),
    ("tip_rate", "m/s"),
    ("object_velocity", "m/s"),
    ("contact_impulse", "N s"),
    ("joint_reaction", "N s"),
    ("energy", "J"),
    ("angular_momentum", "kg m²/s"),
    ("peak_tip_deflection", "m"),
    ("peak_root_moment", "N m"),
    ("settle_time", "s"),
    ("final_joint_angle", "rad"),
    ("impacts", "–"),
];

/// Units of the numeric scenario keys (an array element's index removed), as in the
/// key table of `flexarm::scenario`.
const KEY_UNITS: [(&str, &str); 37] = [
    ("arm.length", "m"),
    ("arm.linear_density", "kg/m"),
    ("arm.youngs_modulus", "Pa"),
    ("arm.area_moment", "m⁴"),
    ("arm.area", "m²"),
    ("arm.hub_inertia", "kg m²"),
    ("arm.tip_mass", "kg"),
    ("arm.face_half_width", "m"),
    ("object.mass", "kg"),
    ("object.radius", "m"),
    ("object.velocity", "m/s"),
    ("pre_impact.joint_angle", "rad"),
    ("pre_impact.joint_rate", "rad/s"),
    ("event.restitution", "–"),
    ("event.impulses.joint", "N m s"),
    ("event.impulses.tip", "N s"),
    ("event.impulses.object", "N s"),
    ("event.detachment.impulse", "N s"),
    ("event.detachment.static_friction", "–"),
    ("discretization.elements", "–"),
    ("simulation.duration", "s"),
    ("simulation.sample_rate", "1/s"),
    ("simulation.max_step", "s"),
    ("friction.coulomb_torque", "N m"),
    ("friction.static_torque", "N m"),
    ("friction.viscous", "N m s/rad"),
    ("friction.stick_band", "rad/s"),
    ("damping.mass_coefficient", "1/s"),
    ("damping.stiffness_coefficient", "s"),
    ("hub.spin_rate", "rad/s"),
    ("hub.spin_up_time", "s"),
    ("control.torque", "N m"),
    ("control.stiffness", "N m/rad"),
    ("control.damping", "N m s/rad"),
    ("control.set_angle", "rad"),
    ("simulation.rtol", "–"),
    ("simulation.atol", "state units"),
];

/// The unit of an output column, if known.
pub fn output_unit(column: &str) -> Option<&'static str> {
    let name = column
        .strip_prefix("continuous_")
        .or_else(|| column.strip_prefix("fe_"))
        .unwrap_or(column);
    OUTPUT_UNITS
        .iter()
        .find(|(prefix, _)| name.starts_with(prefix))
        .map(|(_, unit)| *unit)
}

/// The unit of a swept key, if known (`object.velocity.1` has the unit of `object.velocity`).
pub fn key_unit(key: &str) -> Option<&'static str> {
    let base = match key.rsplit_once('.') {
        Some((head, last)) if last.bytes().all(|b| b.is_ascii_digit()) => head,
        _ => key,
    };
    KEY_UNITS
        .iter()
        .find(|(k, _)| *k == base)
        .map(|(_, unit)| *unit)
}

/// What an output column means (prefix `continuous_`/`fe_` removed), for sweep.json.
fn output_meaning(name: &str) -> Option<String> {
    let axis = |n: &str| match n.rsplit('_').next() {
        Some("x") => ", inertial x",
        Some("y") => ", inertial y",
        _ => "",
    };
    Some(match name {
        "joint_rate" => "post-event joint rate q̇1⁺".into(),
        "tip_rate" => "post-event tip rate q̇6⁺ (transverse, rotating frame)".into(),
        n if n.starts_with("object_velocity") => format!("post-event object velocity{}", axis(n)),
        n if n.starts_with("contact_impulse") => {
            format!(
                "contact impulse exerted by the arm on the object{}",
                axis(n)
            )
        }
        n if n.starts_with("joint_reaction") => {
            format!("impulse of the joint's bearing on the arm{}", axis(n))
        }
        "energy_before" => "kinetic energy of arm and object before the event".into(),
        "energy_after" => "kinetic energy of arm and object after the event".into(),
        "angular_momentum_before" => "angular momentum about the joint before the event".into(),
        "angular_momentum_after" => "angular momentum about the joint after the event".into(),
        "peak_tip_deflection" => {
            "max |q6(t)| over the finite motion, continuous-time (summary.json's key)".into()
        }
        "peak_root_moment" => {
            "max |M(0)(t)|, the root bending moment, over the finite motion, continuous-time".into()
        }
        "settle_time" => {
            "time of the last stick when the joint ends the run stuck (empty otherwise)".into()
        }
        "final_joint_angle" => "joint angle q1 at the end of the finite motion".into(),
        "impacts" => {
            "number of impacts on the joint stops, the wall and the object during the finite motion (summary.json's impacts)".into()
        }
        "simulation_failure" => {
            "empty, or why the integration of this point stopped early (text)".into()
        }
        _ => return None,
    })
}

/// Unit and meaning of every column of a header (the `columns` object of sweep.json).
pub fn column_docs(header: &[String], keys: &[String]) -> serde_json::Value {
    let mut columns = serde_json::Map::new();
    for c in header {
        let (unit, meaning) = if c == "point" {
            (
                "–".to_string(),
                "index of the grid point (0-based)".to_string(),
            )
        } else if c == "fe_elements" {
            ("–".into(), "elements of the finite-element solution".into())
        } else if keys.contains(c) {
            (
                key_unit(c).unwrap_or("–").to_string(),
                format!("the swept scenario key {c}"),
            )
        } else {
            let (name, which) = match (c.strip_prefix("continuous_"), c.strip_prefix("fe_")) {
                (Some(n), _) => (n, "continuous (analytical) solution: "),
                (_, Some(n)) => (n, "finite-element solution: "),
                _ => (c.as_str(), ""),
            };
            let unit = if name == "simulation_failure" {
                "–"
            } else {
                output_unit(c).unwrap_or("–")
            };
            let meaning = output_meaning(name).unwrap_or_default();
            (unit.to_string(), format!("{which}{meaning}"))
        };
        columns.insert(
            c.clone(),
            serde_json::json!({ "unit": unit, "meaning": meaning }),
        );
    }
    serde_json::Value::Object(columns)
}

/// The header: `point`, the swept keys, both solutions, and the simulation columns.
pub fn header(keys: &[String], simulate: bool) -> Vec<String> {
    let mut h = vec!["point".to_string()];
    h.extend(keys.iter().cloned());
    h.extend(OUTCOME_COLUMNS.iter().map(|c| format!("continuous_{c}")));
    h.push("fe_elements".into());
    h.extend(OUTCOME_COLUMNS.iter().map(|c| format!("fe_{c}")));
    if simulate {
        h.extend(SIMULATION_COLUMNS.iter().map(|c| c.to_string()));
    }
    h
}

/// A text cell in double quotes (RFC 4180: a quote is doubled); line breaks become spaces,
/// so a row stays one line.
pub fn quoted(text: &str) -> String {
    format!(
        "\"{}\"",
        text.replace(['\n', '\r'], " ").replace('"', "\"\"")
    )
}

/// The cells of a swept point: its index and its values.
pub fn point_cells(index: usize, values: &[f64]) -> Vec<String> {
    std::iter::once(index.to_string())
        .chain(values.iter().map(|&v| number(v)))
        .collect()
}

/// The twelve cells of an impulsive outcome.
pub fn outcome_cells(o: &Outcome) -> [String; 12] {
    outcome_values(o).map(number)
}

/// The six cells of a simulation.
pub fn simulation_cells(s: &Summary) -> [String; 6] {
    let [a, b, c, d, e] = simulation_values(s).map(|v| v.map(number).unwrap_or_default());
    let failure = s
        .failure
        .as_ref()
        .map(|f| quoted(&f.reason))
        .unwrap_or_default();
    [a, b, c, d, e, failure]
}

/// Splits a CSV line (without its newline) into fields, undoing the quoting of
/// [`quoted`]; None when a quoted field is not closed.
pub fn fields(line: &str) -> Option<Vec<String>> {
    let mut out = Vec::new();
    let mut cell = String::new();
    let mut chars = line.chars().peekable();
    let mut in_quotes = false;
    while let Some(c) = chars.next() {
        match (in_quotes, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                chars.next();
                cell.push('"');
            }
            (true, '"') => in_quotes = false,
            (false, '"') => in_quotes = true,
            (false, ',') => out.push(std::mem::take(&mut cell)),
            (_, c) => cell.push(c),
        }
    }
    if in_quotes {
        return None;
    }
    out.push(cell);
    Some(out)
}

/// The rows (lines) whose `simulation_failure` cell, the last, is not empty; 0 without
/// `--simulate`.
pub fn failures(lines: &[String], simulate: bool) -> usize {
    if !simulate {
        return 0;
    }
    lines
        .iter()
        .filter(|l| {
            fields(l.trim_end_matches(['\n', '\r']))
                .and_then(|f| f.last().map(|c| !c.is_empty()))
                .unwrap_or(false)
        })
        .count()
}

/// The rows of an existing `sweep.csv` that count, and where the file's good part ends.
#[derive(Debug, Default, PartialEq)]
pub struct Existing {
    /// (point index, the row's line with its newline), in file order.
    pub rows: Vec<(usize, String)>,
    /// Byte length of the header and the rows kept: the file is cut here before
    /// appending. 0 when even the header is incomplete.
    pub keep: u64,
}

/// Reads the rows of an existing `sweep.csv` whose header must be `header_line`
/// (without newline). `expected(index)` gives the leading cells (index and swept
/// values) that point `index` of this sweep and shard has, or None when the index is
/// not one of its points.
///
/// The last line is dropped when it lacks its newline or has the wrong number of
/// fields: a run killed while writing it. Any other bad line is an error (the file was
/// edited or belongs to something else), as is a point that appears twice.
pub fn read_existing(
    bytes: &[u8],
    header_line: &str,
    expected: impl Fn(usize) -> Option<Vec<String>>,
) -> Result<Existing> {
    let head = format!("{header_line}\n");
    if !bytes.starts_with(head.as_bytes()) {
        if head.as_bytes().starts_with(bytes) {
            // Killed while writing the header.
            return Ok(Existing::default());
        }
        let first = String::from_utf8_lossy(bytes.split(|&b| b == b'\n').next().unwrap_or(&[]))
            .chars()
            .take(80)
            .collect::<String>();
        bail!("its header is not this sweep's (found \"{first}…\")");
    }
    let columns = header_line.split(',').count();
    let mut existing = Existing {
        rows: Vec::new(),
        keep: head.len() as u64,
    };
    let mut seen = std::collections::HashSet::new();
    let body = &bytes[head.len()..];
    let mut start = 0;
    let mut line_number = 1;
    while start < body.len() {
        line_number += 1;
        let (line, complete) = match body[start..].iter().position(|&b| b == b'\n') {
            Some(end) => (&body[start..start + end], true),
            None => (&body[start..], false),
        };
        let next = start + line.len() + usize::from(complete);
        let last = next >= body.len();
        let cells = std::str::from_utf8(line).ok().and_then(fields);
        let truncated = !complete || cells.as_ref().is_none_or(|c| c.len() != columns);
        if truncated {
            if last {
                break;
            }
            bail!("line {line_number} is not a row of this sweep (wrong number of fields)");
        }
        let cells = cells.unwrap_or_default();
        let index = cells[0].parse::<usize>().ok();
        let lead = index.and_then(&expected);
        let (Some(index), Some(lead)) = (index, lead) else {
            bail!(
                "line {line_number}: point \"{}\" is not a point of this sweep",
                cells[0]
            );
        };
        if cells[..lead.len()] != lead[..] {
            bail!(
                "line {line_number}: point {index} has values [{}], this sweep has [{}]",
                cells[1..lead.len()].join(", "),
                lead[1..].join(", ")
            );
        }
        if !seen.insert(index) {
            bail!("line {line_number}: point {index} appears twice");
        }
        let text = String::from_utf8_lossy(&body[start..next]).into_owned();
        existing.rows.push((index, text));
        existing.keep = (head.len() + next) as u64;
        start = next;
    }
    Ok(existing)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoted_cells_split_back() {
        let reason = "step size too small, \"h\" = 1e-20\nat t";
        let line = format!("1,{},", quoted(reason));
        assert_eq!(
            fields(&line).unwrap(),
            vec!["1", "step size too small, \"h\" = 1e-20 at t", ""]
        );
        assert_eq!(fields("1,\"open").map(|f| f.len()), None);
    }

    #[test]
    fn failures_are_rows_with_a_reason() {
        let lines: Vec<String> = ["0,1,\n", "1,2,\"stopped, at t\"\n", "2,3,\n"]
            .map(String::from)
            .to_vec();
        assert_eq!(failures(&lines, true), 1);
        assert_eq!(failures(&lines, false), 0);
    }

    #[test]
    fn units_are_found_for_outputs_and_keys() {
        assert_eq!(output_unit("continuous_tip_rate"), Some("m/s"));
        assert_eq!(output_unit("fe_angular_momentum_after"), Some("kg m²/s"));
        assert_eq!(output_unit("fe_joint_reaction_y"), Some("N s"));
        assert_eq!(output_unit("final_joint_angle"), Some("rad"));
        assert_eq!(output_unit("fe_elements"), None);
        assert_eq!(key_unit("object.velocity.1"), Some("m/s"));
        assert_eq!(key_unit("object.mass"), Some("kg"));
        assert_eq!(key_unit("pre_impact.deflection.2"), None);
    }

    fn expected(i: usize) -> Option<Vec<String>> {
        (i < 4).then(|| vec![i.to_string(), number(i as f64 / 2.0)])
    }

    #[test]
    fn a_truncated_last_line_is_dropped_and_the_rest_kept() {
        let head = "point,k,out";
        let good = "point,k,out\n2,1,7\n0,0,5\n";
        let e = read_existing(good.as_bytes(), head, expected).unwrap();
        assert_eq!(e.rows.iter().map(|r| r.0).collect::<Vec<_>>(), vec![2, 0]);
        assert_eq!(e.keep as usize, good.len());
        for tail in ["3,1.5", "3,1.5,8", "3,1.5\n", "3"] {
            let text = format!("{good}{tail}");
            let e = read_existing(text.as_bytes(), head, expected).unwrap();
            assert_eq!(e.rows.len(), 2, "{tail:?}");
            assert_eq!(e.keep as usize, good.len(), "{tail:?}");
        }
        // A partial header: start again.
        let e = read_existing(b"point,k", head, expected).unwrap();
        assert_eq!(e, Existing::default());
    }

    #[test]
    fn foreign_or_damaged_rows_are_errors() {
        let head = "point,k,out";
        for (text, says) in [
            ("point,x,out\n", "header"),
            ("point,k,out\n1,0.5\n0,0,5\n", "line 2"),
            ("point,k,out\n9,0.5,1\n", "not a point of this sweep"),
            ("point,k,out\n1,0.75,1\n", "has values [0.75]"),
            ("point,k,out\n1,0.5,1\n1,0.5,1\n", "appears twice"),
        ] {
            let e = read_existing(text.as_bytes(), head, expected).unwrap_err();
            assert!(e.to_string().contains(says), "{text:?}: {e}");
        }
    }
}

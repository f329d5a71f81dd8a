//! Overrides of a scenario's numbers by their dotted TOML path, for parameter sweeps.
//!
//! A sweep reads the scenario file into a [`toml::Table`] once, sets the swept keys of
//! each grid point with [`set_number`], and validates the edited table with
//! [`Scenario::from_table`](super::Scenario::from_table). The split keeps one place for
//! the schema: [`set_number`] only knows TOML's shape (tables, arrays, numbers), and an
//! unknown key or a value out of range is reported by the validation, by its path.
//!
//! Paths:
//!
//! * `arm.length`, `friction.coulomb_torque`: a key of a table; missing tables and keys
//!   are created (`event.restitution` in a file without it, `[friction]` in a file
//!   without friction).
//! * `object.velocity.1`: element 1 (counting from 0) of an existing array, here the
//!   approach speed y0. An index must address an existing element: arrays are not
//!   grown, and an index under a missing key is an error (the array's other elements
//!   would be unknown).
//! * `stop.0.max_angle`: a key of element 0 of an array of tables (`[[stop]]`); the
//!   validation names it `stop[0].max_angle`.
//! * `discretization.elements`, the schema's one integer key, is written as a TOML
//!   integer when the value is integral; a fractional value is written as a float and
//!   refused by the validation ("expected an integer").
//!
//! ```
//! use flexarm::scenario::{PAPER_SCENARIO, Scenario, overrides::set_number};
//!
//! let mut table: toml::Table = PAPER_SCENARIO.parse().unwrap();
//! set_number(&mut table, "object.velocity.1", -0.5)?;
//! set_number(&mut table, "discretization.elements", 20.0)?;
//! let s = Scenario::from_table(&table, "paper, edited").unwrap();
//! assert_eq!(s.problem.object.velocity, [0.0, -0.5]);
//! assert_eq!(s.elements, 20);
//! # Ok::<(), flexarm::scenario::ScenarioError>(())
//! ```

use super::ScenarioError;
use toml::{Table, Value};

/// Keys that hold integers in the schema (see the key table of [`crate::scenario`]).
pub const INTEGER_KEYS: [&str; 1] = ["discretization.elements"];

/// Source name of the errors of [`set_number`] (it does not know the file).
const SOURCE: &str = "override";

/// Sets the number at the dotted path `key` of `table` to `value`, creating missing
/// tables and keys; an array element is addressed by its index (`object.velocity.1`).
///
/// Errors carry the whole `key` and say what is wrong: an empty path or segment, a
/// path through a value that is not a table or an array, an index past the end of an
/// array or under a missing key, or an existing value that is not a number. On error
/// the table is unchanged. The value itself is not range-checked here:
/// [`Scenario::from_table`](super::Scenario::from_table) does it, with the schema's
/// ranges and units.
pub fn set_number(table: &mut Table, key: &str, value: f64) -> Result<(), ScenarioError> {
    if key.is_empty() {
        return Err(error(key, "empty key"));
    }
    let segments: Vec<&str> = key.split('.').collect();
    if segments.iter().any(|s| s.is_empty()) {
        return Err(error(key, "empty segment in the dotted key"));
    }
    let new = if INTEGER_KEYS.contains(&key) && is_integral(value) {
        Value::Integer(value as i64)
    } else {
        Value::Float(value)
    };
    // Nothing is changed before the whole path is known to be settable: existing values
    // are only replaced at the end of the path, and missing tables are built aside and
    // inserted complete.
    Edit { key, new }.in_table(table, &segments, 0)
}

/// One override: the whole key (for errors) and the value to store.
struct Edit<'k> {
    key: &'k str,
    new: Value,
}

impl Edit<'_> {
    /// Sets `segments[at..]` inside table `t`.
    fn in_table(&self, t: &mut Table, segments: &[&str], at: usize) -> Result<(), ScenarioError> {
        let segment = segments[at];
        let Some(next) = segments.get(at + 1) else {
            return match t.get_mut(segment) {
                None => {
                    t.insert(segment.to_string(), self.new.clone());
                    Ok(())
                }
                Some(v) => self.replace(v),
            };
        };
        match t.get_mut(segment) {
            Some(v) => self.in_value(v, segments, at + 1),
            None if index_of(next).is_some() => Err(error(
                self.key,
                format!(
                    "{} is missing: an array element can only be set in an existing array",
                    segments[..=at].join(".")
                ),
            )),
            None => {
                let mut sub = Table::new();
                self.in_table(&mut sub, segments, at + 1)?;
                t.insert(segment.to_string(), Value::Table(sub));
                Ok(())
            }
        }
    }

    /// Sets `segments[at..]` inside `v`, the value at `segments[..at]`.
    fn in_value(&self, v: &mut Value, segments: &[&str], at: usize) -> Result<(), ScenarioError> {
        let parent = segments[..at].join(".");
        match v {
            Value::Table(t) => self.in_table(t, segments, at),
            Value::Array(items) => {
                let segment = segments[at];
                let Some(index) = index_of(segment) else {
                    return Err(error(
                        self.key,
                        format!(
                            "{parent} is an array: expected an element index, found \"{segment}\""
                        ),
                    ));
                };
                let len = items.len();
                let item = items.get_mut(index).ok_or_else(|| {
                    error(
                        self.key,
                        format!("index {index} is past the end of {parent} ({len} elements)"),
                    )
                })?;
                if at + 1 == segments.len() {
                    self.replace(item)
                } else {
                    self.in_value(item, segments, at + 1)
                }
            }
            other => Err(error(
                self.key,
                format!(
                    "{parent} holds {}, not a table or an array",
                    type_name(other)
                ),
            )),
        }
    }

    /// Replaces an existing number.
    fn replace(&self, v: &mut Value) -> Result<(), ScenarioError> {
        match v {
            Value::Integer(_) | Value::Float(_) => {
                *v = self.new.clone();
                Ok(())
            }
            other => Err(error(
                self.key,
                format!("holds {}, not a number", type_name(other)),
            )),
        }
    }
}

fn error(key: &str, message: impl Into<String>) -> ScenarioError {
    ScenarioError::new(SOURCE, key.to_string(), message)
}

/// The array index a segment of a dotted key names (`1` in `object.velocity.1`), if
/// the segment is all digits.
pub fn index_of(segment: &str) -> Option<usize> {
    if segment.bytes().all(|b| b.is_ascii_digit()) {
        segment.parse().ok()
    } else {
        None
    }
}

/// Whether `x` is an integer that a TOML integer (i64) holds exactly.
fn is_integral(x: f64) -> bool {
    x.is_finite() && x.fract() == 0.0 && x.abs() < 9.0e15
}

/// What a TOML value is, with its article ("a string", "an array"), for messages.
pub fn type_name(v: &Value) -> &'static str {
    match v {
        Value::String(_) => "a string",
        Value::Integer(_) => "an integer",
        Value::Float(_) => "a float",
        Value::Boolean(_) => "a boolean",
        Value::Datetime(_) => "a date",
        Value::Array(_) => "an array",
        Value::Table(_) => "a table",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{PAPER_SCENARIO, Scenario};

    fn paper() -> Table {
        PAPER_SCENARIO.parse().unwrap()
    }

    fn validated(t: &Table) -> Result<Scenario, ScenarioError> {
        Scenario::from_table(t, "x.toml")
    }

    #[test]
    fn sets_a_key_and_an_array_element() {
        let mut t = paper();
        set_number(&mut t, "object.mass", 1.25).unwrap();
        set_number(&mut t, "object.velocity.1", -0.5).unwrap();
        set_number(&mut t, "object.velocity.0", 0.125).unwrap();
        let s = validated(&t).unwrap();
        // Stored and read back unchanged: the same doubles, bit for bit.
        assert_eq!(
            s.problem.object.velocity.map(f64::to_bits),
            [0.125f64, -0.5].map(f64::to_bits)
        );
        assert_eq!(
            s.problem.object.inertia,
            crate::model::ObjectInertia::Mass(1.25)
        );
        assert_eq!(t["object"]["velocity"][1], Value::Float(-0.5));
    }

    #[test]
    fn creates_missing_keys_and_tables() {
        let mut t = paper();
        t.remove("friction");
        t["event"].as_table_mut().unwrap().remove("restitution");
        t["event"]["type"] = Value::String("collision".into());
        set_number(&mut t, "event.restitution", 0.5).unwrap();
        set_number(&mut t, "friction.coulomb_torque", 0.03).unwrap();
        set_number(&mut t, "control.stiffness", 2.0).unwrap();
        let s = validated(&t).unwrap();
        assert_eq!(
            s.problem.event.contact,
            crate::impulse::Contact::Collision {
                restitution: 0.5,
                tangential: crate::impulse::Tangential::Frictionless
            }
        );
        let f = s.motion.friction.unwrap();
        assert_eq!((f.coulomb_torque, f.static_torque), (0.03, 0.03));
        assert_eq!(
            s.motion.control.unwrap().stiffness.to_bits(),
            2.0f64.to_bits()
        );
    }

    #[test]
    fn a_joint_stop_is_swept_by_its_array_index() {
        // `[[stop]]` is an array of tables: `stop.0.max_angle` addresses the first one's
        // key; the validation names it `stop[0].max_angle`.
        let text = format!(
            "{}\n[[stop]]\nkind = \"joint\"\nmax_angle = 1.0\nrestitution = 0.5\n",
            super::super::PAPER_SCENARIO
        );
        let mut t: Table = text.parse().unwrap();
        set_number(&mut t, "stop.0.max_angle", 0.25).unwrap();
        set_number(&mut t, "stop.0.restitution", 0.75).unwrap();
        let stop = validated(&t).unwrap().motion.joint_stop.unwrap();
        assert_eq!((stop.max_angle, stop.restitution), (Some(0.25), 0.75));
        set_number(&mut t, "stop.0.restitution", 2.0).unwrap();
        assert_eq!(validated(&t).unwrap_err().key, "stop[0].restitution");
        // Past the end: refused, not grown; a stop's kind is not a number.
        assert!(set_number(&mut t, "stop.1.max_angle", 0.5).is_err());
        assert!(set_number(&mut t, "stop.0.kind", 0.5).is_err());
    }

    #[test]
    fn element_counts_are_integers_when_integral() {
        let mut t = paper();
        set_number(&mut t, "discretization.elements", 20.0).unwrap();
        assert_eq!(t["discretization"]["elements"], Value::Integer(20));
        assert_eq!(validated(&t).unwrap().elements, 20);
        set_number(&mut t, "discretization.elements", 12.5).unwrap();
        assert_eq!(t["discretization"]["elements"], Value::Float(12.5));
        let e = validated(&t).unwrap_err();
        assert_eq!(e.key, "discretization.elements");
        assert!(e.message.contains("integer"), "{e}");
        // Other integral values stay floats (every other key is a real number).
        set_number(&mut t, "arm.length", 1.0).unwrap();
        assert_eq!(t["arm"]["length"], Value::Float(1.0));
    }

    #[test]
    fn unknown_keys_and_bad_values_are_left_to_the_validation() {
        let mut t = paper();
        set_number(&mut t, "arm.lenght", 0.5).unwrap();
        let e = validated(&t).unwrap_err();
        assert_eq!(e.key, "arm.lenght");
        assert!(e.message.starts_with("unknown key"), "{e}");

        let mut t = paper();
        set_number(&mut t, "event.restitution", 1.5).unwrap();
        assert_eq!(validated(&t).unwrap_err().key, "event.restitution");

        let mut t = paper();
        set_number(&mut t, "arm.length", f64::NAN).unwrap();
        assert!(validated(&t).unwrap_err().message.contains("finite"));
    }

    #[test]
    fn errors_name_the_key_and_leave_the_table_unchanged() {
        let cases = [
            ("", "empty key"),
            ("arm..length", "empty segment"),
            (
                "arm.length.x",
                "arm.length holds a float, not a table or an array",
            ),
            ("event.type.x", "event.type holds a string"),
            (
                "object.velocity.2",
                "index 2 is past the end of object.velocity (2 elements)",
            ),
            (
                "object.velocity.y",
                "object.velocity is an array: expected an element index",
            ),
            ("object.velocity.1.x", "object.velocity.1 holds a float"),
            ("event.type", "holds a string, not a number"),
            ("object.velocity", "holds an array, not a number"),
            ("event.impulses", "holds a table, not a number"),
            (
                "pre_impact.deflection.0",
                "index 0 is past the end of pre_impact.deflection (0 elements)",
            ),
            (
                "new_section.list.0",
                "new_section.list is missing: an array element",
            ),
        ];
        for (key, message) in cases {
            let mut t = paper();
            let e = set_number(&mut t, key, 1.0).unwrap_err();
            assert_eq!(e.key, key);
            assert!(e.message.contains(message), "{key}: {e}");
            assert_eq!(t, paper(), "{key}: the table changed");
        }
        // A table created on the way is not left behind by an error further down.
        let mut t = paper();
        assert!(set_number(&mut t, "hub.list.0", 1.0).is_err());
        assert!(!t.contains_key("hub"));
    }
}

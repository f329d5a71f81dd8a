//! A checked reader over a parsed TOML table: keys outside a section's schema are
//! reported by their dotted path, and every value is checked for type and range with
//! an error that names the key, the allowed range and the unit.

use super::ScenarioError;
use super::overrides::type_name;
use crate::model::Polynomial;
use toml::{Table, Value};

/// Most coefficients of a polynomial key (`pre_impact.deflection`,
/// `pre_impact.deflection_rate`, `event.impulses.distributed`): degree 99. Products of
/// polynomials cost the square of their length, and no smooth field needs more terms.
pub(crate) const MAX_POLYNOMIAL_TERMS: usize = 100;

/// A numeric range constraint, with the unit for the message.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Range {
    /// Any finite value.
    Finite,
    /// > 0.
    Positive,
    /// ≥ 0.
    NonNegative,
    /// In [lo, hi].
    Closed(f64, f64),
    /// In [lo, hi).
    HalfOpen(f64, f64),
}

impl Range {
    fn check(self, v: f64) -> Result<(), String> {
        if !v.is_finite() {
            return Err("must be a finite number".into());
        }
        match self {
            Range::Finite => Ok(()),
            Range::Positive if v > 0.0 => Ok(()),
            Range::Positive => Err("must be > 0".into()),
            Range::NonNegative if v >= 0.0 => Ok(()),
            Range::NonNegative => Err("must be ≥ 0".into()),
            Range::Closed(lo, hi) if (lo..=hi).contains(&v) => Ok(()),
            Range::Closed(lo, hi) => Err(format!("must be in [{}, {}]", shown(lo), shown(hi))),
            Range::HalfOpen(lo, hi) if v >= lo && v < hi => Ok(()),
            Range::HalfOpen(lo, hi) => Err(format!("must be in [{}, {})", shown(lo), shown(hi))),
        }
    }
}

/// One table of the scenario, with its dotted path.
pub(crate) struct Section<'a> {
    source: &'a str,
    path: String,
    table: &'a Table,
}

impl<'a> Section<'a> {
    pub(crate) fn root(source: &'a str, table: &'a Table) -> Self {
        Self {
            source,
            path: String::new(),
            table,
        }
    }

    /// The dotted path of a key in this section.
    pub(crate) fn key_path(&self, key: &str) -> String {
        if self.path.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.path)
        }
    }

    /// An error about `key` of this section.
    pub(crate) fn error(&self, key: &str, message: impl Into<String>) -> ScenarioError {
        ScenarioError::new(self.source, self.key_path(key), message)
    }

    pub(crate) fn get(&self, key: &str) -> Option<&'a Value> {
        self.table.get(key)
    }

    /// True when the key is present (marks nothing).
    pub(crate) fn has(&self, key: &str) -> bool {
        self.table.contains_key(key)
    }

    /// A sub-table, if present.
    pub(crate) fn section(&self, key: &str) -> Result<Option<Section<'a>>, ScenarioError> {
        match self.get(key) {
            None => Ok(None),
            Some(Value::Table(t)) => Ok(Some(Section {
                source: self.source,
                path: self.key_path(key),
                table: t,
            })),
            Some(other) => {
                Err(self.error(key, format!("expected a table, found {}", type_name(other))))
            }
        }
    }

    /// An array of tables (`[[key]]`), each item a section with the path `key[i]`; empty
    /// when absent.
    pub(crate) fn array_of_tables(&self, key: &str) -> Result<Vec<Section<'a>>, ScenarioError> {
        match self.get(key) {
            None => Ok(Vec::new()),
            Some(Value::Array(items)) => items
                .iter()
                .enumerate()
                .map(|(i, item)| match item {
                    Value::Table(t) => Ok(Section {
                        source: self.source,
                        path: format!("{}[{i}]", self.key_path(key)),
                        table: t,
                    }),
                    other => Err(self.error(
                        &format!("{key}[{i}]"),
                        format!("expected a table ([[{key}]]), found {}", type_name(other)),
                    )),
                })
                .collect(),
            Some(other) => Err(self.error(
                key,
                format!(
                    "expected an array of tables ([[{key}]]), found {}",
                    type_name(other)
                ),
            )),
        }
    }

    fn number(&self, key: &str, v: &Value) -> Result<f64, ScenarioError> {
        match v {
            Value::Float(f) => Ok(*f),
            Value::Integer(i) => Ok(*i as f64),
            other => Err(self.error(
                key,
                format!("expected a number, found {}", type_name(other)),
            )),
        }
    }

    /// A required number in `range`; `unit` is quoted in messages.
    pub(crate) fn number_required(
        &self,
        key: &str,
        range: Range,
        unit: &str,
    ) -> Result<f64, ScenarioError> {
        match self.get(key) {
            None => Err(self.error(key, format!("missing (required, {unit})"))),
            Some(v) => self.checked(key, v, range, unit),
        }
    }

    /// An optional number in `range`.
    pub(crate) fn number_optional(
        &self,
        key: &str,
        range: Range,
        unit: &str,
    ) -> Result<Option<f64>, ScenarioError> {
        self.get(key)
            .map(|v| self.checked(key, v, range, unit))
            .transpose()
    }

    /// A number with a default.
    pub(crate) fn number_or(
        &self,
        key: &str,
        default: f64,
        range: Range,
        unit: &str,
    ) -> Result<f64, ScenarioError> {
        Ok(self.number_optional(key, range, unit)?.unwrap_or(default))
    }

    fn checked(
        &self,
        key: &str,
        v: &Value,
        range: Range,
        unit: &str,
    ) -> Result<f64, ScenarioError> {
        let x = self.number(key, v)?;
        range
            .check(x)
            .map(|_| x)
            .map_err(|m| self.error(key, format!("= {}: {m} ({unit})", shown(x))))
    }

    /// An integer in [lo, hi] (a float with an integral value is accepted).
    pub(crate) fn integer_or(
        &self,
        key: &str,
        default: u64,
        lo: u64,
        hi: u64,
    ) -> Result<u64, ScenarioError> {
        let Some(v) = self.get(key) else {
            return Ok(default);
        };
        let x = match v {
            Value::Integer(i) => *i as f64,
            Value::Float(f) if f.fract() == 0.0 => *f,
            other => {
                return Err(self.error(
                    key,
                    format!("expected an integer, found {}", type_name(other)),
                ));
            }
        };
        if !(lo as f64..=hi as f64).contains(&x) {
            return Err(self.error(
                key,
                format!(
                    "= {}: must be an integer in [{}, {}]",
                    shown(x),
                    shown(lo as f64),
                    shown(hi as f64)
                ),
            ));
        }
        Ok(x as u64)
    }

    /// A boolean with a default.
    pub(crate) fn bool_or(&self, key: &str, default: bool) -> Result<bool, ScenarioError> {
        match self.get(key) {
            None => Ok(default),
            Some(Value::Boolean(b)) => Ok(*b),
            Some(other) => Err(self.error(
                key,
                format!("expected true or false, found {}", type_name(other)),
            )),
        }
    }

    /// A string that must be one of `choices`, with a default.
    pub(crate) fn choice_or(
        &self,
        key: &str,
        default: &'static str,
        choices: &[&'static str],
    ) -> Result<&'static str, ScenarioError> {
        let Some(v) = self.get(key) else {
            return Ok(default);
        };
        let list = choices
            .iter()
            .map(|c| format!("\"{c}\""))
            .collect::<Vec<_>>()
            .join(", ");
        match v {
            Value::String(s) => choices
                .iter()
                .find(|c| **c == s.as_str())
                .copied()
                .ok_or_else(|| self.error(key, format!("= {}: must be one of {list}", quoted(s)))),
            other => Err(self.error(
                key,
                format!("expected one of {list}, found {}", type_name(other)),
            )),
        }
    }

    /// A pair of finite numbers, with a default.
    pub(crate) fn pair_or(
        &self,
        key: &str,
        default: [f64; 2],
        unit: &str,
    ) -> Result<[f64; 2], ScenarioError> {
        let Some(v) = self.get(key) else {
            return Ok(default);
        };
        let values = self.numbers(key, v, unit)?;
        if values.len() != 2 {
            return Err(self.error(
                key,
                format!(
                    "expected an array of 2 numbers ({unit}), found {}",
                    values.len()
                ),
            ));
        }
        Ok([values[0], values[1]])
    }

    /// A required pair.
    pub(crate) fn pair_required(&self, key: &str, unit: &str) -> Result<[f64; 2], ScenarioError> {
        if !self.has(key) {
            return Err(self.error(key, format!("missing (required, [x0, y0] in {unit})")));
        }
        self.pair_or(key, [0.0; 2], unit)
    }

    /// Polynomial coefficients c_0, c_1, ... (default: zero), at most
    /// [`MAX_POLYNOMIAL_TERMS`] of them.
    pub(crate) fn polynomial(&self, key: &str, unit: &str) -> Result<Polynomial, ScenarioError> {
        match self.get(key) {
            None => Ok(Polynomial::zero()),
            Some(Value::Array(items)) if items.len() > MAX_POLYNOMIAL_TERMS => Err(self.error(
                key,
                format!(
                    "has {} coefficients: at most {MAX_POLYNOMIAL_TERMS} (degree {}) are allowed",
                    items.len(),
                    MAX_POLYNOMIAL_TERMS - 1
                ),
            )),
            Some(v) => Ok(Polynomial::new(self.numbers(key, v, unit)?)),
        }
    }

    fn numbers(&self, key: &str, v: &Value, unit: &str) -> Result<Vec<f64>, ScenarioError> {
        let Value::Array(items) = v else {
            return Err(self.error(
                key,
                format!(
                    "expected an array of numbers ({unit}), found {}",
                    type_name(v)
                ),
            ));
        };
        items
            .iter()
            .enumerate()
            .map(|(i, item)| {
                let x = match item {
                    Value::Float(f) => *f,
                    Value::Integer(n) => *n as f64,
                    other => {
                        return Err(self.error(
                            &format!("{key}.{i}"),
                            format!("expected a number, found {}", type_name(other)),
                        ));
                    }
                };
                if x.is_finite() {
                    Ok(x)
                } else {
                    Err(self.error(
                        &format!("{key}.{i}"),
                        format!("= {}: must be a finite number ({unit})", shown(x)),
                    ))
                }
            })
            .collect()
    }

    /// Errors on the first key that is not in `allowed` (the section's schema).
    pub(crate) fn finish(&self, allowed: &[&str]) -> Result<(), ScenarioError> {
        for key in self.table.keys() {
            if !allowed.contains(&key.as_str()) {
                return Err(self.error(
                    &bare_or_quoted(key),
                    format!("unknown key (allowed here: {})", allowed.join(", ")),
                ));
            }
        }
        Ok(())
    }
}

/// A number for a message, as a reader of the file would write it: the shorter of the
/// plain and the scientific form of the shortest representation that reads back to
/// the same double (`1e300`, not 301 digits; `0.725`, `6.5e10`, `2.67e-10`, `10000001`).
pub(crate) fn shown(x: f64) -> String {
    let plain = format!("{x}");
    let scientific = format!("{x:e}");
    if scientific.len() < plain.len() {
        scientific
    } else {
        plain
    }
}

/// A string from the file for a one-line message: in double quotes, control characters
/// escaped, cut after 40 characters.
fn quoted(text: &str) -> String {
    const SHOWN: usize = 40;
    let cut: String = text.chars().take(SHOWN).collect();
    let more = if text.chars().nth(SHOWN).is_some() {
        "…"
    } else {
        ""
    };
    format!("{cut:?}{more}")
}

/// A key as TOML writes it: bare when it can be, else [`quoted`].
fn bare_or_quoted(key: &str) -> String {
    let bare = !key.is_empty()
        && key
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-');
    if bare { key.to_string() } else { quoted(key) }
}

#[cfg(test)]
mod tests {
    use super::shown;

    #[test]
    fn numbers_in_messages_are_short_and_read_back() {
        // Regression (issue 11): `length = 1e300` was echoed with 301 digits.
        for (x, text) in [
            (1e300, "1e300"),
            (-1e-300, "-1e-300"),
            (0.725, "0.725"),
            (6.5e10, "6.5e10"),
            (2.67e-10, "2.67e-10"),
            (10_000_000.0, "1e7"),
            (10_000_001.0, "10000001"),
            (1e-4, "1e-4"),
            (0.0, "0"),
            (f64::INFINITY, "inf"),
            (123456.5, "123456.5"),
        ] {
            assert_eq!(shown(x), text);
            if x.is_finite() {
                assert_eq!(text.parse::<f64>().unwrap().to_bits(), x.to_bits());
            }
        }
    }
}

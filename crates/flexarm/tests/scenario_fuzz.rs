//! A structured fuzz test of the scenario reader (issue 11): random TOML documents over
//! the scenario schema, and random mutations of the shipped `scenarios/*.toml` texts.
//! Whatever the input, the reader must not panic, and every error must name a key (a
//! dotted path) or a line of the file, on one line.
//!
//! The normal run checks a few thousand cases of each kind; the ignored
//! `scenario_reader_survives_a_hundred_thousand_cases_of_each_kind` checks 10⁵ of each
//! (`cargo test -p flexarm --release --test scenario_fuzz -- --ignored`).

use flexarm::scenario::{Scenario, ScenarioError};
use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::{Config, TestCaseError, TestRunner};
use std::path::Path;
use toml::{Table, Value};

/// The schema: sections and their keys (`event.impulses` and `event.detachment` are
/// sub-tables of `event`).
const SCHEMA: [(&str, &[&str]); 12] = [
    (
        "arm",
        &[
            "length",
            "linear_density",
            "youngs_modulus",
            "area_moment",
            "area",
            "hub_inertia",
            "tip_mass",
            "face_half_width",
        ],
    ),
    ("object", &["mass", "velocity", "fixed", "radius"]),
    (
        "pre_impact",
        &["joint_angle", "joint_rate", "deflection", "deflection_rate"],
    ),
    (
        "event",
        &[
            "type",
            "restitution",
            "tangential",
            "friction_coefficient",
            "restitution_law",
            "impulses",
            "detachment",
        ],
    ),
    ("event.impulses", &["joint", "tip", "object", "distributed"]),
    ("event.detachment", &["impulse", "static_friction"]),
    ("discretization", &["elements"]),
    (
        "simulation",
        &[
            "duration",
            "sample_rate",
            "integrator",
            "rtol",
            "atol",
            "model",
            "initial_state",
            "max_step",
            "max_steps",
        ],
    ),
    (
        "friction",
        &["coulomb_torque", "static_torque", "viscous", "stick_band"],
    ),
    ("damping", &["mass_coefficient", "stiffness_coefficient"]),
    ("hub", &["motion", "spin_rate", "spin_up_time"]),
    ("control", &["torque", "stiffness", "damping", "set_angle"]),
];

/// Every string value the schema knows, and a few it does not.
const WORDS: [&str; 23] = [
    "capture",
    "coulomb",
    "energetic",
    "newton",
    "collision",
    "impulse",
    "frictionless",
    "stick",
    "auto",
    "exact",
    "dopri5",
    "dop853",
    "linear",
    "paper",
    "stiffened",
    "continuous",
    "finite_element",
    "projected",
    "free",
    "spin_up",
    "",
    "Exact",
    "radau5",
];

/// Floats at the edges: non-finite, signed zero, subnormal, huge, tiny, near the ranges.
const FLOATS: [f64; 20] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    -0.0,
    0.0,
    5e-324,
    f64::MIN_POSITIVE,
    1e-300,
    1e300,
    f64::MAX,
    -f64::MAX,
    1.0,
    -1.0,
    0.5,
    0.999,
    1.0000000000000002,
    1e-15,
    1e7,
    1e16,
    1e20,
];

fn leaf() -> impl Strategy<Value = Value> {
    prop_oneof![
        1 => any::<bool>().prop_map(Value::Boolean),
        1 => any::<i64>().prop_map(Value::Integer),
        2 => (-3i64..30).prop_map(Value::Integer),
        3 => prop::sample::select(FLOATS.to_vec()).prop_map(Value::Float),
        1 => any::<f64>().prop_map(Value::Float),
        3 => (-2.0f64..2.0).prop_map(Value::Float),
        2 => prop::sample::select(WORDS.to_vec()).prop_map(|w| Value::String(w.into())),
        1 => "[a-z_.]{0,6}".prop_map(Value::String),
        1 => Just(Value::Datetime("1979-05-27T07:32:00Z".parse().unwrap())),
    ]
}

/// A key: one of the schema's (of any section: misplaced keys too) or a random one.
fn key() -> impl Strategy<Value = String> {
    let known: Vec<&'static str> = SCHEMA
        .iter()
        .flat_map(|(_, keys)| keys.iter().copied())
        .collect();
    prop_oneof![
        4 => prop::sample::select(known).prop_map(str::to_string),
        1 => "[a-z_]{1,8}",
        1 => prop::sample::select(vec!["a\nb", "é", "a.b", "", " ", "\"", "\u{0}", "x\u{7f}y"])
            .prop_map(str::to_string),
    ]
}

fn value() -> impl Strategy<Value = Value> {
    leaf().prop_recursive(3, 24, 5, |inner| {
        prop_oneof![
            1 => prop::collection::vec(inner.clone(), 0..5).prop_map(Value::Array),
            // Polynomial- and pair-like arrays of numbers.
            1 => prop::collection::vec(prop::sample::select(FLOATS.to_vec()), 0..5)
                .prop_map(|v| Value::Array(v.into_iter().map(Value::Float).collect())),
            1 => prop::collection::vec((key(), inner), 0..4)
                .prop_map(|kv| Value::Table(kv.into_iter().collect())),
        ]
    })
}

/// One structured edit of a scenario table.
#[derive(Debug, Clone)]
enum Edit {
    /// Remove a key of a section (or the section itself).
    Remove { section: Index, key: Option<Index> },
    /// Set a key of a section to a value (creating the section).
    Set {
        section: Index,
        key: Index,
        value: Value,
    },
    /// Set a random key at the top level or in a section.
    Stray {
        section: Option<Index>,
        key: String,
        value: Value,
    },
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        1 => (any::<Index>(), prop::option::of(any::<Index>()))
            .prop_map(|(section, key)| Edit::Remove { section, key }),
        4 => (any::<Index>(), any::<Index>(), value())
            .prop_map(|(section, key, value)| Edit::Set { section, key, value }),
        1 => (prop::option::of(any::<Index>()), key(), value())
            .prop_map(|(section, key, value)| Edit::Stray { section, key, value }),
    ]
}

/// The table of a (dotted) section, created as needed; None when a non-table is in the way.
fn section_mut<'a>(root: &'a mut Table, path: &str) -> Option<&'a mut Table> {
    let mut table = root;
    for part in path.split('.') {
        let v = table
            .entry(part.to_string())
            .or_insert_with(|| Value::Table(Table::new()));
        table = v.as_table_mut()?;
    }
    Some(table)
}

fn apply(root: &mut Table, edit: &Edit) {
    match edit {
        Edit::Remove { section, key } => {
            let (path, keys) = section.get(&SCHEMA);
            match key {
                None => {
                    let (parent, last) = match path.rsplit_once('.') {
                        Some((p, l)) => (section_mut(root, p), l),
                        None => (Some(&mut *root), *path),
                    };
                    if let Some(t) = parent {
                        t.remove(last);
                    }
                }
                Some(k) => {
                    if let Some(t) = section_mut(root, path) {
                        t.remove(*k.get(keys));
                    }
                }
            }
        }
        Edit::Set {
            section,
            key,
            value,
        } => {
            let (path, keys) = section.get(&SCHEMA);
            if let Some(t) = section_mut(root, path) {
                t.insert(key.get(keys).to_string(), value.clone());
            }
        }
        Edit::Stray {
            section,
            key,
            value,
        } => {
            let target = match section {
                Some(s) => section_mut(root, s.get(&SCHEMA).0),
                None => Some(root),
            };
            if let Some(t) = target {
                t.insert(key.clone(), value.clone());
            }
        }
    }
}

/// The property: an error names a key or a line, on one line.
fn check(result: Result<Scenario, ScenarioError>, input: &str) -> Result<(), TestCaseError> {
    let Err(e) = result else {
        return Ok(());
    };
    let text = e.to_string();
    prop_assert!(
        !e.key.is_empty() || e.message.contains("line "),
        "an error naming neither a key nor a line: {text}\ninput:\n{input}"
    );
    prop_assert!(
        !text.contains(|c: char| c.is_control()),
        "an error with a line break or control character: {text:?}"
    );
    prop_assert!(
        text.len() < 1000,
        "an error of {} bytes: {text:?}",
        text.len()
    );
    prop_assert!(!e.message.is_empty(), "an empty message for {}", e.key);
    Ok(())
}

/// The shipped scenarios' texts.
fn shipped() -> Vec<(String, String)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let mut files: Vec<(String, String)> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read_to_string(&p).unwrap())
        })
        .collect();
    files.sort();
    assert!(files.len() >= 5, "{files:?}");
    files
}

/// Random documents: a shipped scenario's table (or an empty one) under random edits,
/// read both as a table (the sweep's path) and as TOML text.
fn random_documents(cases: u32) {
    let bases: Vec<Table> = shipped()
        .iter()
        .map(|(_, text)| text.parse::<Table>().unwrap())
        .chain(std::iter::once(Table::new()))
        .collect();
    let strategy = (
        prop::sample::select(bases),
        prop::collection::vec(edit(), 0..10),
    );
    let mut runner = TestRunner::new(Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    });
    runner
        .run(&strategy, |(mut table, edits)| {
            for e in &edits {
                apply(&mut table, e);
            }
            let shown = format!("{table:?}");
            check(Scenario::from_table(&table, "fuzz.toml"), &shown)?;
            if let Ok(text) = toml::to_string(&table) {
                check(Scenario::from_toml_str(&text, "fuzz.toml"), &text)?;
            }
            Ok(())
        })
        .unwrap();
}

/// One textual mutation of a scenario file.
#[derive(Debug, Clone)]
enum Mutation {
    DeleteLine(Index),
    DuplicateLine(Index),
    SwapLines(Index, Index),
    /// Replace the value after the `=` of a line.
    ReplaceValue(Index, &'static str),
    Insert(Index, &'static str),
    Truncate(Index),
    /// Flip one byte (kept only when the result is UTF-8).
    Flip(Index, u8),
}

const VALUES: [&str; 34] = [
    "1e400",
    "-1e400",
    "nan",
    "inf",
    "-inf",
    "-0",
    "0",
    "1e-320",
    "9223372036854775807",
    "9223372036854775808",
    "-9223372036854775809",
    "0x7fffffffffffffff",
    "1_000",
    "01",
    "1.",
    ".5",
    "\"x\"",
    "'exact'",
    "true",
    "[]",
    "[1, 2, 3]",
    "[0, 0, 1e308, 1e308]",
    "[0.0, -0.76, 3]",
    "{}",
    "{ a = 1 }",
    "1979-05-27",
    "[[]]",
    "1e308",
    "5e-324",
    "10000001",
    "1e7",
    "\"\"\"multi\nline\"\"\"",
    "[\"a\", 1]",
    "",
];

const INSERTS: [&str; 16] = [
    "\n",
    "=",
    "[",
    "]",
    "\"",
    "#",
    "\n[arm]\n",
    "\n[event.impulses]\n",
    "\n[[arm]]\n",
    "\nlength = 1\n",
    "\nobject.mass = 1\n",
    "é",
    "\u{0}",
    ",",
    "{",
    "\u{feff}",
];

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        1 => any::<Index>().prop_map(Mutation::DeleteLine),
        1 => any::<Index>().prop_map(Mutation::DuplicateLine),
        1 => (any::<Index>(), any::<Index>()).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        4 => (any::<Index>(), prop::sample::select(VALUES.to_vec()))
            .prop_map(|(i, v)| Mutation::ReplaceValue(i, v)),
        2 => (any::<Index>(), prop::sample::select(INSERTS.to_vec()))
            .prop_map(|(i, s)| Mutation::Insert(i, s)),
        1 => any::<Index>().prop_map(Mutation::Truncate),
        1 => (any::<Index>(), any::<u8>()).prop_map(|(i, b)| Mutation::Flip(i, b)),
    ]
}

/// Byte offset `i` moved back to a character boundary of `text`.
fn boundary(text: &str, i: usize) -> usize {
    (0..=i.min(text.len()))
        .rev()
        .find(|&k| text.is_char_boundary(k))
        .unwrap_or(0)
}

fn mutate(text: &str, m: &Mutation) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let joined = |lines: Vec<String>| lines.join("\n") + "\n";
    if lines.is_empty() {
        lines.push(String::new());
    }
    match m {
        Mutation::DeleteLine(i) => {
            lines.remove(i.index(lines.len()));
            joined(lines)
        }
        Mutation::DuplicateLine(i) => {
            let k = i.index(lines.len());
            lines.insert(k, lines[k].clone());
            joined(lines)
        }
        Mutation::SwapLines(a, b) => {
            let n = lines.len();
            lines.swap(a.index(n), b.index(n));
            joined(lines)
        }
        Mutation::ReplaceValue(i, v) => {
            // The i-th line that assigns a value.
            let assigning: Vec<usize> = (0..lines.len())
                .filter(|&k| !lines[k].trim_start().starts_with('#') && lines[k].contains('='))
                .collect();
            if !assigning.is_empty() {
                let k = assigning[i.index(assigning.len())];
                let (head, _) = lines[k].split_once('=').unwrap();
                lines[k] = format!("{head}= {v}");
            }
            joined(lines)
        }
        Mutation::Insert(i, s) => {
            let at = boundary(text, i.index(text.len() + 1));
            format!("{}{s}{}", &text[..at], &text[at..])
        }
        Mutation::Truncate(i) => {
            let at = boundary(text, i.index(text.len() + 1));
            text[..at].to_string()
        }
        Mutation::Flip(i, b) => {
            let mut bytes = text.as_bytes().to_vec();
            if !bytes.is_empty() {
                let k = i.index(bytes.len());
                bytes[k] = *b;
            }
            String::from_utf8(bytes).unwrap_or_else(|_| text.to_string())
        }
    }
}

/// Random mutations (one to four) of the shipped scenario files.
fn mutated_files(cases: u32) {
    let files = shipped();
    let strategy = (
        prop::sample::select(files),
        prop::collection::vec(mutation(), 1..5),
    );
    let mut runner = TestRunner::new(Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    });
    runner
        .run(&strategy, |((name, text), mutations)| {
            let mut text = text;
            for m in &mutations {
                text = mutate(&text, m);
            }
            check(Scenario::from_toml_str(&text, &name), &text)
        })
        .unwrap();
}

#[test]
fn the_shipped_scenarios_are_read() {
    for (name, text) in shipped() {
        Scenario::from_toml_str(&text, &name).unwrap_or_else(|e| panic!("{e}"));
    }
}

#[test]
fn random_documents_never_panic_and_errors_name_a_key_or_a_line() {
    random_documents(3000);
}

#[test]
fn mutated_scenarios_never_panic_and_errors_name_a_key_or_a_line() {
    mutated_files(3000);
}

#[test]
#[ignore = "10⁵ cases of each kind: run with --ignored (about 30 s)"]
fn scenario_reader_survives_a_hundred_thousand_cases_of_each_kind() {
    random_documents(100_000);
    mutated_files(100_000);
}

// ---- What the fuzz test found or the issue names -------------------------------------

#[test]
fn polynomial_keys_take_at_most_a_hundred_coefficients() {
    let paper = flexarm::scenario::PAPER_SCENARIO;
    let list = |n: usize| format!("[{}]", vec!["0"; n].join(", "));
    for (from, key) in [
        ("deflection = []", "pre_impact.deflection"),
        ("deflection_rate = []", "pre_impact.deflection_rate"),
        ("distributed = []", "event.impulses.distributed"),
    ] {
        let name = from.split(' ').next().unwrap();
        let at = |n: usize| paper.replacen(from, &format!("{name} = {}", list(n)), 1);
        Scenario::from_toml_str(&at(100), "p.toml").unwrap();
        let e = Scenario::from_toml_str(&at(101), "p.toml").unwrap_err();
        assert_eq!(e.key, key);
        assert_eq!(
            e.message,
            "has 101 coefficients: at most 100 (degree 99) are allowed"
        );
    }
}

#[test]
fn strings_and_keys_from_the_file_are_echoed_on_one_line() {
    // A multi-line string value used to break the one-line error.
    let paper = flexarm::scenario::PAPER_SCENARIO;
    let text = paper.replacen("type = \"capture\"", "type = \"\"\"multi\nline\"\"\"", 1);
    let e = Scenario::from_toml_str(&text, "p.toml").unwrap_err();
    assert_eq!(
        e.to_string(),
        "p.toml: event.type: = \"multi\\nline\": must be one of \"capture\", \"collision\", \"impulse\""
    );
    let text = paper.replacen("[arm]", "[arm]\n\"odd\\nkey\" = 1", 1);
    let e = Scenario::from_toml_str(&text, "p.toml").unwrap_err();
    assert_eq!(e.key, "arm.\"odd\\nkey\"");
    let long = "x".repeat(10_000);
    let text = paper.replacen("type = \"capture\"", &format!("type = \"{long}\""), 1);
    let e = Scenario::from_toml_str(&text, "p.toml").unwrap_err();
    assert!(e.message.len() < 200, "{}", e.message);
    assert!(
        e.message.contains(&format!("\"{}\"…", "x".repeat(40))),
        "{}",
        e.message
    );
}

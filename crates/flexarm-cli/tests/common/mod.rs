//! Helpers shared by the end-to-end tests of the `flexarm` binary.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the binary with `args`.
pub fn flexarm(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_flexarm"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// Runs the binary, requires success and parses stdout as JSON.
pub fn json(args: &[&str]) -> serde_json::Value {
    let out = flexarm(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("valid JSON on stdout")
}

/// The shipped paper scenario's text.
pub fn paper_text() -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper-capture.toml"),
    )
    .unwrap()
}

/// A scratch directory for this test process (`tag` keeps test files apart).
pub fn scratch(tag: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("flexarm-cli-{tag}-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

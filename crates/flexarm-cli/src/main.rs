//! The `flexarm` command-line tool.
mod plot;

fn main() {}

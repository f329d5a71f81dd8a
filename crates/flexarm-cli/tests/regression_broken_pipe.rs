//! Regression: `flexarm convergence | head -3` panicked ("failed printing to stdout:
//! Broken pipe") once the reader had closed the pipe. A closed stdout now ends the run
//! quietly with status 141 (128 + SIGPIPE), as for any Unix tool.

use std::process::{Command, Stdio};

#[test]
fn a_closed_stdout_ends_the_run_quietly() {
    for args in [
        &["convergence"][..],
        &["impulse"][..],
        &["modes", "--count", "3"][..],
    ] {
        // The read end is closed before the child starts: its first write meets a broken
        // pipe however the two processes are scheduled (closing it after the spawn raced
        // with a child that wrote everything first on a loaded machine).
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let child = Command::new(env!("CARGO_BIN_EXE_flexarm"))
            .args(args)
            .stdout(Stdio::from(writer))
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert_eq!(out.status.code(), Some(141), "{args:?}: {stderr}");
    }
}

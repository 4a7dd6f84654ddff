//! What every test module needs: the binary, the demo scene, the repository, scratch
//! directories, and running `nbv` with its output captured.

use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Output, Stdio};

use serde_json::Value;

/// The `nbv` binary under test.
pub(crate) const NBV: &str = env!("CARGO_BIN_EXE_nbv");

/// The repository's root.
pub(crate) fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `examples/scenes/demo.json`.
pub(crate) fn demo_path() -> PathBuf {
    repo_root().join("examples/scenes/demo.json")
}

/// `examples/scenes/demo.json`, as a command-line argument.
pub(crate) fn demo() -> String {
    demo_path().to_str().expect("utf-8 path").to_owned()
}

/// The scratch directory `name` in the test build's temporary directory, created.
pub(crate) fn temp_dir(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// The scratch directory `name`, emptied of what an earlier run left.
pub(crate) fn fresh_dir(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// `nbv ARGS`, its stdout and stderr captured.
pub(crate) fn run(args: &[&str]) -> Output {
    Command::new(NBV).args(args).output().expect("nbv runs")
}

/// `nbv ARGS` with `stdin` on its standard input.
pub(crate) fn run_stdin(args: &[&str], stdin: &str) -> Output {
    let mut child = Command::new(NBV)
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("nbv runs");
    if let Some(mut pipe) = child.stdin.take() {
        // A command that does not read stdin may have exited already.
        let _ = pipe.write_all(stdin.as_bytes());
    }
    child.wait_with_output().expect("nbv finishes")
}

/// Bytes of an output stream as text.
pub(crate) fn text(bytes: &[u8]) -> String {
    String::from_utf8(bytes.to_vec()).expect("utf-8")
}

/// The stdout of `nbv ARGS`, which must succeed.
pub(crate) fn ok(args: &[&str]) -> Vec<u8> {
    let out = run(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

/// The JSON stdout of `nbv ARGS`, which must succeed.
pub(crate) fn ok_json(args: &[&str]) -> Value {
    serde_json::from_slice(&ok(args))
        .unwrap_or_else(|e| panic!("{args:?}: stdout is not JSON: {e}"))
}

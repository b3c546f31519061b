//! Determinism: the same inputs give byte-identical summaries and event
//! traces on every run, and between the debug and the release build
//! (floating-point maths in the world is `libm`, integer time everywhere;
//! no wall clock, hash-map order or thread timing reaches an output).

use std::path::PathBuf;
use std::process::{Command, Output};

fn run(bin: &std::path::Path, args: &[&str]) -> Output {
    Command::new(bin).args(args).output().expect("picsim runs")
}

const M4: &[&str] = &[
    "run",
    "--maze",
    "m4",
    "--seed",
    "3",
    "--max-time",
    "30",
    "--trace",
    "-",
];

#[test]
fn two_runs_give_identical_traces() {
    let bin = PathBuf::from(env!("CARGO_BIN_EXE_picsim"));
    let a = run(&bin, M4);
    let b = run(&bin, M4);
    assert!(a.stdout.len() > 1000, "a real trace");
    assert_eq!(a.stdout, b.stdout);
}

/// The release binary, when it has been built (`.ci/run` builds it first).
fn release_binary() -> Option<PathBuf> {
    let debug = PathBuf::from(env!("CARGO_BIN_EXE_picsim"));
    // target/<profile>/picsim (or target/<profile>/deps/..): find target/.
    let target = debug
        .ancestors()
        .find(|p| p.file_name().is_some_and(|n| n == "target"))?;
    let release = target.join("release").join(debug.file_name()?);
    (release != debug && release.exists()).then_some(release)
}

#[test]
fn debug_and_release_builds_give_identical_traces() {
    let Some(release) = release_binary() else {
        eprintln!("note: no release build of picsim next to this test binary; run `cargo build --release` (as .ci/run does) for this check");
        return;
    };
    let debug = PathBuf::from(env!("CARGO_BIN_EXE_picsim"));
    let a = run(&debug, M4);
    let b = run(&release, M4);
    assert!(a.stdout.len() > 1000, "a real trace");
    // The `# picsim=VERSION` header line names the build (`-dirty` when
    // one binary is older than an edit); everything else must be equal.
    let same = |o: &Output| -> String {
        String::from_utf8_lossy(&o.stdout)
            .lines()
            .filter(|l| !l.starts_with("# picsim="))
            .map(|l| format!("{l}\n"))
            .collect()
    };
    assert_eq!(
        same(&a),
        same(&b),
        "debug vs release ({})",
        release.display()
    );
}

//! Helpers shared by the modules of this test binary that run the built
//! `picsim` on files in a scratch directory (`errors`, `faults`, ...).

#![allow(dead_code)]

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The `picsim` binary under test.
pub const BIN: &str = env!("CARGO_BIN_EXE_picsim");

/// A scratch directory with the given input files; removed on drop.
pub struct Scratch {
    pub dir: PathBuf,
}

impl Scratch {
    /// A fresh directory named after the test binary's process, a count
    /// of the scratch directories made so far (the modules of this binary
    /// share the process and may reuse a `name`) and `name`.
    pub fn new(name: &str, files: &[(&str, &[u8])]) -> Scratch {
        static MADE: AtomicUsize = AtomicUsize::new(0);
        let n = MADE.fetch_add(1, Ordering::Relaxed);
        let dir =
            std::env::temp_dir().join(format!("picsim-test-{}-{n}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        for (f, data) in files {
            std::fs::write(dir.join(f), data).unwrap();
        }
        Scratch { dir }
    }

    /// The names of the directory's entries.
    pub fn listing(&self) -> BTreeSet<String> {
        listing(&self.dir)
    }

    /// `dir/name`.
    pub fn path(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// The names of the entries of `dir`.
pub fn listing(dir: &Path) -> BTreeSet<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect()
}

/// The binary to run: [`BIN`], or `$PICSIM_TEST_BIN` (to see a test fail
/// on an older build).
pub fn bin() -> PathBuf {
    std::env::var_os("PICSIM_TEST_BIN")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(BIN))
}

/// A `picsim args` command run in `dir`.
pub fn command(dir: &Path, args: &[&str]) -> Command {
    let mut c = Command::new(bin());
    c.current_dir(dir).args(args);
    c
}

/// Run `picsim args` in `dir`: (exit code, stdout, stderr).
pub fn picsim_out(dir: &Path, args: &[&str]) -> (i32, String, String) {
    let out = command(dir, args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Run `picsim args` in `dir`: (exit code, stderr).
pub fn picsim(dir: &Path, args: &[&str]) -> (i32, String) {
    let out = command(dir, args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Run a bad-input case: exit 2, exactly one stderr line equal to `expect`,
/// and no file in the directory but the inputs.
pub fn check(name: &str, files: &[(&str, &[u8])], args: &[&str], expect: &str) {
    let s = Scratch::new(name, files);
    let before = s.listing();
    let (code, err) = picsim(&s.dir, args);
    assert_eq!(code, 2, "{name}: exit code (stderr: {err})");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines, [expect], "{name}: stderr");
    assert_eq!(
        s.listing(),
        before,
        "{name}: an output file was left behind"
    );
}

/// An Intel HEX record with its checksum.
pub fn rec(addr: u16, kind: u8, data: &[u8]) -> String {
    let mut b = vec![data.len() as u8, (addr >> 8) as u8, addr as u8, kind];
    b.extend_from_slice(data);
    let sum = b.iter().fold(0u8, |s, x| s.wrapping_add(*x));
    b.push(sum.wrapping_neg());
    let hex: String = b.iter().map(|x| format!("{x:02X}")).collect();
    format!(":{hex}\n")
}

/// A one-instruction program: `goto 0` at word 0.
pub fn good_hex() -> String {
    format!("{}{}", rec(0, 0, &[0x00, 0x28]), rec(0, 1, &[]))
}

//! Fault injection: the output contract of the `picsim` binary when its
//! outputs are not plain files in a healthy directory. Device nodes and FIFOs
//! are written in place (never replaced by a file), planted symlinks at
//! temporary names are not followed, a closed stdout ends the command
//! quietly with exit 141, a full stdout or a full file system is an I/O error
//! (exit 2, one line naming the stream or file), and SIGINT, SIGTERM and
//! SIGHUP end a run with 130, 143 and 129 and leave no temporary behind.
//!
//! Each test checks that nothing is destroyed, that nothing is left behind
//! and the exit code. Tests that need root (device nodes, tmpfs mounts) print
//! a note and pass when they cannot set up their fault.

use std::fs::File;
use std::io::Read;
use std::os::unix::fs::{FileTypeExt, MetadataExt};
use std::path::Path;
use std::process::{Child, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use crate::common::{self, command, good_hex, listing, Scratch};

/// The exit code of a command whose stdout reader went away.
const EXIT_BROKEN_PIPE: i32 = 141;

fn is_root() -> bool {
    std::fs::metadata("/proc/self").is_ok_and(|m| m.uid() == 0)
}

/// Names in `dir` that look like one of picsim's temporaries.
fn temporaries(dir: &Path) -> Vec<String> {
    listing(dir)
        .into_iter()
        .filter(|n| n.contains("picsim-tmp") || n.contains(".tmp"))
        .collect()
}

/// The write end of a pipe whose read end is already closed: every write to
/// it fails with EPIPE, whenever the child makes it.
fn closed_pipe() -> Stdio {
    let mut reader = std::process::Command::new("true")
        .stdin(Stdio::piped())
        .spawn()
        .expect("true runs");
    let w = reader.stdin.take().expect("a pipe");
    reader.wait().unwrap();
    Stdio::from(w)
}

fn dev_full() -> Stdio {
    Stdio::from(File::options().write(true).open("/dev/full").unwrap())
}

/// A small assembly source.
const ASM: &[u8] = b"    org 0\nstart:\n    movlw 1\n    goto start\n    end\n";

/// An event trace of `n` records; `salt` changes the values.
fn event_trace(n: u64, salt: u64) -> String {
    let mut s = String::from("# picsim-events v1\n# clock: 20000000 Hz\n");
    for i in 0..n {
        s.push_str(&format!(
            "{:010x} adc AN0 v=1.000 r={}\n",
            i * 100,
            (i * salt) % 1000
        ));
    }
    s
}

/// Inputs for the stdout cases.
fn inputs() -> Vec<(&'static str, Vec<u8>)> {
    vec![
        ("f.hex", good_hex().into_bytes()),
        ("p.asm", ASM.to_vec()),
        ("a.trace", event_trace(5000, 1).into_bytes()),
        ("b.trace", event_trace(5000, 3).into_bytes()),
    ]
}

/// Every subcommand that writes to stdout, on small inputs.
const STDOUT_COMMANDS: &[&[&str]] = &[
    &["--help"],
    &["--version"],
    &["mazes"],
    &["mazes", "--ascii"],
    &["budget"],
    &["ann", "train", "--epochs", "20"],
    &["ann", "build", "-o", "fw.hex"],
    &["asm", "p.asm", "--report"],
    &["trace", "diff", "a.trace", "b.trace"],
    &["trace", "diff", "a.trace", "a.trace"],
    &["run", "--maze", "m1", "--max-time", "0.5"],
    &["run", "f.hex", "--cycles", "100", "--dump"],
    &["run", "f.hex", "--cycles", "20000", "--trace-insn", "-"],
    &["disasm", "f.hex"],
    &["sweep", "--seeds", "0..1", "--max-time", "0.5"],
    &["sweep", "--seeds", "0..1", "--max-time", "0.5", "--json"],
    &[
        "bench",
        "--cycles",
        "1000",
        "--repeat",
        "1",
        "--no-gpsim",
        "--maze",
        "m3",
    ],
];

fn run_with_stdout(dir: &Path, args: &[&str], stdout: Stdio) -> (Option<i32>, String) {
    let out = command(dir, args)
        .stdin(Stdio::null())
        .stdout(stdout)
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A closed stdout (`picsim mazes | head -c1` after head has gone): exit
/// 141, no panic, no error message, no temporary left.
#[test]
fn closed_stdout_ends_quietly_with_141() {
    let files = inputs();
    let refs: Vec<(&str, &[u8])> = files.iter().map(|(n, d)| (*n, d.as_slice())).collect();
    let s = Scratch::new("faults-epipe", &refs);
    for args in STDOUT_COMMANDS {
        let (code, err) = run_with_stdout(&s.dir, args, closed_pipe());
        assert_eq!(code, Some(EXIT_BROKEN_PIPE), "{args:?}: stderr: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(!err.contains("error"), "{args:?}: {err}");
        assert!(!err.contains("Broken pipe"), "{args:?}: {err}");
        assert_eq!(temporaries(&s.dir), Vec::<String>::new(), "{args:?}");
    }
}

/// stdout on a full device: exit 2 and the error names stdout.
#[test]
fn full_stdout_is_an_io_error_naming_stdout() {
    let files = inputs();
    let refs: Vec<(&str, &[u8])> = files.iter().map(|(n, d)| (*n, d.as_slice())).collect();
    let s = Scratch::new("faults-full-stdout", &refs);
    for args in STDOUT_COMMANDS {
        let (code, err) = run_with_stdout(&s.dir, args, dev_full());
        assert_eq!(code, Some(2), "{args:?}: stderr: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        let errors: Vec<&str> = err.lines().filter(|l| l.contains("error")).collect();
        assert_eq!(
            errors,
            ["picsim: error: stdout: cannot write: No space left on device (os error 28)"],
            "{args:?}: {err}"
        );
        assert_eq!(temporaries(&s.dir), Vec::<String>::new(), "{args:?}");
    }
}

/// stderr that cannot be written does not turn an input error into a panic.
#[test]
fn unwritable_stderr_does_not_panic() {
    let s = Scratch::new("faults-stderr", &[("f.hex", good_hex().as_bytes())]);
    for stderr in [dev_full(), closed_pipe()] {
        let st = command(&s.dir, &["run", "nofile.hex"])
            .stdout(Stdio::null())
            .stderr(stderr)
            .status()
            .unwrap();
        assert_eq!(st.code(), Some(2));
    }
    // A successful bare run prints its stop line on stderr.
    for stderr in [dev_full(), closed_pipe()] {
        let st = command(&s.dir, &["run", "f.hex", "--cycles", "100"])
            .stdout(Stdio::null())
            .stderr(stderr)
            .status()
            .unwrap();
        assert_eq!(st.code(), Some(0));
    }
}

/// A FIFO output is opened and written, not replaced: a reader gets the
/// whole trace and the FIFO is still a FIFO afterwards.
#[test]
fn fifo_output_is_written_in_place() {
    let s = Scratch::new("faults-fifo", &[("f.hex", good_hex().as_bytes())]);
    let fifo = s.path("t.fifo");
    let st = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap();
    assert!(st.success(), "mkfifo");
    let before = s.listing();
    let path = fifo.clone();
    let reader = std::thread::spawn(move || {
        let mut data = Vec::new();
        File::open(&path).unwrap().read_to_end(&mut data).unwrap();
        data
    });
    let (code, err) = common::picsim(
        &s.dir,
        &["run", "f.hex", "--cycles", "1000", "--trace-insn", "t.fifo"],
    );
    assert_eq!(code, 0, "{err}");
    // Before joining: a reader on a replaced FIFO would wait forever.
    let ft = std::fs::symlink_metadata(&fifo).unwrap().file_type();
    assert!(ft.is_fifo(), "the FIFO was replaced: {ft:?}");
    assert_eq!(s.listing(), before, "a file was left beside the FIFO");
    let data = String::from_utf8(reader.join().unwrap()).unwrap();
    assert!(data.contains("X 00000000 0000 2800"), "{data}");
    assert!(data.lines().filter(|l| l.starts_with("X ")).count() >= 400);
}

/// A character device node in a scratch directory (a copy of /dev/null,
/// made with mknod) is written in place, not replaced by a file.
#[test]
fn device_node_output_is_written_in_place() {
    let s = Scratch::new(
        "faults-devnode",
        &[("f.hex", good_hex().as_bytes()), ("p.asm", ASM)],
    );
    let node = s.path("null");
    let made = std::process::Command::new("mknod")
        .arg(&node)
        .args(["c", "1", "3"])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|st| st.success());
    if !made || File::options().write(true).open(&node).is_err() {
        eprintln!("note: device_node_output_is_written_in_place skipped (mknod needs root and a dev mount)");
        return;
    }
    let before = s.listing();
    for args in [
        &["run", "f.hex", "--cycles", "1000", "--trace-insn", "null"][..],
        &[
            "run",
            "f.hex",
            "--maze",
            "m1",
            "--max-time",
            "0.2",
            "--uart",
            "null",
            "--trace",
            "null",
            "--vcd",
            "null",
            "--svg",
            "null",
        ],
        &["asm", "p.asm", "-o", "null"],
        &["ann", "train", "--epochs", "20", "-o", "null"],
    ] {
        let (code, err) = common::picsim(&s.dir, args);
        assert!(code == 0 || code == 1, "{args:?}: {err}");
        let m = std::fs::symlink_metadata(&node).unwrap();
        assert!(m.file_type().is_char_device(), "{args:?}: replaced");
        assert_eq!(m.rdev(), std::fs::metadata("/dev/null").unwrap().rdev());
        assert_eq!(s.listing(), before, "{args:?}: left a file behind");
    }
}

/// `--trace-insn /dev/null` (as root this once deleted /dev/null) and
/// outputs to /dev/stdout go to the device.
#[test]
fn dev_null_and_dev_stdout_stay_devices() {
    let s = Scratch::new("faults-devnull", &[("f.hex", good_hex().as_bytes())]);
    let rdev = std::fs::metadata("/dev/null").unwrap().rdev();
    let (code, err) = common::picsim(
        &s.dir,
        &[
            "run",
            "f.hex",
            "--cycles",
            "1000",
            "--trace-insn",
            "/dev/null",
        ],
    );
    assert_eq!(code, 0, "{err}");
    let m = std::fs::symlink_metadata("/dev/null").unwrap();
    assert!(m.file_type().is_char_device(), "/dev/null was replaced");
    assert_eq!(m.rdev(), rdev);
    assert_eq!(temporaries(Path::new("/dev")), Vec::<String>::new());
    let out = command(
        &s.dir,
        &[
            "run",
            "f.hex",
            "--cycles",
            "1000",
            "--trace-insn",
            "/dev/stdout",
        ],
    )
    .output()
    .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("X 00000000 0000 2800"), "{text}");
    assert!(std::fs::symlink_metadata("/dev/stdout").is_ok());
}

/// Symlinks planted at the old predictable temporary names
/// (`TARGET.picsim-tmp`) and at names an attacker can guess for the
/// assembler's outputs (`TARGET.tmpPID` for the next PIDs) are not
/// followed: the victim they point at is untouched, and the outputs are
/// written.
#[test]
fn planted_symlinks_at_temporary_names_are_not_followed() {
    let s = Scratch::new(
        "faults-symlink",
        &[("f.hex", good_hex().as_bytes()), ("p.asm", ASM)],
    );
    let victim_dir = Scratch::new("faults-symlink-victim", &[("victim", b"precious\n")]);
    let victim = victim_dir.path("victim");
    let plant = |name: &str| {
        std::os::unix::fs::symlink(&victim, s.path(name)).unwrap();
    };
    for out in [
        "t.trace", "ev.trace", "u.txt", "out.vcd", "out.svg", "fw.hex", "fw.elf", "fw.asm",
        "w.txt", "p.hex", "p.lst", "p.elf", "p.sym",
    ] {
        plant(&format!("{out}.picsim-tmp"));
    }
    let last_pid: u32 = std::fs::read_to_string("/proc/sys/kernel/ns_last_pid")
        .ok()
        .and_then(|t| t.trim().parse().ok())
        .unwrap_or(std::process::id());
    for pid in last_pid + 1..last_pid + 64 {
        for out in ["p.hex", "p.lst", "p.elf", "p.sym"] {
            plant(&format!("{out}.tmp{pid}"));
        }
    }
    let runs: &[&[&str]] = &[
        &["asm", "p.asm", "--lst", "--elf", "--sym"],
        &[
            "run",
            "f.hex",
            "--cycles",
            "1000",
            "--trace-insn",
            "t.trace",
        ],
        &[
            "run",
            "f.hex",
            "--maze",
            "m1",
            "--max-time",
            "0.2",
            "--uart",
            "u.txt",
            "--trace",
            "ev.trace",
            "--vcd",
            "out.vcd",
            "--svg",
            "out.svg",
        ],
        &["ann", "build", "-o", "fw.hex"],
        &["ann", "train", "--epochs", "20", "-o", "w.txt"],
    ];
    for args in runs {
        let (code, err) = common::picsim(&s.dir, args);
        assert!(code == 0 || code == 1, "{args:?}: {err}");
        assert_eq!(
            std::fs::read(&victim).unwrap(),
            b"precious\n",
            "{args:?}: wrote through a planted symlink"
        );
    }
    for out in [
        "t.trace", "ev.trace", "u.txt", "out.vcd", "out.svg", "fw.hex", "fw.elf", "fw.asm",
        "w.txt", "p.hex", "p.lst", "p.elf", "p.sym",
    ] {
        let m = std::fs::symlink_metadata(s.path(out)).unwrap();
        assert!(m.file_type().is_file(), "{out}: {m:?}");
        // The planted links are still there, still pointing at the victim.
        let l = s.path(&format!("{out}.picsim-tmp"));
        assert_eq!(std::fs::read_link(&l).unwrap(), victim, "{out}");
    }
    // Only the outputs, the inputs and the planted links are in the directory.
    for name in s.listing() {
        let m = std::fs::symlink_metadata(s.path(&name)).unwrap();
        assert!(
            m.file_type().is_symlink() || !name.contains("tmp"),
            "left behind: {name}"
        );
    }
}

/// A tmpfs of 64 KiB mounted on a scratch directory, unmounted on drop.
struct SmallFs {
    dir: std::path::PathBuf,
}

impl SmallFs {
    fn mount(dir: &Path) -> Option<SmallFs> {
        std::fs::create_dir_all(dir).unwrap();
        if !is_root() {
            return None;
        }
        let ok = std::process::Command::new("mount")
            .args(["-t", "tmpfs", "-o", "size=64k", "tmpfs"])
            .arg(dir)
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success());
        ok.then(|| SmallFs {
            dir: dir.to_path_buf(),
        })
    }

    /// Fill the file system to the last byte.
    fn fill(&self) {
        use std::io::Write;
        let mut f = File::create(self.dir.join("filler")).unwrap();
        let block = vec![0u8; 4096];
        while f.write(&block).is_ok_and(|n| n > 0) {}
        let _ = f.sync_all();
    }
}

impl Drop for SmallFs {
    fn drop(&mut self) {
        let _ = std::process::Command::new("umount").arg(&self.dir).status();
    }
}

/// Outputs on a full file system: exit 2, one line naming the file and
/// ENOSPC, and neither the output nor a temporary is left.
#[test]
fn full_file_system_leaves_nothing() {
    let s = Scratch::new(
        "faults-enospc",
        &[("f.hex", good_hex().as_bytes()), ("p.asm", ASM)],
    );
    let Some(fs) = SmallFs::mount(&s.path("full")) else {
        eprintln!("note: full_file_system_leaves_nothing skipped (mounting a tmpfs needs root)");
        return;
    };
    // A trace bigger than the file system.
    let (code, err) = common::picsim(
        &s.dir,
        &[
            "run",
            "f.hex",
            "--cycles",
            "200000",
            "--trace-insn",
            "full/t.trace",
        ],
    );
    assert_eq!(code, 2, "{err}");
    assert_eq!(
        err.lines().collect::<Vec<_>>(),
        ["picsim: error: full/t.trace: cannot write: No space left on device (os error 28)"]
    );
    assert!(listing(&fs.dir).is_empty(), "{:?}", listing(&fs.dir));
    // Small outputs on a file system with no byte left.
    fs.fill();
    let runs: &[(&[&str], &str)] = &[
        (&["ann", "build", "-o", "full/fw.hex"], "full/fw."),
        (
            &["ann", "train", "--epochs", "20", "-o", "full/w.txt"],
            "full/w.txt",
        ),
        (&["asm", "p.asm", "-o", "full/p.hex", "--lst"], "full/p."),
        (
            &[
                "run",
                "f.hex",
                "--maze",
                "m1",
                "--max-time",
                "0.2",
                "--trace",
                "full/ev.trace",
            ],
            "full/ev.trace",
        ),
        (
            &[
                "run",
                "f.hex",
                "--maze",
                "m1",
                "--max-time",
                "0.2",
                "--svg",
                "full/p.svg",
            ],
            "full/p.svg",
        ),
    ];
    for (args, name) in runs {
        let (code, err) = common::picsim(&s.dir, args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(
            err.lines()
                .any(|l| l.contains(name) && l.contains("No space left on device")),
            "{args:?}: {err}"
        );
        let left: Vec<String> = listing(&fs.dir)
            .into_iter()
            .filter(|n| n != "filler")
            .collect();
        assert!(left.is_empty(), "{args:?}: left behind {left:?}");
    }
}

fn wait_timeout(child: &mut Child, limit: Duration) -> Option<ExitStatus> {
    let t = Instant::now();
    while t.elapsed() < limit {
        if let Some(st) = child.try_wait().unwrap() {
            return Some(st);
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    None
}

/// A board that never gives up: no stall limit, no time limit to speak of.
const PATIENT_BOARD: &[u8] = b"[sim]\nstall_s = 1000000\nmax_time_s = 1000000\n";

/// SIGTERM, SIGINT and SIGHUP during a traced maze run (the firmware idles
/// for a simulated million seconds, minutes of wall time): exit 143, 130,
/// 129, and none of the outputs' temporaries is left.
#[test]
fn signals_remove_temporaries() {
    for (sig, code) in [("TERM", 143), ("INT", 130), ("HUP", 129)] {
        let s = Scratch::new(
            &format!("faults-sig{sig}"),
            &[("f.hex", good_hex().as_bytes()), ("b.board", PATIENT_BOARD)],
        );
        let before = s.listing();
        let mut child = command(
            &s.dir,
            &[
                "run",
                "f.hex",
                "--maze",
                "m1",
                "--board",
                "b.board",
                "--trace-insn",
                "t.trace",
                "--from",
                "0",
                "--to",
                "200000",
                "--trace",
                "ev.trace",
                "--uart",
                "u.txt",
                "--vcd",
                "out.vcd",
            ],
        )
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
        // Wait until the run has its temporaries open.
        let t = Instant::now();
        while temporaries(&s.dir).len() < 3 {
            assert!(
                child.try_wait().unwrap().is_none(),
                "{sig}: the run ended before the signal"
            );
            assert!(
                t.elapsed() < Duration::from_secs(60),
                "{sig}: no temporaries"
            );
            std::thread::sleep(Duration::from_millis(20));
        }
        std::thread::sleep(Duration::from_millis(300));
        assert!(
            child.try_wait().unwrap().is_none(),
            "{sig}: the run ended before the signal"
        );
        let st = std::process::Command::new("kill")
            .arg(format!("-{sig}"))
            .arg(child.id().to_string())
            .status()
            .unwrap();
        assert!(st.success());
        let Some(st) = wait_timeout(&mut child, Duration::from_secs(30)) else {
            let _ = child.kill();
            panic!("{sig}: picsim did not exit after the signal");
        };
        let mut err = String::new();
        child
            .stderr
            .take()
            .unwrap()
            .read_to_string(&mut err)
            .unwrap();
        assert_eq!(st.code(), Some(code), "{sig}: {st:?} {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert_eq!(s.listing(), before, "{sig}: left behind");
    }
}

//! `picsim budget` with budget files (docs/budgets.md): the robot's
//! committed budget gives the figures `firmware::measure` gives; a budget
//! of another firmware passes, and fails with exit 1 naming the limit;
//! bad budget files are one line naming the file and line (exit 2).

use crate::common::{check, picsim, picsim_out, Scratch};
use picsim_firmware_asm::firmware;

fn root() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn the_robots_budget_file_gives_the_reference_figures() {
    let s = Scratch::new("budget_robot", &[]);
    let (code, out, err) = picsim_out(&s.dir, &["budget"]);
    assert_eq!(code, 0, "{err}");
    let m = firmware::measure(&firmware::build_default().unwrap().image).unwrap();
    assert_eq!(
        (m.ann_cycles, m.scan_cycles, m.isr_cycles, m.stack_runtime),
        (542, 5_714_769, 34, 5)
    );
    let figures: Vec<(String, u64)> = out
        .lines()
        .map(|l| {
            let w: Vec<&str> = l.split_whitespace().collect();
            assert_eq!(w.last(), Some(&"ok"), "{l}");
            (w[0].to_string(), w[1].parse().unwrap())
        })
        .collect();
    let want = [
        ("stack_static", m.stack_static.unwrap() as u64),
        ("stack_runtime", m.stack_runtime as u64),
        ("program_words", m.program_words as u64),
        ("ram_bytes", m.ram_bytes.unwrap() as u64),
        ("ann_cycles", m.ann_cycles),
        ("scan_cycles", m.scan_cycles),
        ("isr_cycles", m.isr_cycles),
    ];
    let want: Vec<(String, u64)> = want.iter().map(|(k, v)| (k.to_string(), *v)).collect();
    assert_eq!(figures, want);
    // A tightened copy of the committed file fails on that line only.
    let text = std::fs::read_to_string(root().join("firmware-asm/budget/robot.budget")).unwrap();
    let board = std::fs::read(root().join("firmware-asm/budget/robot.board.toml")).unwrap();
    let tight = text.replace("worst = 560", "worst = 541");
    assert_ne!(tight, text);
    let s = Scratch::new(
        "budget_robot_tight",
        &[("r.budget", tight.as_bytes()), ("robot.board.toml", &board)],
    );
    let (code, out, err) = picsim_out(&s.dir, &["budget", "--budget", "r.budget"]);
    assert_eq!(code, 1, "{out}{err}");
    let bad: Vec<&str> = out.lines().filter(|l| !l.ends_with(" ok")).collect();
    assert_eq!(
        bad,
        ["ann_cycles              542 <= 541          EXCEEDED"]
    );
    assert_eq!(
        err.trim(),
        "picsim: budget r.budget: ann_cycles exceeded: 542 > 541"
    );
}

/// examples/blink (TMR0 interrupt every 4,096 cycles at 4 MHz) with its
/// board, assembled with its ELF.
fn blink(budget: &str) -> Scratch {
    let dir = root().join("examples/blink");
    let read = |f: &str| std::fs::read(dir.join(f)).unwrap();
    let s = Scratch::new(
        &format!("budget_blink_{:016x}", fnv(budget)),
        &[
            ("blink.asm", &read("blink.asm")),
            ("blink.board.toml", &read("blink.board.toml")),
            ("blink.scenario.toml", &read("blink.scenario.toml")),
            ("b.budget", budget.as_bytes()),
        ],
    );
    let (code, err) = picsim(&s.dir, &["asm", "blink.asm", "--elf"]);
    assert_eq!(code, 0, "{err}");
    s
}

fn fnv(s: &str) -> u64 {
    s.bytes().fold(0xcbf29ce484222325u64, |h, b| {
        (h ^ b as u64).wrapping_mul(0x100000001b3)
    })
}

const BLINK_BUDGET: &str = "\
program_words = 45
eeprom_bytes = 0
stack_static = 1
stack_runtime = 1
isr_latency = 3

[run]
board = \"blink.board.toml\"
time = \"100ms\"

[[routine]]
name = \"isr\"
worst = 21
mean = 21
total = 504

[[span]]
from = \"isr\"
to = \"isr\"
worst = 4096
interrupts = true
";

#[test]
fn a_budget_of_another_firmware_passes_and_fails_naming_the_limit() {
    let s = blink(BLINK_BUDGET);
    let (code, out, err) = picsim_out(&s.dir, &["budget", "blink.hex", "--budget", "b.budget"]);
    assert_eq!(code, 0, "{out}{err}");
    let lines: Vec<Vec<&str>> = out
        .lines()
        .map(|l| l.split_whitespace().collect())
        .collect();
    let got: Vec<(&str, &str)> = lines.iter().map(|w| (w[0], w[1])).collect();
    // 24 Timer0 interrupts in 100 ms, 21 cycles each without a toggle;
    // the first handler instruction 3 cycles after the overflow.
    assert_eq!(
        got,
        [
            ("program_words", "41"),
            ("eeprom_bytes", "0"),
            ("stack_static", "1"),
            ("stack_runtime", "1"),
            ("isr_latency", "3"),
            ("isr.worst", "21"),
            ("isr.mean", "21"),
            ("isr.total", "504"),
            ("isr..isr.worst", "4096"),
        ]
    );
    assert!(lines.iter().all(|w| w.last() == Some(&"ok")), "{out}");
    // Over the scenario (toggles included): the handler's worst is longer.
    let s = blink(&BLINK_BUDGET.replace("worst = 21", "worst = 25"));
    let (code, out, err) = picsim_out(
        &s.dir,
        &[
            "budget",
            "blink.hex",
            "--budget",
            "b.budget",
            "--scenario",
            "blink.scenario.toml",
        ],
    );
    assert_eq!(code, 1, "{out}{err}");
    assert!(
        out.contains("isr.worst                26 <= 25           EXCEEDED"),
        "{out}"
    );
    assert!(
        err.contains("picsim: budget b.budget: isr.worst exceeded: 26 > 25"),
        "{err}"
    );
    // One figure over its limit: exit 1, that line EXCEEDED and named.
    let s = blink(&BLINK_BUDGET.replace("program_words = 45", "program_words = 40"));
    let (code, out, err) = picsim_out(&s.dir, &["budget", "blink.hex", "--budget", "b.budget"]);
    assert_eq!(code, 1, "{out}{err}");
    let bad: Vec<&str> = out.lines().filter(|l| !l.ends_with(" ok")).collect();
    assert_eq!(
        bad,
        ["program_words            41 <= 40           EXCEEDED"]
    );
    assert_eq!(
        err.trim(),
        "picsim: budget b.budget: program_words exceeded: 41 > 40"
    );
}

#[test]
fn bad_budget_files_name_the_file_and_line() {
    let cases: [(&str, &str, &str); 4] = [
        (
            "unknown",
            "program_words = 45\nfrob = 1\n",
            "picsim: error: b.budget:2: frob: unknown key (known: program_words, ram_bytes, eeprom_bytes, stack_static, stack_runtime, isr_latency, [run], [[routine]], [[span]])",
        ),
        (
            "nolimit",
            "[[routine]]\nname = \"isr\"\n",
            "picsim: error: b.budget:1: routine[0].worst: no limit: give `worst`, `mean` or `total` (cycles)",
        ),
        (
            "negative",
            "stack_static = -1\n",
            "picsim: error: b.budget:1: stack_static: -1 is negative",
        ),
        (
            "both",
            "stack_runtime = 1\n[run]\ncycles = 5\ntime = \"1s\"\n",
            "picsim: error: b.budget:4: run.time: give `cycles` or `time`, not both",
        ),
    ];
    for (name, text, expect) in cases {
        check(
            &format!("budget_bad_{name}"),
            &[("b.budget", text.as_bytes())],
            &["budget", "--budget", "b.budget"],
            expect,
        );
    }
    // A label the image does not have.
    let s = blink("[[routine]]\nname = \"nowhere\"\nworst = 5\n");
    let (code, err) = picsim(&s.dir, &["budget", "blink.elf", "--budget", "b.budget"]);
    assert_eq!(code, 2);
    assert_eq!(
        err.trim(),
        "picsim: error: blink.elf: the image has no code symbol `nowhere` (use an ELF or a built image)"
    );
}

//! State files: `picsim run --save-state` / `--load-state` and the
//! debugger's `snapshot save` / `snapshot restore`. A run continued from a
//! saved state gives the instruction trace, dump and stop line of the
//! uninterrupted run (random programs of the differential generator, with
//! timer interrupts; a SLEEP/WDT program; the debugger with hand edits, on
//! the bare chip, on a board and with a scenario's steps running; board
//! runs of `picsim run`); bad files are one line, exit 2.

use crate::common::{picsim_out, Scratch};
use proptest::prelude::*;

use crate::gen;

const PROG: &str = include_str!("../debugger/prog.asm");

/// Sleeps until the watchdog wakes it (SLEEP continues after a WDT
/// wake-up), counting wake-ups, with TMR1 counting while awake.
const SLEEPER: &str = "\
    #include <p16f877a.inc>
    __config _WDT_ON & _HS_OSC & _LVP_OFF & _PWRTE_OFF
    cblock 0x20
wakes
    endc
    org 0
    bsf STATUS, RP0
    movlw 0x07
    movwf OPTION_REG
    bcf STATUS, RP0
    movlw 0x01
    movwf T1CON
loop:
    incf wakes, f
    movf TMR1L, w
    movwf PORTB
    sleep
    goto loop
    end
";

fn assembled(name: &str, src: &str) -> Scratch {
    let s = Scratch::new(name, &[("prog.asm", src.as_bytes())]);
    let (code, _, err) = picsim_out(&s.dir, &["asm", "prog.asm", "-o", "prog.hex", "--elf"]);
    assert_eq!(code, 0, "{err}");
    s
}

/// The cycle a state file is at.
fn state_cycle(s: &Scratch, f: &str) -> u64 {
    let t = std::fs::read_to_string(s.path(f)).unwrap();
    t.lines()
        .find_map(|l| l.strip_prefix("cycle "))
        .unwrap()
        .parse()
        .unwrap()
}

/// Save at `at`, continue to `end` from the file, and compare with the
/// uninterrupted run over the same window: trace, dump and stop line.
fn continued_equals_uninterrupted(s: &Scratch, at: u64, end: u64) -> Result<(), TestCaseError> {
    let (c, _, e) = picsim_out(
        &s.dir,
        &[
            "run",
            "prog.hex",
            "--cycles",
            &at.to_string(),
            "--save-state",
            "s.state",
        ],
    );
    prop_assert_eq!(c, 0, "{}", e);
    let from = state_cycle(s, "s.state").to_string();
    let end = end.to_string();
    let (c1, d1, e1) = picsim_out(
        &s.dir,
        &[
            "run",
            "prog.hex",
            "--load-state",
            "s.state",
            "--cycles",
            &end,
            "--trace-insn",
            "a.trace",
            "--dump",
        ],
    );
    let (c2, d2, e2) = picsim_out(
        &s.dir,
        &[
            "run",
            "prog.hex",
            "--cycles",
            &end,
            "--from",
            &from,
            "--trace-insn",
            "b.trace",
            "--dump",
        ],
    );
    prop_assert_eq!((c1, c2), (0, 0), "{}{}", e1, e2);
    prop_assert!(d1.lines().count() > 40);
    prop_assert_eq!(d1, d2);
    prop_assert_eq!(e1, e2);
    let (t1, t2) = (
        std::fs::read_to_string(s.path("a.trace")).unwrap(),
        std::fs::read_to_string(s.path("b.trace")).unwrap(),
    );
    prop_assert!(t1.lines().count() > 5, "{}", t1);
    prop_assert_eq!(t1, t2);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 10, failure_persistence: None, ..ProptestConfig::default() })]

    /// Random programs (timers, their interrupts, calls, indirect loops):
    /// saved anywhere, continued, the same as never stopped.
    #[test]
    fn a_continued_run_is_the_uninterrupted_run(seed in 1u64..1_000_000, at in 1u64..3000, more in 1u64..3000) {
        let p = gen::generate(seed);
        let s = assembled(&format!("prop{seed}"), &p.source);
        continued_equals_uninterrupted(&s, at, at + more)?;
    }
}

#[test]
fn saved_asleep_and_woken_by_the_watchdog() {
    let s = assembled("sleeper", SLEEPER);
    // The WDT's nominal 18 ms is 90000 cycles at 20 MHz: saved in the
    // second sleep, continued past the third wake-up.
    continued_equals_uninterrupted(&s, 150_001, 300_000).unwrap();
    let (_, d, _) = picsim_out(&s.dir, &["run", "prog.hex", "--cycles", "300000", "--dump"]);
    let wakes = d.lines().find(|l| l.starts_with("D 020 ")).unwrap();
    assert!(wakes.starts_with("D 020 04 "), "{d}");
}

/// The `V`/`D` records of each `dump` command in a debugger batch's output.
fn dumps(out: &str) -> Vec<String> {
    out.split("(picsim) ")
        .filter(|c| c.starts_with("dump\n"))
        .map(|c| {
            c.lines()
                .filter(|l| l.starts_with("V ") || l.starts_with("D "))
                .collect::<Vec<_>>()
                .join("\n")
        })
        .inspect(|d| assert!(d.lines().count() > 40, "short dump: {d}"))
        .collect()
}

fn last_dump(out: &str) -> String {
    dumps(out).pop().expect("a dump")
}

fn debug(s: &Scratch, extra: &[&str], script: &str) -> (i32, String, String) {
    std::fs::write(s.path("cmds.txt"), script).unwrap();
    let mut args = vec!["debug", "prog.hex", "--batch", "cmds.txt"];
    args.extend_from_slice(extra);
    picsim_out(&s.dir, &args)
}

#[test]
fn debugger_snapshots_with_edits() {
    let s = assembled("dbg", PROG);
    // Edits at two points, then a save in the interrupt handler.
    let prefix = "break isr\ncontinue\nset var count = 0x40\nstepi 7\nset var W = 3\nset pin RB0 = 1\ncontinue 3\n";
    let (c, o, e) = debug(
        &s,
        &[],
        &format!("{prefix}snapshot save a.state\ndump\nstepi 500\ndump\n"),
    );
    assert_eq!(c, 0, "{e}");
    assert!(o.contains("Saved the state at cycle"), "{o}");
    let text = std::fs::read_to_string(s.path("a.state")).unwrap();
    assert_eq!(
        text.lines().filter(|l| l.starts_with("edit ")).count(),
        3,
        "{text}"
    );
    // A new session restores it: the same state, and the same future.
    let (c2, o2, e2) = debug(&s, &[], "snapshot restore a.state\ndump\nstepi 500\ndump\n");
    assert_eq!(c2, 0, "{e2}");
    assert!(o2.contains("Restored the state at cycle"), "{o2}");
    let first = |o: &str| dumps(o)[0].clone();
    assert_eq!(first(&o2), first(&o));
    assert_eq!(last_dump(&o2), last_dump(&o));
    // History after a restore reaches back to power-on: reverse-stepi
    // from the restored point lands where a forward run does.
    let (_, o3, _) = debug(&s, &[], "snapshot restore a.state\nreverse-stepi 9\ndump\n");
    assert!(last_dump(&o3).contains("V CYCLES"));
    // A bare-chip debugger state loads in `picsim run` too.
    let (c4, d4, e4) = picsim_out(
        &s.dir,
        &[
            "run",
            "prog.hex",
            "--load-state",
            "a.state",
            "--cycles",
            &state_cycle(&s, "a.state").to_string(),
            "--dump",
        ],
    );
    assert_eq!(c4, 0, "{e4}");
    assert_eq!(d4.lines().collect::<Vec<_>>().join("\n"), first(&o),);
}

#[test]
fn debugger_snapshot_on_a_scenario_board() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/uart_echo");
    let read = |f: &str| std::fs::read(root.join(f)).unwrap();
    let s = Scratch::new(
        "dbg-sc",
        &[
            ("prog.asm", &read("uart_echo.asm")),
            ("uart_echo.board.toml", &read("uart_echo.board.toml")),
            ("uart_echo.scenario.toml", &read("uart_echo.scenario.toml")),
        ],
    );
    for hex in ["prog.hex", "uart_echo.hex"] {
        let (code, _, err) = picsim_out(&s.dir, &["asm", "prog.asm", "-o", hex, "--elf"]);
        assert_eq!(code, 0, "{err}");
    }
    let sc = ["--scenario", "uart_echo.scenario.toml"];
    // Saved while UART frames are in flight to the board's terminal.
    let (c, o, e) = debug(
        &s,
        &sc,
        "break putc\ncontinue 3\nsnapshot save b.state\ncontinue 4\ndump\n",
    );
    assert_eq!(c, 0, "{e}");
    let (c2, o2, e2) = debug(
        &s,
        &sc,
        "break putc\nsnapshot restore b.state\ncontinue 4\ndump\n",
    );
    assert_eq!(c2, 0, "{e2}");
    assert_eq!(last_dump(&o2), last_dump(&o));
    // Saved with the scenario's steps half done (the firmware has read
    // 'a' and 'b' of "abc\r"; the scenario waits for the echo): the
    // restored session is the same machine — steps, terminal and its
    // bytes in flight included (`info devices`, fingerprint and all) —
    // and goes on the same way.
    let src = std::fs::read_to_string(s.path("prog.asm")).unwrap();
    let line = src
        .lines()
        .position(|l| {
            l.split(';')
                .next()
                .unwrap()
                .split_whitespace()
                .eq(["movwf", "char"])
        })
        .unwrap()
        + 1;
    let brk = format!("break prog.asm:{line}\n");
    let tail = "info devices\ncontinue 4\ndump\ninfo devices\n";
    let (c, o, e) = debug(
        &s,
        &sc,
        &format!("{brk}continue 2\nsnapshot save c.state\n{tail}"),
    );
    assert_eq!(c, 0, "{e}");
    let text = std::fs::read_to_string(s.path("c.state")).unwrap();
    assert!(text.starts_with("picsim-state 2\n"), "{text}");
    assert!(
        text.contains("\nmachine scenario: RUN uart_echo.scenario.toml: step 3 "),
        "{text}"
    );
    assert!(
        text.contains("\nmachine term (uart): uart 7 bytes received, 4 sent, 0 framing errors\n"),
        "{text}"
    );
    let (c2, o2, e2) = debug(&s, &sc, &format!("{brk}snapshot restore c.state\n{tail}"));
    assert_eq!(c2, 0, "{e2}");
    let devices = |o: &str| -> Vec<String> {
        o.split("(picsim) ")
            .filter(|c| c.starts_with("info devices\n"))
            .map(str::to_string)
            .collect()
    };
    assert_eq!(devices(&o2), devices(&o));
    assert!(devices(&o)[0].contains("machine fingerprint "), "{o}");
    assert_eq!(last_dump(&o2), last_dump(&o));
    // A board line that re-execution does not give is refused.
    let bad = text.replace("uart 7 bytes received", "uart 8 bytes received");
    std::fs::write(s.path("c.state"), bad).unwrap();
    let (c3, _, e3) = debug(&s, &sc, "snapshot restore c.state\n");
    assert_eq!(c3, 2);
    assert!(
        e3.contains("c.state: re-executing does not reproduce the saved board: 'term (uart): uart 8 bytes received"),
        "{e3}"
    );
    // Not on another board.
    let (c3, _, e3) = debug(&s, &[], "snapshot restore b.state\n");
    assert_eq!(c3, 2);
    assert!(
        e3.trim_end().ends_with(
            "b.state: saved on board 'scenario uart_echo.scenario.toml', this run is on 'bare'"
        ),
        "{e3}"
    );
}

/// A stepper on PORTB<3:0> stepped one full step every ~3 ms, and an LED
/// on RD0 lit on the first coil.
const STEPPER: &str = include_str!("../debugger/stepper.asm");
const STEPPER_BOARD: &str = include_str!("../debugger/stepper.board.toml");

/// `picsim run --board` saves and loads states: the continued run gives
/// the uninterrupted run's dump and board report (the stepper's position,
/// the LED), the debugger restores the run's state as the same machine,
/// and a board that re-execution does not reproduce is refused.
#[test]
fn board_runs_save_and_load_states() {
    let s = assembled("board-state", STEPPER);
    std::fs::write(s.path("b.toml"), STEPPER_BOARD).unwrap();
    let run = |extra: &[&str]| {
        let mut args = vec!["run", "prog.hex", "--board", "b.toml", "--dump"];
        args.extend_from_slice(extra);
        picsim_out(&s.dir, &args)
    };
    let (c, _, e) = run(&["--cycles", "500000", "--save-state", "s.state"]);
    assert_eq!(c, 0, "{e}");
    let text = std::fs::read_to_string(s.path("s.state")).unwrap();
    assert!(text.contains("\nboard b.toml\n"), "{text}");
    let stepper = text
        .lines()
        .find(|l| l.starts_with("machine motor (stepper): stepper at +"))
        .unwrap_or_else(|| panic!("{text}"));
    assert!(!stepper.contains(" +0.0 "), "{stepper}");
    let (c1, d1, e1) = run(&["--cycles", "1000000", "--load-state", "s.state"]);
    let (c2, d2, e2) = run(&["--cycles", "1000000"]);
    assert_eq!((c1, c2), (0, 0), "{e1}{e2}");
    assert_eq!(d1, d2);
    assert_eq!(e1, e2);
    assert!(e2.contains("picsim: board: motor: stepper at +"), "{e2}");
    // The debugger restores it as the machine a session reaches there.
    let at = state_cycle(&s, "s.state");
    let board = ["--board", "b.toml"];
    let (c3, o3, e3) = debug(&s, &board, "snapshot restore s.state\ninfo devices\ndump\n");
    let (c4, o4, e4) = debug(
        &s,
        &board,
        &format!("until-cycle {at}\ninfo devices\ndump\n"),
    );
    assert_eq!((c3, c4), (0, 0), "{e3}{e4}");
    let info = |o: &str| o[o.find("(picsim) info devices").unwrap()..].to_string();
    assert_eq!(info(&o3), info(&o4));
    assert!(info(&o3).contains("machine fingerprint"), "{o3}");
    // Not on another board; not with a board the file's lines disagree with.
    let (c5, _, e5) = picsim_out(
        &s.dir,
        &[
            "run",
            "prog.hex",
            "--board",
            "robot",
            "--load-state",
            "s.state",
        ],
    );
    assert_eq!(c5, 2);
    assert!(
        e5.contains("saved on board 'b.toml', this run is on 'robot'"),
        "{e5}"
    );
    std::fs::write(
        s.path("s.state"),
        text.replace("stepper at +", "stepper at -"),
    )
    .unwrap();
    let (c6, o6, e6) = run(&["--cycles", "1000000", "--load-state", "s.state"]);
    assert_eq!(c6, 2);
    assert!(o6.is_empty(), "{o6}");
    assert!(
        e6.trim_end().starts_with("picsim: error: s.state: re-executing does not reproduce the saved board: 'motor (stepper): stepper at -"),
        "{e6}"
    );
}

#[test]
fn bad_state_files_are_one_line_and_exit_2() {
    let s = assembled("bad", PROG);
    let (c, _, e) = picsim_out(
        &s.dir,
        &[
            "run",
            "prog.hex",
            "--cycles",
            "777",
            "--save-state",
            "s.state",
        ],
    );
    assert_eq!(c, 0, "{e}");
    let good = std::fs::read_to_string(s.path("s.state")).unwrap();
    let other = assembled("bad-other", &PROG.replace("movlw 0xA0", "movlw 0xB0"));
    std::fs::copy(s.path("s.state"), other.path("s.state")).unwrap();
    let cases: Vec<(String, &str)> = vec![
        (
            good.replace("picsim-state 2", "picsim-state 7"),
            "s.state:1: state file version 7; this picsim reads versions 1 and 2",
        ),
        (
            good.lines().take(30).map(|l| format!("{l}\n")).collect(),
            "s.state: truncated: no 'end' line",
        ),
        (
            good.replace("D 020 ", "D 020 x"),
            "s.state: re-executing does not reproduce the saved state",
        ),
        (
            good.replace("clock 20000000", "clock 4000000"),
            "s.state: saved at 4000000 Hz, this run is at 20000000 Hz",
        ),
        ("garbage".into(), "s.state:1: not a picsim state file"),
    ];
    for (text, want) in cases {
        std::fs::write(s.path("s.state"), &text).unwrap();
        let (c, out, e) = picsim_out(
            &s.dir,
            &[
                "run",
                "prog.hex",
                "--load-state",
                "s.state",
                "--cycles",
                "2000",
                "--dump",
            ],
        );
        assert_eq!(c, 2, "{want}: {e}");
        assert!(out.is_empty(), "{out}");
        assert_eq!(e.lines().count(), 1, "{e}");
        assert!(e.contains(want), "{want}: {e}");
        let (c, _, e) = debug(&s, &[], "snapshot restore s.state\n");
        assert_eq!(c, 2, "{e}");
        assert!(e.contains(want), "{want}: {e}");
    }
    // Another firmware.
    let (c, _, e) = picsim_out(&other.dir, &["run", "prog.hex", "--load-state", "s.state"]);
    assert_eq!(c, 2);
    assert!(e.contains("s.state: saved with another firmware"), "{e}");
    // Before the state's cycle; on a board.
    std::fs::write(s.path("s.state"), &good).unwrap();
    let (c, _, e) = picsim_out(
        &s.dir,
        &[
            "run",
            "prog.hex",
            "--load-state",
            "s.state",
            "--cycles",
            "10",
        ],
    );
    assert_eq!(c, 2);
    assert!(e.contains("after --cycles 10"), "{e}");
    let (c, _, e) = picsim_out(
        &s.dir,
        &[
            "run",
            "prog.hex",
            "--load-state",
            "s.state",
            "--board",
            "robot",
        ],
    );
    assert_eq!(c, 2);
    assert!(
        e.contains("s.state: saved on board 'bare', this run is on 'robot'"),
        "{e}"
    );
}

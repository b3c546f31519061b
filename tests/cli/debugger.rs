//! `picsim debug` in batch mode: every command on a program with an
//! interrupt and a CALL chain (tests/debugger/prog.asm), reverse execution
//! against forward runs (bare, on a scenario's board, and on random
//! programs), and bad input.

use crate::common::{picsim_out, Scratch};
use proptest::prelude::*;

use crate::gen;

const PROG: &str = include_str!("../debugger/prog.asm");

/// A scratch directory with `src` assembled to prog.hex + prog.elf.
fn assembled(name: &str, src: &str) -> Scratch {
    let s = Scratch::new(name, &[("prog.asm", src.as_bytes())]);
    let (code, _, err) = picsim_out(&s.dir, &["asm", "prog.asm", "-o", "prog.hex", "--elf"]);
    assert_eq!(code, 0, "{err}");
    s
}

/// Run a batch script on `fw`: (exit code, stdout, stderr).
fn debug_fw(s: &Scratch, fw: &str, extra: &[&str], script: &str) -> (i32, String, String) {
    std::fs::write(s.path("cmds.txt"), script).unwrap();
    let mut args = vec!["debug", fw, "--batch", "cmds.txt"];
    args.extend_from_slice(extra);
    picsim_out(&s.dir, &args)
}

fn debug(s: &Scratch, script: &str) -> (i32, String, String) {
    debug_fw(s, "prog.hex", &[], script)
}

/// The output of the `n`-th (0-based) command echoed as `(picsim) CMD`.
fn nth<'a>(out: &'a str, cmd: &str, n: usize) -> &'a str {
    let head = format!("(picsim) {cmd}\n");
    let mut at = 0;
    for _ in 0..=n {
        at += out[at..]
            .find(&head)
            .unwrap_or_else(|| panic!("no '{cmd}' #{n} in:\n{out}"))
            + head.len();
    }
    let rest = &out[at..];
    &rest[..rest.find("(picsim) ").unwrap_or(rest.len())]
}

fn section<'a>(out: &'a str, cmd: &str) -> &'a str {
    nth(out, cmd, 0)
}

/// The `V`/`D` records of the last `dump` in an output.
fn last_dump(out: &str) -> String {
    let at = out.rfind("(picsim) dump\n").expect("a dump");
    let d: Vec<&str> = out[at..]
        .lines()
        .filter(|l| l.starts_with("V ") || l.starts_with("D "))
        .collect();
    assert!(d.len() > 40, "short dump: {d:?}");
    d.join("\n")
}

#[test]
fn locations_breakpoints_and_watchpoints() {
    let s = assembled("marks", PROG);
    let script = "\
info breakpoints
break level2
tbreak prog.asm:35
watch ticks write
watch count write if == 3
info breakpoints
continue
info stack
continue
info breakpoints
continue 2
delete 1
delete 4
continue
print ticks
quit
";
    let (code, out, err) = debug(&s, script);
    assert_eq!(code, 0, "stderr: {err}\nstdout: {out}");
    assert_eq!(
        section(&out, "info breakpoints"),
        "No breakpoints or watchpoints.\n"
    );
    assert_eq!(
        section(&out, "break level2"),
        "Breakpoint 1 at 0x001B (level2) prog.asm:42\n"
    );
    assert_eq!(
        section(&out, "tbreak prog.asm:35"),
        "Temporary breakpoint 2 at 0x0016 prog.asm:35\n"
    );
    assert_eq!(
        section(&out, "watch ticks write"),
        "Watchpoint 3: ticks (0x021) write\n"
    );
    assert_eq!(
        nth(&out, "info breakpoints", 1),
        "1   breakpoint 0x001B level2 (level2) prog.asm:42  hits 0\n\
         2   tbreak     0x0016 prog.asm:35 prog.asm:35  hits 0\n\
         3   watch      0x021 ticks write  hits 0\n\
         4   watch      0x020 count write if == 0x03  hits 0\n"
    );
    // goto start (2), 6 set-up cycles, call level1 (2), call level2 (2).
    assert_eq!(
        nth(&out, "continue", 0),
        "Breakpoint 1 at 0x001B (level2) prog.asm:42, cycle 12\n\
         => 0x001B <level2>      0AA2  incf    0x22, 0x1         ; prog.asm:42\n"
    );
    assert_eq!(
        section(&out, "info stack"),
        "#0  0x001B (level2) prog.asm:42\n#1  0x001A prog.asm:40\n#2  0x0015 prog.asm:34\n"
    );
    // The temporary breakpoint stops once and is gone.
    assert!(nth(&out, "continue", 1).starts_with("Breakpoint 2 at 0x0016 prog.asm:35, cycle 18\n"));
    assert!(!nth(&out, "info breakpoints", 2).contains("tbreak"));
    assert!(nth(&out, "info breakpoints", 2)
        .contains("1   breakpoint 0x001B level2 (level2) prog.asm:42  hits 1\n"));
    // continue 2: level2 again, then count written with 3? No: count is 1
    // then 2 here; the second stop is level2's next hit.
    assert!(
        section(&out, "continue 2").starts_with("Breakpoint 1 at 0x001B"),
        "{out}"
    );
    // With only the ticks watch left: the first interrupt (TMR0 1:2, 512
    // cycles) writes ticks = 1 in the handler.
    let w = nth(&out, "continue", 2);
    assert!(
        w.starts_with("Watchpoint: ticks (0x021) written 0x01 (was 0x00)"),
        "{w}"
    );
    assert!(w.contains("=> 0x0009 <isr+5>"), "{w}");
    assert_eq!(section(&out, "print ticks"), "ticks = 0x01 (1)\n");
}

#[test]
fn stepping_printing_and_memory() {
    let s = assembled("step", PROG);
    let script = "\
break level2
continue
finish
next
next
stepi 2
print count + 1
print W
print &ticks
print PC
x/4xb count
x/4xh 0
set var count = 0x41
print count
set var W = 7
print W
time
disassemble
list
info registers
delete
until-cycle 100
time
set pin RC0 = 1
print PORTC & 1
dump
";
    let (code, out, err) = debug(&s, script);
    assert_eq!(code, 0, "stderr: {err}\nstdout: {out}");
    // finish: back in level1 after its call of level2 (3 cycles: incf, return).
    assert_eq!(
        section(&out, "finish"),
        "=> 0x001A <level1+1>    0008  return                    ; prog.asm:40\n"
    );
    // next over RETURN, then over `incf count`.
    assert!(nth(&out, "next", 0).starts_with("=> 0x0015 <loop+1>"));
    assert!(nth(&out, "next", 1).starts_with("=> 0x0016 <loop+2>"));
    assert!(section(&out, "stepi 2").starts_with("=> 0x0018 <loop+4>"));
    assert_eq!(section(&out, "print count + 1"), "count + 1 = 0x02 (2)\n");
    assert_eq!(section(&out, "print W"), "W = 0x01 (1)\n");
    assert_eq!(section(&out, "print &ticks"), "&ticks = 0x21 (33)\n");
    assert_eq!(section(&out, "print PC"), "PC = 0x18 (24)\n");
    // count, ticks, depth, then unused RAM.
    assert_eq!(section(&out, "x/4xb count"), "0x020: 01 00 01 00\n");
    assert_eq!(section(&out, "x/4xh 0"), "0x0000: 280E 3FFF 3FFF 3FFF\n");
    assert_eq!(section(&out, "print count"), "count = 0x41 (65)\n");
    assert_eq!(nth(&out, "print W", 1), "W = 0x07 (7)\n");
    let t = nth(&out, "time", 0);
    assert!(
        t.starts_with("cycle 20  time 4.000 us  stopwatch 2 cycles (0.400 us)"),
        "{t}"
    );
    let d = section(&out, "disassemble");
    assert!(
        d.contains("=> 0x0018 <loop+4>      2814  goto    loop              ; prog.asm:37\n"),
        "{d}"
    );
    assert_eq!(d.lines().count(), 10);
    let l = section(&out, "list");
    assert!(l.contains("=>    37      goto loop\n"), "{l}");
    let r = section(&out, "info registers");
    assert!(
        r.starts_with("W        0x07\nPC       0x0018 prog.asm:37\n"),
        "{r}"
    );
    assert!(
        r.contains("\nINTCON   0xA0  GIE=1 PEIE=0 TMR0IE=1 INTE=0 RBIE=0 TMR0IF=0 INTF=0 RBIF=0\n"),
        "{r}"
    );
    assert!(
        r.contains("\nSTATUS   0x18  IRP=0 RP1=0 RP0=0 NOT_TO=1 NOT_PD=1 Z=0 DC=0 C=0\n"),
        "{r}"
    );
    // The first instruction boundary at or after cycle 100.
    let t1 = nth(&out, "time", 1);
    let c: u64 = t1.split_whitespace().nth(1).unwrap().parse().unwrap();
    assert!((100..=101).contains(&c), "{t1}");
    assert_eq!(section(&out, "print PORTC & 1"), "PORTC & 1 = 0x01 (1)\n");
    let dump = last_dump(&out);
    assert!(dump.starts_with(&format!("V CYCLES {c:08X}\n")), "{dump}");
}

#[test]
fn reverse_commands_stop_where_forward_runs_do() {
    let s = assembled("rev", PROG);
    let script = "\
break level2
continue 3
reverse-stepi 3
info stack
stepi 3
reverse-finish
info stack
reverse-finish
reverse-next
reverse-continue
reverse-continue
reverse-continue
dump
";
    let (code, out, err) = debug(&s, script);
    assert_eq!(code, 0, "stderr: {err}\nstdout: {out}");
    // Three instructions back from level2 (third call): level1's CALL,
    // the CALL in loop, the GOTO loop.
    assert!(
        section(&out, "reverse-stepi 3").starts_with("=> 0x0018 <loop+4>"),
        "{out}"
    );
    assert_eq!(section(&out, "info stack"), "#0  0x0018 prog.asm:37\n");
    assert!(
        section(&out, "stepi 3").starts_with("=> 0x001B <level2>"),
        "{out}"
    );
    // Out of level2 backwards: to the CALL in level1, then to the CALL in loop.
    assert!(
        nth(&out, "reverse-finish", 0).starts_with("=> 0x0019 <level1>"),
        "{out}"
    );
    assert_eq!(
        nth(&out, "info stack", 1),
        "#0  0x0019 (level1) prog.asm:39\n#1  0x0015 prog.asm:34\n"
    );
    assert!(
        nth(&out, "reverse-finish", 1).starts_with("=> 0x0014 <loop>"),
        "{out}"
    );
    // The instruction before in that frame: the GOTO that ended the last turn.
    assert!(
        section(&out, "reverse-next").starts_with("=> 0x0018 <loop+4>"),
        "{out}"
    );
    assert!(
        nth(&out, "reverse-continue", 0)
            .starts_with("Breakpoint 1 at 0x001B (level2) prog.asm:42, cycle 26"),
        "{out}"
    );
    assert!(
        nth(&out, "reverse-continue", 1)
            .starts_with("Breakpoint 1 at 0x001B (level2) prog.asm:42, cycle 12"),
        "{out}"
    );
    assert!(
        nth(&out, "reverse-continue", 2)
            .starts_with("Reached the start of the recorded history, cycle 0"),
        "{out}"
    );
    // At the start: the power-on state.
    let d = last_dump(&out);
    assert!(d.starts_with("V CYCLES 00000000\nV PC 0000\n"), "{d}");
}

/// `break L` + 5 × continue gives the dump of 8 × continue + 3 ×
/// reverse-continue, and the same devices, steps and machine fingerprint
/// (`info devices`). Returns the forward session's output.
fn five_vs_eight_minus_three(s: &Scratch, fw: &str, extra: &[&str], label: &str) -> String {
    let fwd = format!(
        "break {label}\n{}dump\ninfo devices\n",
        "continue\n".repeat(5)
    );
    let back = format!(
        "break {label}\n{}{}dump\ninfo devices\n",
        "continue\n".repeat(8),
        "reverse-continue\n".repeat(3)
    );
    let (c1, o1, e1) = debug_fw(s, fw, extra, &fwd);
    let (c2, o2, e2) = debug_fw(s, fw, extra, &back);
    assert_eq!((c1, c2), (0, 0), "{e1}{e2}");
    let (d1, d2) = (last_dump(&o1), last_dump(&o2));
    assert_eq!(d1, d2, "forward:\n{o1}\nback:\n{o2}");
    let (i1, i2) = (section(&o1, "info devices"), section(&o2, "info devices"));
    assert!(i1.contains("machine fingerprint "), "{i1}");
    assert_eq!(i1, i2, "forward:\n{o1}\nback:\n{o2}");
    // And they are not all the same stop: the eighth is later.
    assert_ne!(nth(&o2, "continue", 7), nth(&o2, "continue", 4));
    o1
}

#[test]
fn reverse_continue_equals_forward_bare() {
    let s = assembled("fve", PROG);
    five_vs_eight_minus_three(&s, "prog.hex", &[], "loop");
    // A breakpoint inside the interrupt handler: the states cross
    // interrupts and snapshots (one every 64 cycles here).
    five_vs_eight_minus_three(&s, "prog.hex", &["--snapshot-interval", "64"], "isr");
}

/// A scratch directory with examples/uart_echo assembled (HEX + ELF).
fn uart_echo(name: &str) -> Scratch {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/uart_echo");
    let read = |f: &str| std::fs::read(root.join(f)).unwrap();
    let files = [
        "uart_echo.asm",
        "uart_echo.board.toml",
        "uart_echo.scenario.toml",
        "fails.scenario.toml",
    ];
    let data: Vec<(&str, Vec<u8>)> = files.iter().map(|f| (*f, read(f))).collect();
    let refs: Vec<(&str, &[u8])> = data.iter().map(|(f, d)| (*f, d.as_slice())).collect();
    let s = Scratch::new(name, &refs);
    let (code, _, err) = picsim_out(
        &s.dir,
        &["asm", "uart_echo.asm", "-o", "uart_echo.hex", "--elf"],
    );
    assert_eq!(code, 0, "{err}");
    s
}

/// The line of uart_echo.asm whose code (before any comment) is `code`.
fn echo_line(s: &Scratch, code: &str) -> usize {
    let text = std::fs::read_to_string(s.path("uart_echo.asm")).unwrap();
    text.lines()
        .position(|l| {
            l.split(';')
                .next()
                .unwrap()
                .split_whitespace()
                .eq(code.split_whitespace())
        })
        .expect(code)
        + 1
}

#[test]
fn reverse_continue_equals_forward_on_a_scenario_board() {
    let s = uart_echo("fve-sc");
    // putc polls TXIF: its breakpoint stops while UART frames are in
    // flight to the board's terminal; snapshots every 500 cycles.
    five_vs_eight_minus_three(
        &s,
        "uart_echo.hex",
        &[
            "--scenario",
            "uart_echo.scenario.toml",
            "--snapshot-interval",
            "500",
        ],
        "putc",
    );
}

/// With the scenario's steps running: a breakpoint after the firmware
/// reads a received byte. The 5th stop sees the 5th byte the scenario sent
/// ("abc\r", then "`az{ ..."): the stimulus reached the chip, and going
/// back from the 8th stop gives the same machine, devices and steps
/// included.
#[test]
fn reverse_continue_equals_forward_with_a_scenario_attached() {
    let s = uart_echo("fve-stim");
    let at = format!("uart_echo.asm:{}", echo_line(&s, "movwf char"));
    for interval in ["262144", "500", "37"] {
        let sc = ["--scenario", "uart_echo.scenario.toml"];
        let extra = [&sc[..], &["--snapshot-interval", interval]].concat();
        let out = five_vs_eight_minus_three(&s, "uart_echo.hex", &extra, &at);
        let d = last_dump(&out);
        assert!(d.contains("\nV W 60\n"), "W is '`' (0x60): {d}");
        let devices = section(&out, "info devices");
        assert!(
            devices.starts_with("scenario: RUN uart_echo.scenario.toml: step 5 (line"),
            "{devices}"
        );
        assert!(
            devices.contains("term (uart): uart 11 bytes received, 27 sent, 0 framing errors\n"),
            "{devices}"
        );
        // The same cycle on the board without the steps: nothing was sent
        // to the firmware, so it never read a byte.
        let cycle = u64::from_str_radix(&d[9..17], 16).unwrap();
        let (code, bare, err) = debug_fw(
            &s,
            "uart_echo.hex",
            &["--board", "uart_echo.board.toml"],
            &format!("until-cycle {cycle}\ndump\ninfo devices\n"),
        );
        assert_eq!(code, 0, "{err}");
        assert_ne!(last_dump(&bare), d);
        assert!(
            section(&bare, "info devices").contains("uart 7 bytes received, 0 sent"),
            "{bare}"
        );
    }
}

/// A debug session sees the steps in the cycles `picsim test` does: with a
/// breakpoint hit 27 times and a snapshot every 37 cycles, the end of the
/// steps is `picsim test`'s report line, and a failing step stops the run
/// there with the failure `picsim test` reports.
#[test]
fn the_steps_end_as_in_picsim_test() {
    let s = uart_echo("stim-test");
    for sc in ["uart_echo.scenario.toml", "fails.scenario.toml"] {
        let (code, test_out, err) =
            picsim_out(&s.dir, &["test", sc, "--firmware", "uart_echo.hex"]);
        assert!(code <= 1, "{err}");
        let report = test_out.lines().next().unwrap().to_string();
        let at = format!("uart_echo.asm:{}", echo_line(&s, "movwf char"));
        let script = format!("break {at}\ncontinue 40\ninfo breakpoints\ninfo devices\ncontinue\n");
        let (code, out, err) = debug_fw(
            &s,
            "uart_echo.hex",
            &[
                "--scenario",
                sc,
                "--snapshot-interval",
                "37",
                "--run-limit",
                "3000000",
            ],
            &script,
        );
        assert_eq!(code, 0, "{err}");
        let stop = nth(&out, "continue 40", 0);
        let first = stop.lines().next().unwrap();
        assert!(
            first.starts_with(&format!("Scenario: {report}, cycle ")),
            "{first}\nvs {report}"
        );
        assert!(
            section(&out, "info devices").starts_with(&format!("scenario: {report}\n")),
            "{out}"
        );
        // The firmware runs on after the steps, without stimulus.
        assert!(
            nth(&out, "continue", 0).starts_with("Stopped: run limit"),
            "{out}"
        );
    }
    // The failing one stopped after the firmware read "ABC\r" (4 hits);
    // the passing one after all 27 bytes.
    let (_, out, _) = debug_fw(
        &s,
        "uart_echo.hex",
        &["--scenario", "fails.scenario.toml"],
        &format!(
            "break uart_echo.asm:{}\ncontinue 40\ninfo breakpoints\n",
            echo_line(&s, "movwf char")
        ),
    );
    assert!(
        section(&out, "info breakpoints").ends_with("hits 4\n"),
        "{out}"
    );
}

/// The cycle `time` printed in a session's output.
fn time_cycle(out: &str) -> u64 {
    let t = section(out, "time");
    t.split_whitespace().nth(1).unwrap().parse().unwrap()
}

/// Every reverse command, with a scenario's steps running and UART bytes
/// in flight both ways: the dump and `info devices` (steps, terminal,
/// machine fingerprint) equal those of a new session run forward to the
/// same cycle.
#[test]
fn reverse_commands_with_a_scenario_equal_forward_runs() {
    let s = uart_echo("rev-stim");
    let sc = [
        "--scenario",
        "uart_echo.scenario.toml",
        "--snapshot-interval",
        "500",
    ];
    for cmd in [
        "reverse-stepi 1",
        "reverse-stepi 3000",
        "reverse-next",
        "reverse-finish",
        "reverse-continue",
    ] {
        // In putc, echoing: frames in flight from the chip and to it.
        let script = format!(
            "until-cycle 60000\nbreak putc\ncontinue 3\nstepi 2\n{cmd}\ndelete\ntime\ndump\ninfo devices\n"
        );
        let (c1, back, e1) = debug_fw(&s, "uart_echo.hex", &sc, &script);
        assert_eq!(c1, 0, "{e1}");
        let cycle = time_cycle(&back);
        let (c2, fwd, e2) = debug_fw(
            &s,
            "uart_echo.hex",
            &sc,
            &format!("until-cycle {cycle}\ndump\ninfo devices\n"),
        );
        assert_eq!(c2, 0, "{e2}");
        assert_eq!(last_dump(&back), last_dump(&fwd), "{cmd}");
        let devices = section(&back, "info devices");
        assert_eq!(devices, section(&fwd, "info devices"), "{cmd}");
        assert!(
            devices.contains("sending to the chip until cycle"),
            "{devices}"
        );
    }
}

/// On a stepper's board, going back gives the stepper position, the LED
/// and the whole machine of the forward run.
#[test]
fn reverse_stepi_on_a_stepper_board() {
    let s = assembled("rev-stepper", include_str!("../debugger/stepper.asm"));
    std::fs::write(
        s.path("b.toml"),
        include_str!("../debugger/stepper.board.toml"),
    )
    .unwrap();
    let board = ["--board", "b.toml", "--snapshot-interval", "4096"];
    let (c1, back, e1) = debug_fw(
        &s,
        "prog.hex",
        &board,
        "stepi 60000\nreverse-stepi 25000\ndump\ninfo devices\n",
    );
    let (c2, fwd, e2) = debug_fw(&s, "prog.hex", &board, "stepi 35000\ndump\ninfo devices\n");
    assert_eq!((c1, c2), (0, 0), "{e1}{e2}");
    assert_eq!(last_dump(&back), last_dump(&fwd));
    let devices = section(&back, "info devices");
    assert_eq!(devices, section(&fwd, "info devices"));
    assert!(
        devices.contains("motor (stepper): stepper at +"),
        "{devices}"
    );
    assert!(!devices.contains("stepper at +0.0 "), "{devices}");
}

#[test]
fn bad_commands_end_a_batch_with_one_line_and_exit_2() {
    let s = assembled("bad", PROG);
    for (script, expect) in [
        ("stepi\nfrobnicate\n", "picsim: error: cmds.txt:2: unknown command 'frobnicate' (try 'help')"),
        ("break nowhere\n", "picsim: error: cmds.txt:1: 'nowhere' is neither a label of the image, an address nor file.asm:LINE"),
        ("break prog.asm:1\n", "picsim: error: cmds.txt:1: 'prog.asm:1': no code at that line"),
        ("watch TMR0\n", "picsim: error: cmds.txt:1: watch: TMR0 (0x001) is not general purpose RAM: only RAM can be watched"),
        ("print count +\n", "picsim: error: cmds.txt:1: 'count +': missing operand"),
        ("finish\n", "picsim: error: cmds.txt:1: finish: the stack is empty: not in a subroutine or handler"),
        ("x/4xb 0x300\n", "picsim: error: cmds.txt:1: '0x300': 0x300 is outside data memory (0x000-0x1FF)"),
        ("set var count = 300\n", "picsim: error: cmds.txt:1: set var: 300 = 300 does not fit in a byte"),
        ("snapshot restore\n", "picsim: error: cmds.txt:1: snapshot: expected 'snapshot save FILE' or 'snapshot restore FILE'"),
    ] {
        let (code, _, err) = debug(&s, script);
        assert_eq!(code, 2, "{script}: {err}");
        assert_eq!(err.trim_end(), expect, "{script}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 8, failure_persistence: None, ..ProptestConfig::default() })]

    /// With uart_echo's scenario steps running (banner out, bytes in,
    /// echoes out), N steps back from step K give the dump and `info
    /// devices` (steps, terminal, machine fingerprint) of a forward run
    /// of K - N steps.
    #[test]
    fn reverse_stepi_with_a_scenario_gives_the_forward_state(k in 1u64..60_000, back in 1u64..5_000, interval in 300u64..5_000) {
        let s = uart_echo(&format!("prop-stim-{k}-{back}-{interval}"));
        let back = back.min(k);
        let iv = interval.to_string();
        let extra = ["--scenario", "uart_echo.scenario.toml", "--snapshot-interval", &iv];
        let tail = "dump\ninfo devices\n";
        let (c1, o1, e1) = debug_fw(&s, "uart_echo.hex", &extra, &format!("stepi {k}\nreverse-stepi {back}\n{tail}"));
        let (c2, o2, e2) = debug_fw(&s, "uart_echo.hex", &extra[..2], &format!("stepi {}\n{tail}", k - back));
        prop_assert_eq!((c1, c2), (0, 0), "{}{}", e1, e2);
        prop_assert_eq!(last_dump(&o1), last_dump(&o2));
        prop_assert_eq!(section(&o1, "info devices"), section(&o2, "info devices"));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, failure_persistence: None, ..ProptestConfig::default() })]

    /// For random programs (the differential generator), N steps back from
    /// step K give the dump of a forward run of K - N steps.
    #[test]
    fn reverse_stepi_gives_the_forward_state(seed in 1u64..1_000_000, k in 20u64..400, back in 1u64..60) {
        let p = gen::generate(seed);
        let s = assembled(&format!("prop{seed}"), &p.source);
        let back = back.min(k);
        let (c1, o1, e1) = debug(&s, &format!("stepi {k}\nreverse-stepi {back}\ndump\n"));
        let (c2, o2, e2) = debug(&s, &format!("stepi {}\ndump\n", k - back));
        prop_assert_eq!((c1, c2), (0, 0), "{}{}", e1, e2);
        // Snapshots every 37 cycles: the step back crosses several.
        let (c3, o3, e3) = debug_fw(&s, "prog.hex", &["--snapshot-interval", "37"], &format!("stepi {k}\nreverse-stepi {back}\ndump\n"));
        prop_assert_eq!(c3, 0, "{}", e3);
        prop_assert_eq!(last_dump(&o1), last_dump(&o2));
        prop_assert_eq!(last_dump(&o3), last_dump(&o2));
    }
}

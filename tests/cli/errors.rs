//! Bad input, clear errors: every input error class of the `picsim` binary
//! (HEX, ELF, COD, assembly, maze, board, CLI arguments) gives exit code 2,
//! one line on stderr that names the file and the place (line, line:col or
//! byte offset), and leaves no output file behind. The README's "Input
//! errors" table lists the same cases.

use crate::common::{check, good_hex, picsim, picsim_out, rec, Scratch};

/// A minimal ELF32 header (52 bytes) with the given e_machine.
fn elf_header(machine: u16) -> Vec<u8> {
    let mut h = b"\x7FELF\x01\x01\x01".to_vec();
    h.resize(16, 0);
    for v in [2u16, machine] {
        h.extend_from_slice(&v.to_le_bytes());
    }
    h.extend_from_slice(&1u32.to_le_bytes()); // e_version
    h.extend_from_slice(&[0; 12]); // entry, phoff, shoff
    h.extend_from_slice(&0u32.to_le_bytes()); // flags
    for v in [52u16, 0, 0, 0, 0, 0] {
        h.extend_from_slice(&v.to_le_bytes());
    }
    h
}

const TRACE: &[&str] = &["--trace-insn", "t.trace"];

fn with_trace<'a>(args: &[&'a str]) -> Vec<&'a str> {
    let mut v = args.to_vec();
    v.extend_from_slice(TRACE);
    v
}

// ---- HEX ----------------------------------------------------------------

/// The record's checksum byte is D7; its bytes sum to a checksum of D5.
#[test]
fn hex_bad_checksum_names_the_line() {
    let text = format!("{}:02000200FF28D7\n{}", rec(0, 0, &[0, 0]), rec(0, 1, &[]));
    check(
        "hex_checksum",
        &[("f.hex", text.as_bytes())],
        &with_trace(&["run", "f.hex"]),
        "picsim: error: f.hex:2: bad checksum: the record has D7, its bytes give D5",
    );
}

#[test]
fn hex_bad_characters_names_the_line() {
    check(
        "hex_chars",
        &[("f.hex", b":0200000000ZZ00\n:00000001FF\n")],
        &with_trace(&["run", "f.hex"]),
        "picsim: error: f.hex:1: bad record: invalid characters encountered in record",
    );
}

#[test]
fn hex_missing_start_code_names_the_line() {
    let text = format!("{}garbage\n{}", rec(0, 0, &[0, 0]), rec(0, 1, &[]));
    check(
        "hex_start",
        &[("f.hex", text.as_bytes())],
        &with_trace(&["run", "f.hex"]),
        "picsim: error: f.hex:2: bad record: missing start code ':'",
    );
}

#[test]
fn hex_without_end_record_is_truncated() {
    let text = rec(0, 0, &[0x00, 0x28]);
    check(
        "hex_eof",
        &[("f.hex", text.as_bytes())],
        &with_trace(&["run", "f.hex"]),
        "picsim: error: f.hex: truncated: no end-of-file record",
    );
}

#[test]
fn hex_data_outside_the_chip_names_the_line_and_address() {
    let text = format!(
        "{}{}{}",
        rec(0, 4, &[0, 1]),
        rec(0, 0, &[0, 0x28]),
        rec(0, 1, &[])
    );
    check(
        "hex_outside",
        &[("f.hex", text.as_bytes())],
        &with_trace(&["run", "f.hex"]),
        "picsim: error: f.hex:2: data at byte address 0x10000 (word 0x8000) is outside the \
         PIC16F877A's program, ID, configuration and EEPROM spaces",
    );
}

#[test]
fn hex_binary_file_is_neither_hex_nor_elf() {
    check(
        "hex_binary",
        &[("f.hex", b"\xFF\xFE\x00\x01")],
        &with_trace(&["run", "f.hex"]),
        "picsim: error: f.hex:1: not a text file (invalid UTF-8): neither Intel HEX, ELF nor COD",
    );
}

#[test]
fn missing_firmware_file_cannot_be_read() {
    check(
        "missing",
        &[],
        &with_trace(&["run", "nofile.hex"]),
        "picsim: error: nofile.hex: cannot read: No such file or directory (os error 2)",
    );
}

#[test]
fn disasm_reports_the_same_hex_error() {
    let text = format!("{}:02000200FF28D7\n{}", rec(0, 0, &[0, 0]), rec(0, 1, &[]));
    check(
        "disasm_hex",
        &[("f.hex", text.as_bytes())],
        &["disasm", "f.hex"],
        "picsim: error: f.hex:2: bad checksum: the record has D7, its bytes give D5",
    );
}

// ---- ELF ----------------------------------------------------------------

#[test]
fn elf_truncated_header_names_offset_0() {
    check(
        "elf_short",
        &[("f.elf", b"\x7FELF\x01\x01")],
        &with_trace(&["run", "f.elf"]),
        "picsim: error: f.elf: offset 0x0: truncated ELF header (6 bytes)",
    );
}

#[test]
fn elf_for_another_machine_names_the_e_machine_offset() {
    check(
        "elf_machine",
        &[("f.elf", &elf_header(40))],
        &with_trace(&["run", "f.elf"]),
        "picsim: error: f.elf: offset 0x12: e_machine 40 is not a PIC image (expected 204)",
    );
}

// ---- COD ----------------------------------------------------------------

/// A malformed COD file is named with the byte offset of the bad field
/// (the loader's own tests cover each field: emulator/tests/oracle/cod_loader.rs).
#[test]
fn malformed_cod_names_the_offset() {
    let mut cod = vec![0u8; 512];
    cod[0] = 0x80; // code block index entry 0: block 128
    check(
        "cod",
        &[("f.cod", &cod)],
        &with_trace(&["run", "f.cod"]),
        "picsim: error: f.cod: offset 0x0: code block for bytes 0x0000-0x01ff is block 128, \
         the file has 1 blocks",
    );
    check(
        "cod_short",
        &[("f.cod", b"\x00\x01")],
        &with_trace(&["run", "f.cod"]),
        "picsim: error: f.cod: offset 0x0: truncated COD file: 2 bytes, less than its 512-byte \
         directory block",
    );
}

// ---- assembly -----------------------------------------------------------

#[test]
fn asm_error_names_line_and_column_and_writes_nothing() {
    check(
        "asm_opcode",
        &[("p.asm", b"    org 0\n    movlw 1\n    frob 3\n    end\n")],
        &["asm", "p.asm", "--lst", "--elf", "--sym"],
        "p.asm:3:5: error: [181] Unknown opcode: \"frob\"",
    );
}

#[test]
fn asm_undefined_symbol_names_line_and_column() {
    check(
        "asm_symbol",
        &[("p.asm", b"    org 0\n    goto nowhere\n    end\n")],
        &["asm", "p.asm", "-o", "out.hex"],
        "p.asm:2:10: error: [113] Symbol not previously defined: \"nowhere\"",
    );
}

#[test]
fn asm_missing_source_file() {
    check(
        "asm_missing",
        &[],
        &["asm", "nofile.asm"],
        "nofile.asm:0:0: error: [105] Cannot open file \"nofile.asm\": No such file or directory (os error 2)",
    );
}

// ---- maze ---------------------------------------------------------------

#[test]
fn maze_bad_number_names_line_and_column() {
    let hex = good_hex();
    check(
        "maze_number",
        &[
            ("f.hex", hex.as_bytes()),
            (
                "bad.maze",
                b"size 2000 2000\nstart 100 100 0\nwall 0 0 zz 5\n",
            ),
        ],
        &["run", "f.hex", "--maze", "bad.maze", "--uart", "u.txt"],
        "picsim: error: bad.maze:3:10: `zz` is not a number",
    );
}

#[test]
fn maze_missing_start() {
    let hex = good_hex();
    check(
        "maze_start",
        &[("f.hex", hex.as_bytes()), ("bad.maze", b"size 100 100\n")],
        &["run", "f.hex", "--maze", "bad.maze", "--uart", "u.txt"],
        "picsim: error: bad.maze:1:1: missing `start`",
    );
}

#[test]
fn maze_neither_builtin_nor_file() {
    let hex = good_hex();
    check(
        "maze_name",
        &[("f.hex", hex.as_bytes())],
        &["run", "f.hex", "--maze", "m9", "--uart", "u.txt"],
        "picsim: error: --maze: 'm9' is neither a built-in maze (m1, m2, m3, m4, m5) nor a file",
    );
}

// ---- board --------------------------------------------------------------

#[test]
fn board_bad_pin_names_the_line_and_key() {
    let hex = good_hex();
    check(
        "board_pin",
        &[
            ("f.hex", hex.as_bytes()),
            ("b.board", b"[[device]]\ntype = \"servo\"\npin = \"RZ9\"\n"),
        ],
        &[
            "run", "f.hex", "--maze", "m1", "--board", "b.board", "--uart", "u.txt",
        ],
        "picsim: error: b.board:3: device[0].pin: `RZ9` is not a pin (RA0..RA5, RB0..RB7, RC0..RC7, RD0..RD7, RE0..RE2)",
    );
}

#[test]
fn board_unknown_section_names_the_line() {
    let hex = good_hex();
    check(
        "board_section",
        &[
            ("f.hex", hex.as_bytes()),
            ("b.board", b"# c\n[nosuch]\nfoo = 1\n"),
        ],
        &[
            "run", "f.hex", "--maze", "m1", "--board", "b.board", "--uart", "u.txt",
        ],
        "picsim: error: b.board:2: nosuch: unknown key (a board file takes clock_hz, supply_v, \
         [robot], [sim] and [[device]] tables)",
    );
}

#[test]
fn board_file_missing() {
    let hex = good_hex();
    check(
        "board_missing",
        &[("f.hex", hex.as_bytes())],
        &[
            "run", "f.hex", "--maze", "m1", "--board", "no.board", "--uart", "u.txt",
        ],
        "picsim: error: no.board: No such file or directory (os error 2)",
    );
}

// ---- CLI arguments ------------------------------------------------------

#[test]
fn cli_cycles_not_a_number() {
    let hex = good_hex();
    check(
        "cli_cycles",
        &[("f.hex", hex.as_bytes())],
        &with_trace(&["run", "f.hex", "--cycles", "abc"]),
        "picsim: error: invalid value 'abc' for '--cycles <CYCLES>': not a number (decimal, 0x1F or 1Fh) (see `picsim run --help`)",
    );
}

#[test]
fn cli_trace_regs_outside_data_space() {
    let hex = good_hex();
    check(
        "cli_regs",
        &[("f.hex", hex.as_bytes())],
        &with_trace(&["run", "f.hex", "--trace-regs", "0x20,0x200"]),
        "picsim: error: --trace-regs: 0x200 is outside the data space 0x000-0x1FF",
    );
}

#[test]
fn cli_stop_at_unknown_label() {
    let hex = good_hex();
    check(
        "cli_stop",
        &[("f.hex", hex.as_bytes())],
        &with_trace(&["run", "f.hex", "--stop-at", "nolabel"]),
        "picsim: error: --stop-at: 'nolabel' is neither a program address nor a label of the image",
    );
}

#[test]
fn cli_clock_out_of_range() {
    let hex = good_hex();
    check(
        "cli_clock",
        &[("f.hex", hex.as_bytes())],
        &with_trace(&["run", "f.hex", "--clock", "0"]),
        "picsim: error: invalid value '0' for '--clock <CLOCK>': 0 Hz is outside 1 Hz..40 MHz (see `picsim run --help`)",
    );
}

#[test]
fn cli_bare_chip_options_with_a_maze() {
    let hex = good_hex();
    check(
        "cli_maze_cycles",
        &[("f.hex", hex.as_bytes())],
        &[
            "run", "f.hex", "--maze", "m1", "--cycles", "5", "--uart", "u.txt",
        ],
        "picsim: error: run: --cycles, --dump and --stop-at are for the bare chip (without --maze)",
    );
}

#[test]
fn cli_bare_chip_options_without_a_firmware() {
    // #22 point 3: no --maze was given, so the message must not blame one.
    check(
        "cli_no_firmware_cycles",
        &[],
        &["run", "--cycles", "100"],
        "picsim: error: run: --cycles, --dump and --stop-at run a firmware on the bare chip: name the firmware (without one, `run` is a maze run of the built-in firmware)",
    );
}

#[test]
fn cli_unwritable_trace_file() {
    let hex = good_hex();
    check(
        "cli_write",
        &[("f.hex", hex.as_bytes())],
        &["run", "f.hex", "--trace-insn", "nodir/t.trace"],
        "picsim: error: nodir/t.trace: cannot write: No such file or directory (os error 2)",
    );
}

/// Usage errors found by clap (unknown option or subcommand): exit 2 and
/// exactly one stderr line naming the argument; nothing is written.
#[test]
fn cli_unknown_option_and_subcommand() {
    let hex = good_hex();
    for (args, line) in [
        (
            vec!["run", "f.hex", "--frobnicate"],
            "picsim: error: unexpected argument '--frobnicate' found (see `picsim run --help`)",
        ),
        (
            vec!["zzzz"],
            "picsim: error: unrecognized subcommand 'zzzz' (see `picsim --help`)",
        ),
    ] {
        let s = Scratch::new("cli_clap", &[("f.hex", hex.as_bytes())]);
        let before = s.listing();
        let (code, err) = picsim(&s.dir, &args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert_eq!(err.trim_end(), line, "{args:?}");
        assert_eq!(s.listing(), before);
    }
}

/// The happy path of the same fixtures works, so the cases above fail for
/// the reason they name.
#[test]
fn good_inputs_run() {
    let hex = good_hex();
    let s = Scratch::new("good", &[("f.hex", hex.as_bytes())]);
    let (code, err) = picsim(
        &s.dir,
        &["run", "f.hex", "--cycles", "100", "--trace-insn", "t.trace"],
    );
    assert_eq!(code, 0, "{err}");
    let trace = std::fs::read_to_string(s.dir.join("t.trace")).unwrap();
    assert!(
        trace.lines().any(|l| l.starts_with("X 00000000 0000 2800")),
        "{trace}"
    );
}

// ---- limits and refusals ------------------------------------------------

/// An event trace for the `trace diff` cases.
const EVENTS: &str = "# picsim-events v1\n# clock: 20000000 Hz\n0000000001 uart \"x\"\n0000000002 pose x=1.0 y=2.0 h=0.0\n";

/// A file that ends inside a record (no line feed after it) is a truncated
/// trace, not a different one.
#[test]
fn trace_diff_truncated_record_is_bad_input() {
    let cut = &EVENTS[..EVENTS.len() - 8];
    check(
        "diff_truncated",
        &[("a.trace", EVENTS.as_bytes()), ("b.trace", cut.as_bytes())],
        &["trace", "diff", "a.trace", "b.trace"],
        "picsim: error: b.trace:4: truncated record (the file ends without a line feed)",
    );
}

/// An instruction record with fields missing, in the middle of the file.
#[test]
fn trace_diff_short_instruction_record_is_bad_input() {
    let a = "# columns: T CYCLE PC OP W STATUS FSR PCLATH | 020\nX 00000000 0000 2800 00 18 00 00 | 00\nX 00000002 0000 2800 00 18 00 00 | 00\n";
    let b = "# columns: T CYCLE PC OP W STATUS FSR PCLATH | 020\nX 00000000 0000 2800 00 18 00 00 | 00\nX 00000002 0000 2800 00 18\nX 00000004 0000 2800 00 18 00 00 | 00\n";
    check(
        "diff_short_insn",
        &[("a.trace", a.as_bytes()), ("b.trace", b.as_bytes())],
        &["trace", "diff", "a.trace", "b.trace"],
        "picsim: error: b.trace:3: bad instruction record (expected T CCCCCCCC PPPP OOOO WW SS FF LL | 1 register): 'X 00000002 0000 2800 00 18'",
    );
}

/// An event record cut inside its kind, or inside a quoted string.
#[test]
fn trace_diff_cut_event_record_is_bad_input() {
    let b = "# picsim-events v1\n0000000001 uart \"x\n0000000002 pose x=1.0 y=2.0 h=0.0\n";
    check(
        "diff_cut_string",
        &[("a.trace", EVENTS.as_bytes()), ("b.trace", b.as_bytes())],
        &["trace", "diff", "a.trace", "b.trace"],
        "picsim: error: b.trace:2: unterminated string: '0000000001 uart \"x'",
    );
    let b = "# picsim-events v1\n0000000001 uart \"x\"\n0000000002 po\n";
    check(
        "diff_cut_kind",
        &[("a.trace", EVENTS.as_bytes()), ("b.trace", b.as_bytes())],
        &["trace", "diff", "a.trace", "b.trace"],
        "picsim: error: b.trace:3: unknown event kind 'po'",
    );
}

/// A line without end (here /dev/zero) is refused at the length limit
/// instead of being read into memory.
#[test]
fn trace_diff_line_length_is_limited() {
    check(
        "diff_zero",
        &[("a.trace", EVENTS.as_bytes())],
        &["trace", "diff", "/dev/zero", "a.trace"],
        "picsim: error: /dev/zero:1: line longer than 65536 bytes",
    );
}

/// Maze, board, budget and firmware files are read up to a size limit.
#[test]
fn input_files_have_a_size_limit() {
    let hex = good_hex();
    let files: &[(&str, &[u8])] = &[("f.hex", hex.as_bytes())];
    check(
        "size_maze",
        files,
        &["run", "f.hex", "--maze", "/dev/zero", "--uart", "u.txt"],
        "picsim: error: /dev/zero: larger than 16 MiB, too big for a maze file",
    );
    check(
        "size_board",
        files,
        &[
            "run",
            "f.hex",
            "--maze",
            "m1",
            "--board",
            "/dev/zero",
            "--uart",
            "u.txt",
        ],
        "picsim: error: /dev/zero: larger than 16 MiB, too big for a board file",
    );
    check(
        "size_budget",
        files,
        &["budget", "--budget", "/dev/zero"],
        "picsim: error: /dev/zero: larger than 16 MiB, too big for a budget file",
    );
    check(
        "size_firmware",
        files,
        &with_trace(&["run", "/dev/zero"]),
        "picsim: error: /dev/zero: larger than 16 MiB, too big for a firmware file",
    );
}

/// `--from` at or after `--to`: no instruction could be traced.
#[test]
fn cli_empty_trace_window() {
    let hex = good_hex();
    check(
        "cli_window",
        &[("f.hex", hex.as_bytes())],
        &with_trace(&[
            "run", "f.hex", "--cycles", "100", "--from", "50", "--to", "10",
        ]),
        "picsim: error: --from 50 --to 10: the instruction trace window is empty",
    );
    check(
        "cli_window_maze",
        &[("f.hex", hex.as_bytes())],
        &with_trace(&["run", "f.hex", "--maze", "m1", "--from", "7", "--to", "7"]),
        "picsim: error: --from 7 --to 7: the instruction trace window is empty",
    );
}

/// Old Mac line endings: gpasm reads the whole file as one line; picsim
/// refuses it instead of writing an empty HEX.
#[test]
fn asm_carriage_returns_without_line_feeds() {
    check(
        "asm_cr",
        &[("p.asm", b"    org 0\r    movlw 1\r    goto 0\r    end\r")],
        &["asm", "p.asm"],
        "picsim: error: p.asm:1: carriage returns without line feeds (old Mac line endings): \
         convert the file to LF or CRLF",
    );
}

#[test]
fn budget_file_without_limits() {
    for (name, text) in [("empty", &b""[..]), ("comments", b"# nothing here\n\n")] {
        check(
            &format!("budget_{name}"),
            &[("empty.budget", text)],
            &["budget", "--budget", "empty.budget"],
            "picsim: error: empty.budget: no limits",
        );
    }
}

/// `picsim budget` of an ELF without the robot's routines names the file.
#[test]
fn budget_of_an_elf_without_the_robot_symbols_names_the_file() {
    let s = Scratch::new(
        "budget_nosym",
        &[("p.asm", b"    org 0\nstart:\n    goto start\n    end\n")],
    );
    let (code, err) = picsim(&s.dir, &["asm", "p.asm", "--elf"]);
    assert_eq!(code, 0, "{err}");
    let before = s.listing();
    let (code, err) = picsim(&s.dir, &["budget", "p.elf"]);
    assert_eq!(code, 2, "{err}");
    assert_eq!(
        err.lines().collect::<Vec<_>>(),
        ["picsim: error: p.elf: the image has no code symbol `scan` (use an ELF or a built image)"]
    );
    assert_eq!(s.listing(), before);
}

// ---- #22: the command line as a newcomer meets it ------------------------

/// #22 point 1: a missing argument is named, the hint names the
/// subcommand's help, and a near miss gets a suggestion.
#[test]
fn cli_missing_arguments_are_named() {
    for (args, line) in [
        (
            &["asm"][..],
            "picsim: error: the following required arguments were not provided: <INPUT> (see `picsim asm --help`)",
        ),
        (
            &["disasm"],
            "picsim: error: the following required arguments were not provided: <FIRMWARE> (see `picsim disasm --help`)",
        ),
        (
            &["ann", "build"],
            "picsim: error: the following required arguments were not provided: --output <OUTPUT> (see `picsim ann build --help`)",
        ),
        (
            &["trace", "diff", "a"],
            "picsim: error: the following required arguments were not provided: <B> (see `picsim trace diff --help`)",
        ),
        (
            &["sweep", "merge"],
            "picsim: error: the following required arguments were not provided: <FILES>... (see `picsim sweep merge --help`)",
        ),
        (
            &["mazes", "--asci"],
            "picsim: error: unexpected argument '--asci' found (did you mean '--ascii'?) (see `picsim mazes --help`)",
        ),
    ] {
        check("cli_missing", &[], args, line);
    }
}

/// #22 point 1: `picsim` alone (or `picsim ann`) shows the commands.
#[test]
fn cli_without_a_command_lists_the_commands() {
    let s = Scratch::new("cli_bare", &[]);
    let (code, err) = picsim(&s.dir, &[]);
    assert_eq!(code, 2, "{err}");
    for cmd in ["run", "asm", "disasm", "mazes", "trace", "sweep", "budget"] {
        assert!(
            err.lines().any(|l| l.trim_start().starts_with(cmd)),
            "`{cmd}` is not listed:\n{err}"
        );
    }
    let (code, err) = picsim(&s.dir, &["ann"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("train") && err.contains("build"), "{err}");
}

/// #22 point 2: an output on stdout is alone there (the summary goes to
/// stderr), and two outputs on stdout are a usage error.
#[test]
fn cli_an_output_on_stdout_is_alone_there() {
    let s = Scratch::new("cli_svg_stdout", &[]);
    let (code, out, err) = picsim_out(
        &s.dir,
        &["run", "--maze", "m2", "--max-time", "1", "--svg", "-"],
    );
    assert!(code == 0 || code == 1, "{err}");
    assert!(out.trim_start().starts_with('<'), "{out:.200}");
    assert!(
        out.trim_end().ends_with("</svg>"),
        "stdout is not the SVG alone"
    );
    assert!(err.contains("outcome"), "the summary is on stderr: {err}");
    check(
        "cli_two_stdout",
        &[],
        &["run", "--maze", "m1", "--svg", "-", "--vcd", "-"],
        "picsim: error: run: --vcd and --svg write to stdout (`-`): only one output can; give the others a file",
    );
}

/// #22 point 4: a maze run's instruction trace needs a window end.
#[test]
fn cli_maze_instruction_trace_needs_a_window() {
    check(
        "cli_insn_window",
        &[],
        &["run", "--maze", "m1", "--trace-insn", "t.trace"],
        "picsim: error: run: --trace-insn in a maze run needs a window end, --to CYCLE (and --from CYCLE): a whole run is hundreds of millions of instructions, some 40 bytes each",
    );
}

/// #22 point 5 / #14 point 5: options of the robot's world are refused
/// on the bare chip, by name (--board, --uart, --max-time, --trace and
/// --vcd apply to it: tests/cli/board_run.rs).
#[test]
fn cli_maze_options_on_the_bare_chip_are_refused() {
    let hex = good_hex();
    for (opt, value) in [
        ("--seed", "3"),
        ("--noise", "5"),
        ("--svg", "p.svg"),
        ("--trace-calls", "main"),
    ] {
        check(
            "cli_bare_world",
            &[("f.hex", hex.as_bytes())],
            &["run", "f.hex", "--cycles", "100", opt, value],
            &format!(
                "picsim: error: run: {opt} is for maze runs (--maze): the bare chip has no robot"
            ),
        );
    }
    check(
        "cli_bare_both_limits",
        &[("f.hex", hex.as_bytes())],
        &["run", "f.hex", "--cycles", "100", "--max-time", "1"],
        "picsim: error: the argument '--cycles <CYCLES>' cannot be used with '--max-time <MAX_TIME>' (see `picsim run --help`)",
    );
}

/// #22 point 6: the default cycle limit is documented, and a `--stop-at`
/// that is never reached is exit 1 with a line saying so.
#[test]
fn cli_stop_at_not_reached_is_exit_1() {
    let hex = good_hex();
    let s = Scratch::new("cli_stop_missed", &[("f.hex", hex.as_bytes())]);
    let (code, err) = picsim(&s.dir, &["run", "f.hex", "--stop-at", "5"]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.lines()
            .any(|l| l == "picsim: --stop-at 5 not reached: stopped by cycle limit"),
        "{err}"
    );
    let (code, err) = picsim(&s.dir, &["run", "f.hex", "--stop-at", "0"]);
    assert_eq!(code, 0, "{err}");
    let (code, help, _) = picsim_out(&s.dir, &["run", "--help"]);
    assert_eq!(code, 0);
    assert!(help.contains("[default: 5000]"), "{help}");
}

/// #22 point 7: the stop line says its base and explains a cycle count
/// past `--cycles`.
#[test]
fn cli_stop_line_names_the_base_and_the_straddle() {
    let hex = good_hex();
    let s = Scratch::new("cli_straddle", &[("f.hex", hex.as_bytes())]);
    // goto 0 takes two cycles: the one started at 1000 ends at 1002.
    let (code, err) = picsim(&s.dir, &["run", "f.hex", "--cycles", "1001"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        err.trim_end(),
        "picsim: stopped: cycle limit at cycle 1002 (decimal; 0x3EA in traces and dumps), PC 0000; --cycles 1001: the last instruction began before the limit and took 2 cycles"
    );
    let (_, trace, _) = picsim_out(
        &s.dir,
        &["run", "f.hex", "--cycles", "10", "--trace-insn", "-"],
    );
    assert!(trace.contains("# numbers are hexadecimal"), "{trace}");
}

/// A program with a subroutine and a data symbol, assembled to a HEX with
/// its ELF beside it.
const SUB_ASM: &[u8] =
    b"    cblock 0x20\ncounter\n    endc\n    org 0\nstart:\n    incf counter, f\n    call sub\n    goto start\nsub:\n    return\n    end\n";

/// #22 point 8: labels from the ELF beside a HEX, several stop locations,
/// SFR names and data symbols as register columns, and assembly source
/// sent to `picsim asm`.
#[test]
fn cli_stop_at_and_trace_regs_take_names() {
    let s = Scratch::new("cli_names", &[("p.asm", SUB_ASM)]);
    let (code, err) = picsim(&s.dir, &["asm", "p.asm", "--elf"]);
    assert_eq!(code, 0, "{err}");
    let (code, err) = picsim(&s.dir, &["run", "p.hex", "--stop-at", "sub"]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("breakpoint 0003"), "{err}");
    for list in [
        &["--stop-at", "0x7FF,sub"][..],
        &["--stop-at", "0x7FF", "--stop-at", "sub"],
    ] {
        let mut args = vec!["run", "p.hex"];
        args.extend_from_slice(list);
        let (code, err) = picsim(&s.dir, &args);
        assert_eq!(code, 0, "{args:?}: {err}");
        assert!(err.contains("breakpoint 0003"), "{err}");
    }
    let (code, trace, err) = picsim_out(
        &s.dir,
        &[
            "run",
            "p.hex",
            "--cycles",
            "20",
            "--trace-insn",
            "-",
            "--trace-regs",
            "PORTB,counter,0x21",
        ],
    );
    assert_eq!(code, 0, "{err}");
    assert!(
        trace.contains("# columns: T CYCLE PC OP W STATUS FSR PCLATH | 006 020 021"),
        "{trace}"
    );
    check(
        "cli_asm_to_run",
        &[("p.asm", SUB_ASM)],
        &["run", "p.asm"],
        "picsim: error: p.asm: assembly source, not a firmware image: assemble it first (`picsim asm p.asm -o p.hex`) and give the HEX",
    );
    check(
        "cli_regs_name",
        &[("f.hex", good_hex().as_bytes())],
        &with_trace(&["run", "f.hex", "--trace-regs", "nosuch"]),
        "picsim: error: --trace-regs: 'nosuch' is neither an address, an SFR name nor a data symbol of the image",
    );
}

/// #22 point 13: an instruction trace and an event trace are not two
/// versions of one trace.
#[test]
fn trace_diff_of_two_kinds_is_bad_input() {
    let insn = "# columns: T CYCLE PC OP W STATUS FSR PCLATH\nX 00000000 0000 2800 00 18 00 00\n";
    check(
        "diff_kinds",
        &[("a.insn", insn.as_bytes()), ("b.trace", EVENTS.as_bytes())],
        &["trace", "diff", "a.insn", "b.trace"],
        "picsim: error: a.insn is an instruction trace and b.trace is an event trace: trace diff compares two traces of one kind",
    );
}

/// #22 point 14: chip warnings of a bare run are on stderr, one line each,
/// at most ten and a count of the rest.
#[test]
fn cli_bare_run_shows_chip_warnings() {
    let s = Scratch::new(
        "cli_warnings",
        &[("r.asm", b"    org 0\nstart:\n    call start\n    end\n")],
    );
    let (code, err) = picsim(&s.dir, &["asm", "r.asm"]);
    assert_eq!(code, 0, "{err}");
    let (code, err) = picsim(&s.dir, &["run", "r.hex", "--cycles", "100"]);
    assert_eq!(code, 0, "{err}");
    let warnings: Vec<&str> = err
        .lines()
        .filter(|l| l.starts_with("picsim: warning: "))
        .collect();
    assert_eq!(warnings.len(), 11, "{err}");
    assert_eq!(
        warnings[0],
        "picsim: warning: cycle 16: stack-overflow pc=0000"
    );
    assert_eq!(warnings[10], "picsim: warning: 32 more warnings not shown");
}

/// #22 point 17: `--version` names the build, and traces carry it.
#[test]
fn cli_version_is_in_traces() {
    let s = Scratch::new("cli_version", &[("f.hex", good_hex().as_bytes())]);
    let (code, out, _) = picsim_out(&s.dir, &["--version"]);
    assert_eq!(code, 0);
    let version = out.trim().strip_prefix("picsim ").expect("picsim VERSION");
    assert!(version.starts_with(env!("CARGO_PKG_VERSION")), "{version}");
    let (_, trace, _) = picsim_out(
        &s.dir,
        &["run", "f.hex", "--cycles", "4", "--trace-insn", "-"],
    );
    assert!(
        trace.lines().any(|l| l == format!("# picsim={version}")),
        "{trace}"
    );
}

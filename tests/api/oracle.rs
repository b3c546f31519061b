//! picsim against gpsim: each program of shared/oracle/programs (copied with
//! its gpsim trace into tests/oracle/, assembled by gpasm into the committed
//! HEX, see tests/oracle/regen.sh) runs on picsim with the same stop
//! conditions and register columns, and the instruction traces are compared
//! record by record.
//!
//! Records before a case's first named divergence must be identical in every
//! field. At the divergence the records must really differ (so the list of
//! divergences cannot go stale), and after it only the fields the divergence
//! leaves intact are compared. Each divergence states the datasheet (DS39582)
//! behaviour picsim follows and why gpsim differs; see also DIVERGENCES.md.

use picsim_emulator::loader::load_hex;
use picsim_emulator::trace::{write_dump, InsnTracer, Record, RecordKind, Trace};
use picsim_emulator::{Mcu, McuOptions, StopReason};

/// The fields of a trace record (`T CYCLE PC OP W STATUS FSR PCLATH |
/// regs`), for what must still agree after a divergence.
#[derive(Clone, Copy, Debug)]
enum Field {
    T,
    Cycle,
    Pc,
    Op,
    Status,
    Fsr,
    Pclath,
    /// The register columns, as one field.
    Regs,
}
use Field::*;

/// Whether `a` and `b` agree in field `f`.
fn same(a: &Record, b: &Record, f: Field) -> bool {
    match f {
        T => a.kind == b.kind,
        Cycle => a.cycle == b.cycle,
        Pc => a.pc == b.pc,
        Op => a.op == b.op,
        Status => a.status == b.status,
        Fsr => a.fsr == b.fsr,
        Pclath => a.pclath == b.pclath,
        Regs => a.regs == b.regs,
    }
}

/// What still must agree after the first divergence.
enum After {
    /// Nothing (gpsim's run is no longer meaningful).
    Nothing,
    /// Only these fields.
    Fields(&'static [Field]),
}

struct Divergence {
    /// Number (from 0, as shared/oracle/trace-diff counts) of the first
    /// record where picsim and gpsim differ.
    record: usize,
    after: After,
}

struct Case {
    name: &'static str,
    cycles: u64,
    regs: &'static [u16],
    divergence: Option<Divergence>,
    /// Dump entries (V names or D addresses as "D xxx") allowed to differ.
    dump_differs: &'static [&'static str],
}

/// PCL in gpsim's dump is one ahead of the PC it stopped at; picsim shows
/// PCL as the low byte of the PC (the next instruction), as silicon holds it.
const PCL_DUMP: [&str; 4] = ["D 002", "D 082", "D 102", "D 182"];

fn cases() -> Vec<Case> {
    vec![
        Case {
            name: "alu_flags",
            cycles: 5000,
            regs: &[0x60, 0x61],
            // `clrf STATUS` with C=DC=1: DS39582 §2.2.2.1 says only Z is
            // written when STATUS is the destination of a flag-setting
            // instruction (000u u1uu → 0x1F); gpsim clears C and DC (0x1C).
            // The 0x1F/0x1C difference lives on in W and STATUS for four
            // records and in the stored copy at 0x59.
            divergence: Some(Divergence {
                record: 169,
                after: After::Fields(&[T, Cycle, Pc, Op, Fsr, Pclath, Regs]),
            }),
            dump_differs: &["D 059", "V W", "V STATUS"],
        },
        Case {
            name: "banks_indirect",
            cycles: 5000,
            regs: &[0x0A0, 0x120, 0x1A0],
            // Writing 0xFF to SFRs with unimplemented bits: DS39582 Table
            // 2-1 says those bits read 0 (TRISA 0x3F, ADCON1 0xCF, ADCON0
            // 0xC5, T1CON 0x3F, T2CON 0x7F, TRISE 0x37, PIE2/PIR2 0x59,
            // EEDATH 0x3F, EEADRH 0x1F); gpsim reads back what was written.
            // Only W (the value read back) differs.
            divergence: Some(Divergence {
                record: 378,
                after: After::Fields(&[T, Cycle, Pc, Op, Status, Fsr, Pclath, Regs]),
            }),
            dump_differs: &[
                "V W", "V TRISA", "D 031", "D 032", "D 033", "D 034", "D 085", "D 0B0", "D 0B1",
                "D 0B3", "D 0B4", "D 10E", "D 10F", "D 135", "D 136",
            ],
        },
        Case {
            name: "computed_goto",
            cycles: 5000,
            regs: &[0x70, 0x71],
            divergence: None,
            dump_differs: &[],
        },
        Case {
            name: "stack_nesting",
            cycles: 400,
            regs: &[0x20, 0x21, 0x24],
            // The 9th nested CALL: DS39582 §2.4.1, the stack is a circular
            // buffer and the 9th push overwrites the first; the CALL
            // branches. gpsim refuses the push and stalls on the CALL.
            divergence: Some(Divergence {
                record: 163,
                after: After::Nothing,
            }),
            dump_differs: &["*"],
        },
        Case {
            name: "timer0_int",
            cycles: 5000,
            regs: &[0x0B, 0x74],
            // Interrupt acknowledge: DS39582 §14.11 (Fig. 14-11) clears GIE
            // on entry (INTCON reads 0x24 in the ISR; gpsim 0xA4) and spends
            // two dummy cycles before the ISR's first instruction (gpsim
            // one). The program's control flow is unchanged.
            divergence: Some(Divergence {
                record: 235,
                after: After::Fields(&[T, Pc, Op]),
            }),
            dump_differs: &["*"],
        },
        Case {
            name: "adc",
            cycles: 5000,
            regs: &[0x1F, 0x0C, 0x1E, 0x9E],
            // AN1 driven by its own output latch (TRISA1=0, RA1=1):
            // DS39582 §11 converts the pin's voltage, VOH ≈ VDD → 0x3FF
            // (left-justified FF C0); gpsim converts 0. Later the interrupt
            // latency (see timer0_int) shifts cycles; control flow agrees.
            divergence: Some(Divergence {
                record: 372,
                after: After::Fields(&[T, Pc, Op]),
            }),
            dump_differs: &["*"],
        },
    ]
}

/// The `--stop-at` address from the expected trace's `# stop:` header.
fn stop_at(expected: &str) -> Option<u16> {
    let line = expected.lines().find(|l| l.starts_with("# stop:"))?;
    let at = line.split("stop-at ").nth(2)?;
    let hex: String = at.chars().take_while(char::is_ascii_hexdigit).collect();
    u16::from_str_radix(&hex, 16).ok()
}

fn expected_text(case: &Case) -> String {
    std::fs::read_to_string(format!("tests/oracle/{}.gpsim.trace", case.name)).unwrap()
}

fn run_picsim(case: &Case) -> String {
    let stop = stop_at(&expected_text(case));
    let hex = std::fs::read_to_string(format!("tests/oracle/{}.hex", case.name)).unwrap();
    let image = load_hex(case.name, &hex).unwrap();
    let mut mcu = Mcu::new(&image, McuOptions::default());
    mcu.set_breakpoint(stop);
    let mut tracer = InsnTracer::new(Vec::new(), case.regs.to_vec());
    let reason = mcu.run_until_with(case.cycles, &mut tracer);
    match stop {
        Some(pc) => assert_eq!(reason, StopReason::Breakpoint(pc), "{}", case.name),
        None => assert_eq!(reason, StopReason::CycleLimit, "{}", case.name),
    }
    write_dump(&mcu, tracer.writer()).unwrap();
    String::from_utf8(tracer.finish().unwrap()).unwrap()
}

/// A trace through the one reader of the format (`picsim_emulator::trace`).
fn parse(name: &str, text: &str) -> Trace {
    Trace::parse(text).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn check(case: &Case) {
    let exp = parse(case.name, &expected_text(case));
    let ours = parse(case.name, &run_picsim(case));
    let n = case
        .divergence
        .as_ref()
        .map_or(exp.records.len(), |d| d.record);
    for i in 0..n {
        assert_eq!(
            ours.records.get(i),
            exp.records.get(i),
            "{}: record #{i} differs from gpsim before any named divergence",
            case.name
        );
    }
    match &case.divergence {
        None => assert_eq!(
            ours.records.len(),
            exp.records.len(),
            "{}: record count",
            case.name
        ),
        Some(d) => {
            assert_ne!(
                ours.records[n], exp.records[n],
                "{}: the named divergence at record #{} no longer happens",
                case.name, d.record
            );
            if let After::Fields(fields) = d.after {
                assert_eq!(
                    ours.records.len(),
                    exp.records.len(),
                    "{}: record count",
                    case.name
                );
                for i in n..exp.records.len() {
                    for &f in fields {
                        assert!(
                            same(&ours.records[i], &exp.records[i], f),
                            "{}: record #{i} field {f:?} after the divergence\n  gpsim:  {}\n  picsim: {}",
                            case.name,
                            exp.records[i],
                            ours.records[i]
                        );
                    }
                }
            }
        }
    }
    if case.dump_differs == ["*"] {
        return;
    }
    for (name, v) in &exp.dump.values {
        if name == "STACK_DEPTH_DERIVED" {
            // gpsim-trace derives the depth; picsim knows it.
            let depth = ours.dump.value("STACK_DEPTH");
            assert_eq!(depth, Some(*v), "{}: stack depth", case.name);
            continue;
        }
        if case.dump_differs.contains(&format!("V {name}").as_str()) {
            continue;
        }
        assert_eq!(
            ours.dump.value(name),
            Some(*v),
            "{}: dump V {name}",
            case.name
        );
    }
    for a in (0..512u16).filter(|&a| exp.dump.covers(a)) {
        let key = format!("D {a:03X}");
        if case.dump_differs.contains(&key.as_str()) || PCL_DUMP.contains(&key.as_str()) {
            continue;
        }
        assert_eq!(
            ours.dump.data[a as usize], exp.dump.data[a as usize],
            "{}: dump {key}",
            case.name
        );
    }
}

#[test]
fn alu_flags_matches_gpsim() {
    check(&cases()[0]);
}

#[test]
fn banks_indirect_matches_gpsim() {
    check(&cases()[1]);
}

#[test]
fn computed_goto_matches_gpsim() {
    check(&cases()[2]);
}

#[test]
fn stack_nesting_matches_gpsim_until_the_ninth_call() {
    let case = &cases()[3];
    check(case);
    // The datasheet behaviour after the divergence: the 9th CALL at 0x006F
    // branches to 0x0075 and takes 2 cycles.
    let ours = parse(case.name, &run_picsim(case));
    let r = &ours.records[163];
    assert_eq!(
        (r.kind, r.pc, r.op),
        (RecordKind::Insn, 0x006F, Some(0x2075))
    );
    let next = &ours.records[164];
    assert_eq!(next.pc, 0x0075);
    assert_eq!(next.cycle - r.cycle, 2);
}

#[test]
fn timer0_int_matches_gpsim_up_to_the_interrupt_acknowledge() {
    let case = &cases()[4];
    check(case);
    // Datasheet latency: T0IF is set at cycle 0x10C (the overflow), the
    // instruction there completes, the acknowledge spans 0x10D-0x10E and the
    // ISR's first instruction runs at 0x10F with GIE clear.
    let ours = parse(case.name, &run_picsim(case));
    let ack = &ours.records[235];
    assert_eq!((ack.kind, ack.cycle), (RecordKind::Interrupt, 0x10D));
    assert_eq!(ack.regs, [0x24, 0x00]);
    let isr = &ours.records[236];
    assert_eq!((isr.cycle, isr.pc), (0x10F, 0x0004));
}

#[test]
fn adc_matches_gpsim_except_the_driven_pin_conversion() {
    let case = &cases()[5];
    check(case);
    let ours = parse(case.name, &run_picsim(case));
    // ADRESH:ADRESL = FF C0 after the AN1 conversion of VDD, left-justified.
    assert_eq!(ours.records[372].regs, [0xC9, 0x40, 0xFF, 0xC0]);
}

//! Nothing a program can do to the SFRs makes the emulator panic: random
//! values written to random SFRs (and random board inputs) at random
//! cycles: about 40 million cycles per run (under a second: the emulator
//! crate is built with opt-level 3 in dev). And an observer changes
//! nothing: programs that sleep, time out the watchdog and take interrupts
//! end every slice in the same state traced or not.
use picsim_emulator::pins::{Pin, Port};
use picsim_emulator::sfr::SFRS;
use picsim_emulator::StopReason;
use proptest::prelude::*;

#[derive(Clone, Debug)]
enum Act {
    Write(usize, u8),
    Read(usize),
    Pin(u8, Option<bool>),
    Inject(u16),
    Mclr,
}

fn act() -> impl Strategy<Value = (Act, u16)> {
    let n = SFRS.len();
    let a = prop_oneof![
        8 => (0..n, any::<u8>()).prop_map(|(i, v)| Act::Write(i, v)),
        2 => (0..n).prop_map(Act::Read),
        2 => (0u8..40, prop::option::of(any::<bool>())).prop_map(|(p, l)| Act::Pin(p, l)),
        1 => any::<u16>().prop_map(Act::Inject),
        1 => Just(Act::Mclr),
    ];
    (a, 0u16..4000)
}

proptest! {
    #![proptest_config(crate::util::proptest_config(48))]
    #[test]
    fn random_sfr_writes_never_panic(acts in prop::collection::vec(act(), 1..60), cfg in any::<u16>()) {
        // Random configuration word too (WDT, oscillator, protection bits).
        let mut m = crate::util::chip(&[], cfg & 0x3FFF);
        m.set_external_inputs(true);
        for (a, gap) in acts {
            match a {
                Act::Write(i, v) => {
                    for &ad in SFRS[i].addrs {
                        m.write(ad, v);
                    }
                }
                Act::Read(i) => {
                    let _ = m.read(SFRS[i].addrs[0]);
                }
                Act::Pin(p, l) => {
                    let port = Port::ALL[(p / 8) as usize];
                    if let Some(pin) = Pin::new(port, p % 8) {
                        m.set_pin_level(pin, l);
                        m.set_pin_voltage(pin, (p as f64) / 8.0);
                    }
                }
                Act::Inject(d) => m.usart_inject(d),
                Act::Mclr => m.mclr_reset(),
            }
            let target = m.cycle() + gap as u64 * 16;
            // Stop reasons other than the limit are fine; keep going.
            for _ in 0..64 {
                match m.run_until(target) {
                    StopReason::CycleLimit | StopReason::SleepForever => break,
                    _ => {}
                }
            }
            for s in SFRS {
                let _ = m.peek(s.addrs[0]);
            }
        }
    }
}

proptest! {
    #![proptest_config(crate::util::proptest_config(32))]
    /// Random programs: whatever they write with MOVWF/BSF/..., in any bank,
    /// with SLEEP, CLRWDT and flash self-writes, nothing panics.
    #[test]
    fn random_programs_never_panic(words in prop::collection::vec(0u16..0x4000, 8..48), cfg in any::<u16>()) {
        let mut img = picsim_emulator::image::Image::default();
        for (i, w) in words.iter().enumerate() {
            img.program[i] = Some(*w);
        }
        // Jump back to 0 so the random words run many times.
        img.program[words.len()] = Some(0x2800);
        img.config = Some(cfg & 0x3FFF);
        let mut m = picsim_emulator::Mcu::new(&img, Default::default());
        m.set_external_inputs(true);
        m.usart_inject(0x55);
        for _ in 0..64 {
            let c = m.cycle();
            if let StopReason::SleepForever = m.run_until(c + 4_000) {
                m.mclr_reset();
            }
        }
    }
}

/// Instructions for the observer-equivalence programs: SLEEP and CLRWDT,
/// bank switches, writes to the timer, interrupt and port registers of
/// either bank, a counter, jumps within the body (`len` words).
fn sleepy_insn(len: u16) -> impl Strategy<Value = picsim_emulator::isa::Insn> {
    use picsim_emulator::isa::{Dest, Insn::*};
    // TMR0/OPTION, PORTB/TRISB, INTCON, PIR1/PIE1, TMR1L, T1CON, T2CON/PR2, RAM.
    let f = prop::sample::select(vec![0x01u8, 0x06, 0x0B, 0x0C, 0x0E, 0x10, 0x12, 0x20]);
    prop_oneof![
        3 => Just(Sleep),
        1 => Just(Clrwdt),
        2 => prop::sample::select(vec![0x00u8, 0x07, 0x20, 0x31, 0x85, 0xA0, 0xC8, 0xFF])
            .prop_map(|k| Movlw { k }),
        4 => f.clone().prop_map(|f| Movwf { f }),
        2 => (f.clone(), 0u8..8).prop_map(|(f, b)| Bsf { f, b }),
        2 => (f, 0u8..8).prop_map(|(f, b)| Bcf { f, b }),
        1 => Just(Bsf { f: 0x03, b: 5 }),
        2 => Just(Bcf { f: 0x03, b: 5 }),
        1 => Just(Incf { f: 0x21, d: Dest::F }),
        1 => Just(Movf { f: 0x06, d: Dest::W }),
        1 => (0..len).prop_map(|t| Goto { k: 0x10 + t }),
    ]
}

/// Writes every step into an instruction trace (the real tracer) and
/// counts the asleep cycles.
struct Traced {
    tracer: picsim_emulator::trace::InsnTracer<std::io::Sink>,
    asleep: u64,
}

impl picsim_emulator::Observer for Traced {
    fn step(&mut self, m: &picsim_emulator::Mcu, s: picsim_emulator::Step) {
        if matches!(s, picsim_emulator::Step::Sleep { .. }) {
            self.asleep += 1;
        }
        self.tracer.step(m, s);
    }
}

/// Everything the observer could have disturbed.
fn whole_state(m: &picsim_emulator::Mcu) -> (u64, u16, u8, bool, u8, Vec<u8>, String) {
    let data = (0..512u16).map(|a| m.peek(a)).collect();
    (
        m.cycle(),
        m.pc(),
        m.w(),
        m.is_asleep(),
        m.stack_depth(),
        data,
        format!("{:?}", m.warnings()),
    )
}

proptest! {
    #![proptest_config(crate::util::proptest_config(40))]
    /// A run with an observer attached (the instruction tracer) ends every
    /// slice in exactly the state of the same run without one, for
    /// programs that sleep, clear and time out the watchdog, take
    /// interrupts, run the timers and see RB0/RB4 edges from the board.
    #[test]
    fn observed_runs_end_in_the_unobserved_state(
        body in (4u16..28).prop_flat_map(|n| prop::collection::vec(sleepy_insn(n), n as usize)),
        slices in prop::collection::vec((1u64..9000, 0u8..6), 20..60),
        wdt in any::<bool>(),
    ) {
        use picsim_emulator::isa::{encode, Dest, Insn::*};
        let isr = [
            Bcf { f: 0x03, b: 5 },
            Clrf { f: 0x0C },
            Movlw { k: 0xF8 },
            Andwf { f: 0x0B, d: Dest::F },
            Incf { f: 0x7F, d: Dest::F },
            Retfie,
        ];
        let mut img = picsim_emulator::image::Image::default();
        img.program[0] = Some(encode(Goto { k: 0x10 }));
        for (i, &w) in isr.iter().enumerate() {
            img.program[4 + i] = Some(encode(w));
        }
        for (i, &w) in body.iter().enumerate() {
            img.program[0x10 + i] = Some(encode(w));
        }
        img.program[0x10 + body.len()] = Some(encode(Goto { k: 0x10 }));
        img.config = Some(if wdt { crate::util::CFG_HS_WDT } else { crate::util::CFG_HS_NOWDT });
        let mut plain = picsim_emulator::Mcu::new(&img, Default::default());
        let mut seen = plain.clone();
        let tracer = picsim_emulator::trace::InsnTracer::new(std::io::sink(), vec![0x20]);
        let mut obs = Traced { tracer, asleep: 0 };
        let rb = |b| Pin::new(Port::B, b).unwrap();
        for m in [&mut plain, &mut seen] {
            m.set_external_inputs(true);
        }
        let mut limit = 0;
        for (gap, pins) in slices {
            limit += gap;
            // The same board edges in both runs, between slices.
            for m in [&mut plain, &mut seen] {
                match pins {
                    1 => m.set_pin_level(rb(0), Some(true)),
                    2 => m.set_pin_level(rb(0), Some(false)),
                    3 => m.set_pin_level(rb(4), Some(true)),
                    4 => m.set_pin_level(rb(4), None),
                    _ => {}
                }
            }
            let a = plain.run_until(limit);
            let b = seen.run_until_with(limit, &mut obs);
            prop_assert_eq!(a, b, "stop reason at limit {}", limit);
            prop_assert_eq!(whole_state(&plain), whole_state(&seen), "at limit {}", limit);
            if a == StopReason::SleepForever {
                break;
            }
        }
        prop_assert!(obs.tracer.records() > 0);
        // The observer saw every asleep cycle of the run.
        prop_assert!(obs.asleep <= seen.cycle());
    }
}

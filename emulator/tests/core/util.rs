//! Shared harness of the core tests (`crate::util`), with a check of the
//! harness itself.

use picsim_emulator::image::Image;
use picsim_emulator::isa::{encode, Dest, Insn};
use picsim_emulator::{Mcu, McuOptions, Observer, Step};
use proptest::prelude::*;

pub use picsim_emulator::isa::Dest::{F, W};
pub use picsim_emulator::mcu::status::{C, DC, IRP, PD, RP0, RP1, TO, Z};
pub use picsim_emulator::sfr::addr;

/// Config word: HS oscillator, WDT off, LVP off, PWRT on (no watchdog resets
/// in long exhaustive loops).
pub const CFG: u16 = 0x3F72;

/// TO and PD as after power-on: OR this into any STATUS a test pokes.
pub const TOPD: u8 = TO | PD;

/// Either destination of a byte-oriented instruction (for proptests).
pub fn dest() -> impl Strategy<Value = Dest> {
    prop_oneof![Just(Dest::W), Just(Dest::F)]
}

/// The byte- and bit-oriented instructions on the file operands `file`
/// picks, with either destination and any bit (for the random programs of
/// `fast_path` and `engine`).
pub fn file_insn<S>(file: S) -> BoxedStrategy<Insn>
where
    S: Strategy<Value = u8> + Clone + 'static,
{
    use Insn::*;
    let file2 = file.clone();
    let fd = move || (file.clone(), dest());
    let byte = prop_oneof![
        fd().prop_map(|(f, d)| Addwf { f, d }),
        fd().prop_map(|(f, d)| Subwf { f, d }),
        fd().prop_map(|(f, d)| Andwf { f, d }),
        fd().prop_map(|(f, d)| Iorwf { f, d }),
        fd().prop_map(|(f, d)| Xorwf { f, d }),
        fd().prop_map(|(f, d)| Comf { f, d }),
        fd().prop_map(|(f, d)| Decf { f, d }),
        fd().prop_map(|(f, d)| Movf { f, d }),
        fd().prop_map(|(f, d)| Incf { f, d }),
        fd().prop_map(|(f, d)| Rlf { f, d }),
        fd().prop_map(|(f, d)| Rrf { f, d }),
        fd().prop_map(|(f, d)| Swapf { f, d }),
        fd().prop_map(|(f, d)| Decfsz { f, d }),
        fd().prop_map(|(f, d)| Incfsz { f, d }),
        fd().prop_map(|(f, _)| Movwf { f }),
        fd().prop_map(|(f, _)| Clrf { f }),
    ];
    let fb = move || (file2.clone(), 0u8..8);
    let bit = prop_oneof![
        fb().prop_map(|(f, b)| Bsf { f, b }),
        fb().prop_map(|(f, b)| Bcf { f, b }),
        fb().prop_map(|(f, b)| Btfsc { f, b }),
        fb().prop_map(|(f, b)| Btfss { f, b }),
    ];
    prop_oneof![4 => byte, 1 => bit].boxed()
}

/// An interrupt service routine that saves W and STATUS in common RAM
/// (0x7C, 0x7D), runs `body`, restores them and returns (DS39582 §14.12).
pub fn isr_saving(body: &[Insn]) -> Vec<Insn> {
    use Insn::*;
    let mut isr = vec![
        Movwf { f: 0x7C },
        Swapf { f: 0x03, d: W },
        Movwf { f: 0x7D },
    ];
    isr.extend_from_slice(body);
    isr.extend([
        Swapf { f: 0x7D, d: W },
        Movwf { f: 0x03 },
        Swapf { f: 0x7C, d: F },
        Swapf { f: 0x7C, d: W },
        Retfie,
    ]);
    isr
}

/// An image with `insns` at `org..` (the rest erased).
pub fn image_at(org: u16, insns: &[Insn]) -> Image {
    let mut img = Image::default();
    for (i, &insn) in insns.iter().enumerate() {
        img.program[(org as usize + i) & 0x1FFF] = Some(encode(insn));
    }
    img.config = Some(CFG);
    img
}

/// Place several blocks: `(org, insns)`.
pub fn image_blocks(blocks: &[(u16, &[Insn])]) -> Image {
    let mut img = Image::default();
    for &(org, insns) in blocks {
        for (i, &insn) in insns.iter().enumerate() {
            img.program[(org as usize + i) & 0x1FFF] = Some(encode(insn));
        }
    }
    img.config = Some(CFG);
    img
}

/// A chip after power-on with `insns` at 0.
pub fn chip(insns: &[Insn]) -> Mcu {
    Mcu::new(&image_at(0, insns), McuOptions::default())
}

/// A chip with `insns` at `org` and the PC set there.
pub fn chip_at(org: u16, insns: &[Insn]) -> Mcu {
    let mut m = Mcu::new(&image_at(org, insns), McuOptions::default());
    m.set_pc(org);
    m
}

/// A chip from several blocks, PC at 0.
pub fn chip_blocks(blocks: &[(u16, &[Insn])]) -> Mcu {
    Mcu::new(&image_blocks(blocks), McuOptions::default())
}

/// Counts executed instructions (and interrupts).
#[derive(Debug, Default)]
pub struct Count {
    pub insns: u64,
    pub irqs: u64,
    pub last: Option<Step>,
}

impl Observer for Count {
    fn step(&mut self, _: &Mcu, step: Step) {
        match step {
            Step::Insn { .. } => self.insns += 1,
            Step::Interrupt { .. } => self.irqs += 1,
            Step::Sleep { .. } => {}
        }
        self.last = Some(step);
    }
}

/// Execute exactly one instruction (whole instructions run to the limit, so
/// a limit one cycle ahead runs one); returns the cycles it took.
pub fn step(m: &mut Mcu) -> u64 {
    let c = m.cycle();
    m.run_until(c + 1);
    m.cycle() - c
}

/// `step` checked with an observer: exactly one instruction ran.
pub fn step_checked(m: &mut Mcu) -> u64 {
    let c = m.cycle();
    let mut n = Count::default();
    m.run_until_with(c + 1, &mut n);
    assert_eq!(n.insns, 1, "one step ran {} instructions", n.insns);
    m.cycle() - c
}

/// Execute `n` instructions; the total cycles.
pub fn steps(m: &mut Mcu, n: usize) -> u64 {
    (0..n).map(|_| step(m)).sum()
}

/// The ALU flags C, DC, Z of STATUS.
pub fn flags(m: &Mcu) -> u8 {
    m.status() & (C | DC | Z)
}

/// Set the ALU flags (and bank 0, TO = PD = 1).
pub fn set_flags(m: &mut Mcu, f: u8) {
    m.poke(addr::STATUS, TOPD | (f & (C | DC | Z)));
}

#[test]
fn harness_step_runs_exactly_one_instruction() {
    use Insn::*;
    let mut m = chip(&[
        Nop,
        Goto { k: 3 },
        Nop,
        Movlw { k: 7 },
        Btfss { f: 3, b: 2 },
        Nop,
        Nop,
    ]);
    assert_eq!(step_checked(&mut m), 1);
    assert_eq!(m.pc(), 1);
    assert_eq!(step_checked(&mut m), 2);
    assert_eq!(m.pc(), 3);
    assert_eq!(step_checked(&mut m), 1);
    assert_eq!(m.w(), 7);
    // Z is clear after power-on: btfss not taken.
    assert_eq!(step_checked(&mut m), 1);
    assert_eq!(m.pc(), 5);
    assert_eq!(m.cycle(), 5);
}

/// A proptest configuration of `cases` cases whose failure seeds are kept
/// beside the test's source file (`<module>.proptest-regressions`, e.g.
/// `core/fast_path.proptest-regressions`), as they were when every module
/// was a binary of its own. (Proptest's default would put them in
/// `tests/proptest-regressions/<module>.txt`, having found `main.rs`, where
/// the modules of different binaries would share names.)
pub fn proptest_config(cases: u32) -> proptest::test_runner::Config {
    proptest::test_runner::Config {
        cases,
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::WithSource("proptest-regressions"),
        )),
        ..proptest::test_runner::Config::default()
    }
}

//! Random programs with bank switching (RP0) and indirect addressing
//! (FSR/INDF) against a reference model with its own memory map: bank 0/1
//! GPRs, common RAM 0x70-0x7F shared by both banks, INDF through FSR.

use crate::util::*;
use picsim_emulator::isa::Dest;
use picsim_emulator::isa::Insn::{self, *};
use proptest::prelude::*;

/// The data addresses the programs touch (canonical).
const CELLS: [u16; 10] = [0x20, 0x21, 0x22, 0x23, 0xA0, 0xA1, 0xA2, 0xA3, 0x70, 0x71];
/// File operands: four banked GPR offsets, two common-RAM ones, INDF.
const FILES: [u8; 7] = [0x20, 0x21, 0x22, 0x23, 0x70, 0x71, 0x00];
/// FSR values: every cell, and the bank 1 view of common RAM.
const FSRS: [u8; 12] = [
    0x20, 0x21, 0x22, 0x23, 0xA0, 0xA1, 0xA2, 0xA3, 0x70, 0x71, 0xF0, 0xF1,
];

/// The reference model of the core, written from Table 15-2 without the
/// emulator's tricks (no predecoding, flags as booleans, its own address
/// decode): banks 0/1 through RP0, common RAM 0x70-0x7F in both, INDF
/// through FSR, STATUS and FSR as registers. Every instruction of the
/// random programs here and in `props.rs`; one cycle, two for a skip that
/// skips.
#[derive(Clone, Debug)]
pub(crate) struct Model {
    pub w: u8,
    /// Data memory by canonical address (common RAM at 0x70-0x7F).
    pub mem: [u8; 512],
    pub c: bool,
    pub dc: bool,
    pub z: bool,
    pub rp0: bool,
    pub fsr: u8,
    pub pc: u16,
}

/// The model's own address decode (common RAM folding).
fn canon(a: u16) -> u16 {
    if a & 0x7F >= 0x70 {
        0x70 | (a & 0x0F)
    } else {
        a
    }
}

impl Model {
    /// W = `w`, C/DC/Z from the low bits of `flags`, bank `rp0`, FSR
    /// `fsr`, PC 0, memory cleared.
    pub fn new(w: u8, flags: u8, rp0: bool, fsr: u8) -> Model {
        Model {
            w,
            mem: [0; 512],
            c: flags & C != 0,
            dc: flags & DC != 0,
            z: flags & Z != 0,
            rp0,
            fsr,
            pc: 0,
        }
    }
    fn addr(&self, f: u8) -> u16 {
        let a = if f == 0 {
            self.fsr as u16
        } else {
            (self.rp0 as u16) << 7 | f as u16
        };
        canon(a)
    }
    pub fn status(&self) -> u8 {
        TOPD | (self.rp0 as u8) << 5 | (self.z as u8) << 2 | (self.dc as u8) << 1 | self.c as u8
    }
    /// Memory at file address `f` of the current bank (canonical).
    pub fn at(&self, f: u16) -> u8 {
        self.mem[canon(f) as usize]
    }
    fn rd(&self, f: u8) -> u8 {
        match f {
            3 => self.status(),
            4 => self.fsr,
            _ => self.mem[self.addr(f) as usize],
        }
    }
    fn wr(&mut self, f: u8, v: u8) {
        match f {
            3 => {
                self.rp0 = v & RP0 != 0;
                self.c = v & C != 0;
                self.dc = v & DC != 0;
                self.z = v & Z != 0;
            }
            4 => self.fsr = v,
            _ => {
                let a = self.addr(f);
                self.mem[a as usize] = v;
            }
        }
    }
    fn put(&mut self, f: u8, d: Dest, v: u8) {
        match d {
            Dest::W => self.w = v,
            Dest::F => self.wr(f, v),
        }
    }
    /// `a + b + cin` with C, DC and Z (a subtraction is `a + !b + 1`).
    fn add(&mut self, a: u8, b: u8, cin: u16) -> u8 {
        let s = a as u16 + b as u16 + cin;
        self.c = s > 0xFF;
        self.dc = (a as u16 & 0xF) + (b as u16 & 0xF) + cin > 0xF;
        let r = s as u8;
        self.z = r == 0;
        r
    }
    /// A result that sets Z only.
    fn z_only(&mut self, f: u8, d: Dest, r: u8) {
        self.z = r == 0;
        self.put(f, d, r);
    }
    /// One instruction; its cycles.
    pub fn exec(&mut self, insn: Insn) -> u64 {
        self.pc += 1;
        let mut skip = false;
        match insn {
            Movlw { k } => self.w = k,
            Movwf { f } => self.wr(f, self.w),
            Addwf { f, d } => {
                let r = self.add(self.rd(f), self.w, 0);
                self.put(f, d, r);
            }
            Subwf { f, d } => {
                let r = self.add(self.rd(f), !self.w, 1);
                self.put(f, d, r);
            }
            Addlw { k } => self.w = self.add(self.w, k, 0),
            Sublw { k } => self.w = self.add(k, !self.w, 1),
            Andwf { f, d } => self.z_only(f, d, self.rd(f) & self.w),
            Iorwf { f, d } => self.z_only(f, d, self.rd(f) | self.w),
            Xorwf { f, d } => self.z_only(f, d, self.rd(f) ^ self.w),
            Comf { f, d } => self.z_only(f, d, !self.rd(f)),
            Incf { f, d } => self.z_only(f, d, self.rd(f).wrapping_add(1)),
            Decf { f, d } => self.z_only(f, d, self.rd(f).wrapping_sub(1)),
            Movf { f, d } => self.z_only(f, d, self.rd(f)),
            Andlw { k } => self.z_only(0, Dest::W, self.w & k),
            Iorlw { k } => self.z_only(0, Dest::W, self.w | k),
            Xorlw { k } => self.z_only(0, Dest::W, self.w ^ k),
            Clrw => self.z_only(0, Dest::W, 0),
            Clrf { f } => {
                self.wr(f, 0);
                self.z = true;
            }
            Rlf { f, d } => {
                let a = self.rd(f);
                let r = a << 1 | self.c as u8;
                self.c = a & 0x80 != 0;
                self.put(f, d, r);
            }
            Rrf { f, d } => {
                let a = self.rd(f);
                let r = a >> 1 | (self.c as u8) << 7;
                self.c = a & 1 != 0;
                self.put(f, d, r);
            }
            Swapf { f, d } => {
                let a = self.rd(f);
                self.put(f, d, a.rotate_left(4));
            }
            Bsf { f, b } => {
                let v = self.rd(f) | 1 << b;
                self.wr(f, v);
            }
            Bcf { f, b } => {
                let v = self.rd(f) & !(1 << b);
                self.wr(f, v);
            }
            Btfsc { f, b } => skip = self.rd(f) & 1 << b == 0,
            Btfss { f, b } => skip = self.rd(f) & 1 << b != 0,
            Decfsz { f, d } => {
                let r = self.rd(f).wrapping_sub(1);
                self.put(f, d, r);
                skip = r == 0;
            }
            Incfsz { f, d } => {
                let r = self.rd(f).wrapping_add(1);
                self.put(f, d, r);
                skip = r == 0;
            }
            Nop => {}
            other => panic!("not modelled: {other:?}"),
        }
        if skip {
            self.pc += 1;
            2
        } else {
            1
        }
    }
}

fn file() -> impl Strategy<Value = u8> {
    prop::sample::select(FILES.to_vec())
}

/// One "op": usually one instruction; FSR loads are `nop; movlw k; movwf
/// FSR` so that a skip before them can only skip the NOP.
fn op() -> impl Strategy<Value = Vec<Insn>> {
    prop_oneof![
        any::<u8>().prop_map(|k| vec![Movlw { k }]),
        file().prop_map(|f| vec![Movwf { f }]),
        (file(), dest()).prop_map(|(f, d)| vec![Addwf { f, d }]),
        (file(), dest()).prop_map(|(f, d)| vec![Subwf { f, d }]),
        (file(), dest()).prop_map(|(f, d)| vec![Xorwf { f, d }]),
        (file(), dest()).prop_map(|(f, d)| vec![Incf { f, d }]),
        (file(), dest()).prop_map(|(f, d)| vec![Movf { f, d }]),
        (file(), dest()).prop_map(|(f, d)| vec![Rlf { f, d }]),
        (file(), dest()).prop_map(|(f, d)| vec![Swapf { f, d }]),
        (file(), dest()).prop_map(|(f, d)| vec![Decfsz { f, d }]),
        (file(), dest()).prop_map(|(f, d)| vec![Incfsz { f, d }]),
        file().prop_map(|f| vec![Clrf { f }]),
        any::<u8>().prop_map(|k| vec![Addlw { k }]),
        any::<u8>().prop_map(|k| vec![Sublw { k }]),
        (file(), 0u8..8).prop_map(|(f, b)| vec![Bsf { f, b }]),
        (file(), 0u8..8).prop_map(|(f, b)| vec![Bcf { f, b }]),
        (file(), 0u8..8).prop_map(|(f, b)| vec![Btfsc { f, b }]),
        (file(), 0u8..8).prop_map(|(f, b)| vec![Btfss { f, b }]),
        // Bank switches and tests of RP0 / the flags.
        Just(vec![Bsf { f: 3, b: 5 }]),
        Just(vec![Bcf { f: 3, b: 5 }]),
        Just(vec![Bsf { f: 3, b: 5 }]),
        Just(vec![Bcf { f: 3, b: 5 }]),
        (0u8..3).prop_map(|b| vec![Btfss { f: 3, b }]),
        Just(vec![Btfsc { f: 3, b: 5 }]),
        Just(vec![Movf { f: 3, d: Dest::W }]),
        Just(vec![Movf { f: 4, d: Dest::W }]),
        prop::sample::select(FSRS.to_vec()).prop_map(|k| vec![Nop, Movlw { k }, Movwf { f: 4 }]),
        prop::sample::select(FSRS.to_vec()).prop_map(|k| vec![Nop, Movlw { k }, Movwf { f: 4 }]),
    ]
}

proptest! {
    #![proptest_config(proptest_config(1000))]

    #[test]
    fn prop_banked_and_indirect_programs_match_the_model(
        ops in prop::collection::vec(op(), 1..40),
        w: u8,
        init in prop::array::uniform10(any::<u8>()),
        fsr in prop::sample::select(FSRS.to_vec()),
        rp0: bool,
        fl in 0u8..8,
    ) {
        let prog: Vec<Insn> = ops.concat();
        let mut model = Model::new(w, fl, rp0, fsr);
        let mut padded = prog.clone();
        padded.extend([Nop, Nop]);
        let mut m = chip(&padded);
        for (i, &a) in CELLS.iter().enumerate() {
            model.mem[a as usize] = init[i];
            m.poke(a, init[i]);
        }
        m.set_w(w);
        m.poke(addr::FSR, fsr);
        m.poke(addr::STATUS, model.status());
        let mut cycles = 0;
        while (model.pc as usize) < prog.len() {
            let pc = model.pc;
            let insn = prog[pc as usize];
            let expect = model.exec(insn);
            cycles += expect;
            prop_assert_eq!(step(&mut m), expect, "cycles of {:?} at {}", insn, pc);
            prop_assert_eq!(m.pc(), model.pc, "PC after {:?} at {}", insn, pc);
            prop_assert_eq!(m.w(), model.w, "W after {:?} at {}", insn, pc);
            prop_assert_eq!(m.status(), model.status(), "STATUS after {:?} at {}", insn, pc);
            prop_assert_eq!(m.peek(addr::FSR), model.fsr);
        }
        for &a in &CELLS {
            prop_assert_eq!(m.peek(a), model.mem[a as usize], "RAM {:#x}", a);
            // The mirrors of common RAM agree.
            if a >= 0x70 {
                prop_assert_eq!(m.peek(a | 0x80), model.mem[a as usize]);
            }
        }
        prop_assert_eq!(m.cycle(), cycles);
    }
}

#[test]
fn model_sanity_bank_and_indirect() {
    // FSR = 0xA1; bsf RP0; movlw 7; movwf 0x21 (= 0xA1); movf INDF,w; ...
    let prog = [
        Movlw { k: 0xA1 },
        Movwf { f: 4 },
        Bsf { f: 3, b: 5 },
        Movlw { k: 7 },
        Movwf { f: 0x21 },
        Clrw,
    ];
    let mut model = Model::new(0, 0, false, 0);
    for &i in &prog[..5] {
        model.exec(i);
    }
    assert_eq!(model.mem[0xA1], 7);
    assert_eq!(model.rd(0), 7);
    assert_eq!(model.status(), TOPD | RP0);
    let mut m = chip(&[
        Movlw { k: 0xA1 },
        Movwf { f: 4 },
        Bsf { f: 3, b: 5 },
        Movlw { k: 7 },
        Movwf { f: 0x21 },
        Movf { f: 0, d: Dest::W },
    ]);
    steps(&mut m, 6);
    assert_eq!(m.peek(0xA1), 7);
    assert_eq!(m.peek(0x21), 0);
    assert_eq!(m.w(), 7);
}

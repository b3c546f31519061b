//! The program generator of the second differential: programs written
//! directly as machine words (`isa::encode`, no assembler), laid out over all
//! four 2K pages by the generator itself.
//!
//! # Contract
//!
//! For every seed, [`generate`] returns an image in which
//!
//! * every executed path stays on generated words: each GOTO and CALL is
//!   preceded by a PCLATH<4:3> that selects the target's page, and every
//!   write to PCL (MOVWF/ADDWF/SUBWF/XORWF/IORWF/ANDWF/INCF/DECF/COMF/SWAPF/
//!   MOVF/CLRF/BSF/BCF on PCL, directly in any bank or through INDF with
//!   FSR = 02h/82h and either IRP) lands on an address the generator worked
//!   out from PCLATH and the PCL value read at that instruction (the low byte
//!   of PC + 1), and then continued generating code at;
//! * the call depth, with the interrupt handler's own levels on top of any
//!   point where an interrupt can be taken, never exceeds 8;
//! * the run ends in the loop `done: goto done` at [`Program::done`] (the
//!   runner stops both simulators before it), after a few hundred to a few
//!   thousand cycles, plus 90 000 for the programs that sleep until the
//!   watchdog wakes them (seeds that are multiples of 200).
//!
//! The generator tracks what it knows of the chip's state at each point it
//! emits (W, FSR, PCLATH, RP1:RP0, IRP, the interrupt enables, OPTION_REG,
//! the call depth) and emits a write to STATUS, FSR, PCLATH, PCL, INTCON or
//! OPTION_REG only when it can work out the result as far as it needs it
//! (e.g. `addwf STATUS,f` only with W's low five bits zero, so the new
//! RP1:RP0:IRP do not depend on the unknown flags). It panics on anything
//! else: a panic is a generator bug, never a program.
//!
//! # Biases
//!
//! PCL and PCLATH (computed jumps into any page and 256-word block, RETLW
//! tables called with PCLATH set for the entry, across 256-word boundaries,
//! masked `addwf PCL,f` jump tables), STATUS as a destination (ALU ops,
//! BSF/BCF on C, DC, Z, PD, TO, RP0, RP1, IRP, MOVWF, CLRF), FSR/INDF into
//! all four banks with IRP, onto SFRs and their mirrors and onto
//! unimplemented addresses, SFR mirrors (STATUS, FSR, PCLATH, INTCON, PCL at
//! f = 02h-0Bh in every bank, TMR0 at 101h, OPTION_REG at 181h, common RAM
//! 70h-7Fh through F0h, 170h, 1F0h), TMR0/OPTION_REG/INTCON writes and reads,
//! a TMR0 interrupt whose handler saves and restores W, STATUS, PCLATH and
//! FSR, sequential execution across page boundaries, SLEEP woken by the
//! A/D converter on its RC clock (ADIF) or by the watchdog, SLEEP with an
//! interrupt already pending, and CLRWDT.
//!
//! # Program mix
//!
//! About 60% of the programs enable the TMR0 interrupt somewhere (the
//! handler at 0004h is in every program); 3% have one SLEEP with an
//! interrupt pending; seeds that are multiples of 200 run with the WDT on
//! and sleep once until it wakes them; 8% of the others use the HS
//! oscillator (a wake-up then waits for the start-up timer in picsim),
//! the rest the RC oscillator.
//!
//! # Data memory
//!
//! | addresses | use |
//! |---|---|
//! | 20h-5Fh, A0h-EFh, 110h-16Fh, 190h-1EFh | random data of the main program |
//! | 60h-6Fh | the interrupt handler's data |
//! | 70h-73h (common) | loop counters |
//! | 74h-7Ah (common) | random data, reachable from every bank |
//! | 7Bh-7Fh (common) | interrupt count and the saved FSR, PCLATH, STATUS, W |

use std::collections::BTreeMap;

use picsim_emulator::isa::{decode, encode, Dest, Insn};

use super::rng::Rng;

/// Program words.
pub const WORDS: usize = 0x2000;
/// Configuration word: RC oscillator, WDT off, PWRT on, BOR on, LVP off.
pub const CONFIG_RC: u16 = 0x3F73;
/// Configuration word: RC oscillator with the WDT on.
pub const CONFIG_RC_WDT: u16 = 0x3F77;
/// Configuration word: HS oscillator, WDT off (a wake-up from SLEEP then
/// waits for the oscillator start-up timer).
pub const CONFIG_HS: u16 = 0x3F72;

/// The interrupt vector.
const ISR: u16 = 0x0004;
/// Free words every jump needs at the end of a block: up to two PCLATH
/// writes and the GOTO.
const JUMP: usize = 3;
/// Words kept free after a cursor that is suspended (a call's return
/// address, the current emission point) so no other region is put there.
const HOLD: usize = 40;
/// Smallest region a jump goes to.
const REGION: usize = 48;

/// Loop counters (common RAM), one per nesting level.
const LOOP_COUNTERS: [u8; 4] = [0x70, 0x71, 0x72, 0x73];
/// Common RAM free for random data.
const COMMON: [u8; 7] = [0x74, 0x75, 0x76, 0x77, 0x78, 0x79, 0x7A];
/// Interrupt count.
const ISR_COUNT: u8 = 0x7B;
/// Saved FSR, PCLATH, STATUS (swapped) and W in common RAM.
const FSR_T: u8 = 0x7C;
const PCLATH_T: u8 = 0x7D;
const STATUS_T: u8 = 0x7E;
const W_T: u8 = 0x7F;

const INDF: u8 = 0x00;
const TMR0: u8 = 0x01; // OPTION_REG in banks 1 and 3
const PCL: u8 = 0x02;
const STATUS: u8 = 0x03;
const FSR: u8 = 0x04;
const PCLATH: u8 = 0x0A;
const INTCON: u8 = 0x0B;
const PIR1: u8 = 0x0C; // PIE1 in bank 1
const ADCON0: u8 = 0x1F; // ADCON1 in bank 1
const ADRES: u8 = 0x1E; // ADRESH in bank 0, ADRESL in bank 1

/// Unimplemented data addresses of the PIC16F877A (DS39582 Figure 2-3;
/// they read 0 and ignore writes).
pub const UNIMPLEMENTED: [u16; 17] = [
    0x08F, 0x090, 0x095, 0x096, 0x097, 0x09A, 0x09B, 0x105, 0x107, 0x108, 0x109, 0x185, 0x187,
    0x188, 0x189, 0x18E, 0x18F,
];

/// A generated program.
#[derive(Clone, Debug)]
pub struct Program {
    /// The seed it came from.
    pub seed: u64,
    /// Program memory (`None` = not in the image).
    pub words: Vec<Option<u16>>,
    /// What the generator was doing at an address (for listings).
    pub notes: BTreeMap<u16, String>,
    /// The configuration word.
    pub config: u16,
    /// Address of `done: goto done`.
    pub done: u16,
    /// How many times each kind of block was generated.
    pub blocks: BTreeMap<&'static str, u32>,
    /// Whether the program enables the TMR0 interrupt anywhere.
    pub interrupts: bool,
}

impl Program {
    /// A listing: address, word, disassembly and the generator's notes.
    pub fn listing(&self) -> String {
        let mut s = format!(
            "; seed {} config {:04X} done {:04X}\n",
            self.seed, self.config, self.done
        );
        for (a, w) in self.words.iter().enumerate() {
            if let Some(w) = w {
                if let Some(n) = self.notes.get(&(a as u16)) {
                    s.push_str(&format!("                         ; {n}\n"));
                }
                s.push_str(&format!("{a:04X}  {w:04X}  {}\n", decode(*w)));
            }
        }
        s
    }
}

/// What is known about a register the generator may write.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Reg {
    Indf,
    Tmr0,
    Pcl,
    Status,
    Fsr,
    Pclath,
    Intcon,
    Option,
    Pie1,
    /// General purpose RAM (banked or common).
    Gpr,
    /// Unimplemented: reads 0, writes ignored.
    Unimpl,
    /// Any other SFR.
    Other,
}

/// The register at a 9-bit data address (the datasheet's map, written out
/// here independently of the emulator's SFR table).
fn reg_of(a: u16) -> Reg {
    let bank = (a >> 7) & 3;
    match a & 0x7F {
        0x00 => Reg::Indf,
        0x01 if bank & 1 == 0 => Reg::Tmr0,
        0x01 => Reg::Option,
        0x02 => Reg::Pcl,
        0x03 => Reg::Status,
        0x04 => Reg::Fsr,
        0x0A => Reg::Pclath,
        0x0B => Reg::Intcon,
        0x0C if bank == 1 => Reg::Pie1,
        0x70..=0x7F => Reg::Gpr,
        0x20..=0x6F if bank < 2 => Reg::Gpr,
        0x10..=0x6F if bank >= 2 => Reg::Gpr,
        _ if UNIMPLEMENTED.contains(&(a & 0x1FF)) => Reg::Unimpl,
        _ => Reg::Other,
    }
}

/// Whether a read of `a` has no side effect and the same value in both
/// simulators' models (no port pins, no unimplemented-bit registers).
fn safe_read(a: u16) -> bool {
    !matches!(reg_of(a), Reg::Other | Reg::Pie1)
}

/// Main-program data the random code may write at 9-bit address `a`.
fn main_data(a: u16) -> bool {
    match a & 0x7F {
        0x70..=0x7F => COMMON.contains(&((a & 0x7F) as u8)),
        0x60..=0x6F if a >> 7 == 0 => false,
        _ => reg_of(a) == Reg::Gpr,
    }
}

/// The generator's knowledge of the chip at the emission point.
#[derive(Clone, Debug)]
struct Known {
    w: Option<u8>,
    fsr: Option<u8>,
    /// PCLATH<4:0>.
    pclath: Option<u8>,
    /// RP1:RP0.
    bank: u8,
    irp: bool,
    /// GIE: `None` after a clear that an interrupt acknowledged in the same
    /// cycle can undo (its RETFIE sets GIE again).
    gie: Option<bool>,
    peie: bool,
    t0ie: bool,
    adie: bool,
    option: u8,
    /// Stack levels in use.
    depth: u8,
}

/// The kinds of block, for the weights and the `blocks` count.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Block {
    Alu,
    StatusDest,
    Bank,
    Indirect,
    PclJump,
    JumpTable,
    RetlwTable,
    PageJump,
    Call,
    Loop,
    If,
    Timer0,
    Poll,
    IntToggle,
    SleepAdc,
    Clrwdt,
}

impl Block {
    fn name(self) -> &'static str {
        match self {
            Block::Alu => "alu",
            Block::StatusDest => "status-dest",
            Block::Bank => "bank+mirrors",
            Block::Indirect => "fsr/indf",
            Block::PclJump => "pcl-jump",
            Block::JumpTable => "jump-table",
            Block::RetlwTable => "retlw-table",
            Block::PageJump => "page-jump",
            Block::Call => "call",
            Block::Loop => "loop",
            Block::If => "if",
            Block::Timer0 => "tmr0/option",
            Block::Poll => "t0if-poll",
            Block::IntToggle => "intcon",
            Block::SleepAdc => "sleep-adc",
            Block::Clrwdt => "clrwdt",
        }
    }
}

/// A retlw table already placed: first word (the `addwf PCL,f`), entries.
#[derive(Clone, Debug)]
struct Table {
    at: u16,
    values: Vec<u8>,
}

struct Gen {
    rng: Rng,
    mem: Vec<Option<u16>>,
    notes: BTreeMap<u16, String>,
    cur: u16,
    /// Suspended emission points (return addresses of calls being generated).
    suspended: Vec<u16>,
    k: Known,
    /// Deepest stack level the main program may use.
    max_depth: u8,
    ints: bool,
    wdt: bool,
    /// Estimated cycles of the main program so far, and the target.
    spent: u64,
    budget: u64,
    /// Loop multiplier of the code being emitted.
    mult: u64,
    loop_level: usize,
    /// Inside a loop body or an interrupt handler: only blocks that keep the
    /// state the loop head relies on.
    restricted: bool,
    in_isr: bool,
    tables: Vec<Table>,
    blocks: BTreeMap<&'static str, u32>,
}

fn page(a: u16) -> u8 {
    ((a >> 11) & 3) as u8
}

/// The result of `insn` on a file value `f` and W, when both it needs are
/// known (RLF/RRF need C: unknown).
fn alu(insn: Insn, f: Option<u8>, w: Option<u8>) -> Option<u8> {
    let both = |g: fn(u8, u8) -> u8| Some(g(f?, w?));
    match insn {
        Insn::Addwf { .. } => both(|f, w| f.wrapping_add(w)),
        Insn::Subwf { .. } => both(|f, w| f.wrapping_sub(w)),
        Insn::Andwf { .. } => both(|f, w| f & w),
        Insn::Iorwf { .. } => both(|f, w| f | w),
        Insn::Xorwf { .. } => both(|f, w| f ^ w),
        Insn::Comf { .. } => f.map(|f| !f),
        Insn::Decf { .. } | Insn::Decfsz { .. } => f.map(|f| f.wrapping_sub(1)),
        Insn::Incf { .. } | Insn::Incfsz { .. } => f.map(|f| f.wrapping_add(1)),
        Insn::Movf { .. } => f,
        Insn::Swapf { .. } => f.map(|f| f.rotate_left(4)),
        Insn::Clrf { .. } => Some(0),
        Insn::Movwf { .. } => w,
        Insn::Bcf { b, .. } => f.map(|f| f & !(1 << b)),
        Insn::Bsf { b, .. } => f.map(|f| f | (1 << b)),
        _ => None,
    }
}

/// The file register `insn` writes, if it writes one.
fn writes_file(insn: Insn) -> Option<u8> {
    insn.file().filter(|_| insn.writes_file())
}

/// Whether `insn` writes W: a byte-oriented op with d = 0, or a literal
/// op, CLRW or RETLW.
fn writes_w(insn: Insn) -> bool {
    insn.dest() == Some(Dest::W)
        || matches!(
            insn,
            Insn::Clrw
                | Insn::Movlw { .. }
                | Insn::Addlw { .. }
                | Insn::Sublw { .. }
                | Insn::Andlw { .. }
                | Insn::Iorlw { .. }
                | Insn::Xorlw { .. }
                | Insn::Retlw { .. }
        )
}

impl Gen {
    // ------------------------------------------------------------------
    // Memory
    // ------------------------------------------------------------------

    fn free(&self, a: usize) -> bool {
        a < WORDS && self.mem[a].is_none()
    }

    /// Free and outside the windows kept for suspended cursors (so a return
    /// address is never written by the code of the call it returns from).
    fn usable(&self, a: usize) -> bool {
        self.free(a)
            && !self
                .suspended
                .iter()
                .any(|&c| (c as usize..c as usize + HOLD).contains(&a))
    }

    /// Whether `[a, a + n)` is free and clear of every cursor's window.
    fn region_ok(&self, a: usize, n: usize) -> bool {
        if a + n > WORDS || !(a..a + n).all(|x| self.free(x)) {
            return false;
        }
        let clash = |c: u16, hold: usize| {
            let c = c as usize;
            a < c + hold && c < a + n
        };
        // The current cursor's window reaches a few words further: a call
        // emitted right after this allocation suspends at up to 3 words on.
        !clash(self.cur, HOLD + 8) && !self.suspended.iter().any(|&c| clash(c, HOLD))
    }

    /// A free region of `n` words in a random page, sometimes ending just
    /// across a page boundary (so straight-line code crosses it).
    fn alloc(&mut self, n: usize) -> u16 {
        for attempt in 0..2000 {
            let a = if attempt < 1000 && self.rng.chance(8) {
                0x800 * self.rng.range(1, 3) as usize - self.rng.range(1, 6) as usize
            } else {
                (self.rng.below(4) * 0x800 + self.rng.below(0x800)) as usize
            };
            if a >= 0x40 && self.region_ok(a, n) {
                return a as u16;
            }
        }
        panic!("program memory full (seed generator bug)");
    }

    fn note(&mut self, s: impl Into<String>) {
        let s = s.into();
        self.notes
            .entry(self.cur)
            .and_modify(|n| {
                n.push_str("; ");
                n.push_str(&s);
            })
            .or_insert(s);
    }

    /// Write `insn` at the cursor without touching the known state.
    fn put(&mut self, insn: Insn) -> u16 {
        let a = self.cur as usize;
        assert!(
            self.usable(a),
            "generator bug: {a:04X} written twice ({insn})"
        );
        self.mem[a] = Some(encode(insn));
        self.cur += 1;
        self.spent += insn.base_cycles() as u64 * self.mult;
        a as u16
    }

    /// Emit `insn` and update the known state; it must not write PCL.
    fn emit(&mut self, insn: Insn) -> u16 {
        self.apply(insn);
        self.put(insn)
    }

    /// Make sure `n` words (plus a closing jump) fit at the cursor, in one
    /// page when `local` (the block has GOTOs of its own); else jump to a
    /// new region first.
    fn ensure(&mut self, n: usize, local: bool) {
        let c = self.cur as usize;
        let need = n + JUMP;
        let fits = c + need <= WORDS
            && (c..c + need).all(|x| self.usable(x))
            && (!local || page(c as u16) == page((c + need - 1) as u16));
        if !fits {
            let n = need.max(REGION);
            let r = loop {
                let r = self.alloc(n);
                if !local || page(r) == page(r + need as u16 - 1) {
                    break r;
                }
            };
            self.goto(r);
            self.cur = r;
        }
    }

    // ------------------------------------------------------------------
    // The known state
    // ------------------------------------------------------------------

    /// The 9-bit data address `f` names now (through FSR for INDF).
    fn target(&self, f: u8) -> u16 {
        if f == INDF {
            let fsr = self.k.fsr.expect("generator bug: INDF with FSR unknown");
            ((self.k.irp as u16) << 8) | fsr as u16
        } else {
            ((self.k.bank as u16) << 7) | f as u16
        }
    }

    fn known_value(&self, a: u16) -> Option<u8> {
        match reg_of(a) {
            Reg::Fsr => self.k.fsr,
            Reg::Pclath => self.k.pclath,
            Reg::Option => Some(self.k.option),
            Reg::Unimpl => Some(0),
            _ => None,
        }
    }

    /// Update the known state for `insn` (every instruction but control
    /// transfers and PCL writes, which their blocks handle).
    fn apply(&mut self, insn: Insn) {
        if writes_w(insn) {
            self.k.w = match insn {
                Insn::Movlw { k } | Insn::Retlw { k } => Some(k),
                Insn::Clrw => Some(0),
                Insn::Addlw { k } => self.k.w.map(|w| w.wrapping_add(k)),
                Insn::Sublw { k } => self.k.w.map(|w| k.wrapping_sub(w)),
                Insn::Andlw { k } => self.k.w.map(|w| w & k),
                Insn::Iorlw { k } => self.k.w.map(|w| w | k),
                Insn::Xorlw { k } => self.k.w.map(|w| w ^ k),
                _ => {
                    let f = insn.file().expect("byte op");
                    let a = self.target(f);
                    alu(insn, self.known_value(a), self.k.w)
                }
            };
            return;
        }
        let Some(f) = writes_file(insn) else {
            return;
        };
        let a = self.target(f);
        let value = alu(insn, self.known_value(a), self.k.w);
        match reg_of(a) {
            Reg::Gpr | Reg::Indf | Reg::Tmr0 | Reg::Unimpl => {}
            Reg::Pcl => panic!("generator bug: PCL written outside a jump block ({insn})"),
            Reg::Fsr => self.k.fsr = value,
            Reg::Pclath => self.k.pclath = value.map(|v| v & 0x1F),
            Reg::Status => self.status_write(insn),
            Reg::Intcon => self.intcon_write(insn),
            Reg::Option => {
                let v = value.expect("generator bug: OPTION_REG result unknown");
                // RBPU stays set (gpsim sets RBIF when the pull-ups come on,
                // shared/oracle/README.md item 9) and T0CS is never set again
                // once cleared (TMR0 on the instruction clock).
                assert!(
                    v & 0x80 != 0 && v & 0x20 <= self.k.option & 0x20,
                    "generator bug: OPTION_REG {v:02X} after {:02X}",
                    self.k.option
                );
                self.k.option = v;
            }
            Reg::Pie1 => match insn {
                Insn::Bsf { b: 6, .. } => self.k.adie = true,
                Insn::Bcf { b: 6, .. } => self.k.adie = false,
                Insn::Bsf { .. } | Insn::Bcf { .. } => {}
                _ => panic!("generator bug: PIE1 written by {insn}"),
            },
            Reg::Other => {}
        }
    }

    /// IRP:RP1:RP0 after a write of STATUS (DS39582 §2.2.2.1: with STATUS
    /// the destination of an instruction that affects Z, DC or C, only
    /// IRP, RP1, RP0 are written; TO and PD are never written).
    fn status_write(&mut self, insn: Insn) {
        let hi = ((self.k.irp as u8) << 2) | self.k.bank;
        let w_hi = self.k.w.map(|w| w >> 5);
        let new = match insn {
            Insn::Movwf { .. } => w_hi.expect("movwf STATUS with W unknown"),
            Insn::Clrf { .. } => 0,
            Insn::Bsf { b, .. } if b >= 5 => hi | (1 << (b - 5)),
            Insn::Bcf { b, .. } if b >= 5 => hi & !(1 << (b - 5)),
            Insn::Bsf { .. } | Insn::Bcf { .. } | Insn::Movf { .. } => hi,
            Insn::Comf { .. } => !hi & 7,
            Insn::Xorwf { .. } => hi ^ w_hi.expect("xorwf STATUS, W unknown"),
            Insn::Andwf { .. } => hi & w_hi.expect("andwf STATUS, W unknown"),
            Insn::Iorwf { .. } => hi | w_hi.expect("iorwf STATUS, W unknown"),
            Insn::Addwf { .. } | Insn::Subwf { .. } => {
                let w = self.k.w.expect("addwf/subwf STATUS, W unknown");
                assert_eq!(w & 0x1F, 0, "generator bug: {insn} STATUS with W = {w:02X}");
                if matches!(insn, Insn::Addwf { .. }) {
                    (hi + (w >> 5)) & 7
                } else {
                    hi.wrapping_sub(w >> 5) & 7
                }
            }
            _ => panic!("generator bug: {insn} on STATUS (bank bits unknown)"),
        };
        self.k.bank = new & 3;
        self.k.irp = new & 4 != 0;
    }

    /// Whether an interrupt can be acknowledged now (any enable on, GIE not
    /// surely clear).
    fn irq_possible(&self) -> bool {
        self.ints && self.k.gie != Some(false) && (self.k.t0ie || (self.k.peie && self.k.adie))
    }

    fn intcon_write(&mut self, insn: Insn) {
        let gie_cleared = |g: &Gen| {
            if g.irq_possible() {
                None
            } else {
                Some(false)
            }
        };
        match insn {
            Insn::Movwf { .. } => {
                let w = self
                    .k
                    .w
                    .expect("generator bug: movwf INTCON with W unknown");
                assert_eq!(w & 0x18, 0, "generator bug: INTE/RBIE set");
                let gie = if w & 0x80 != 0 {
                    Some(true)
                } else {
                    gie_cleared(self)
                };
                self.k.gie = gie;
                self.k.peie = w & 0x40 != 0;
                self.k.t0ie = w & 0x20 != 0;
            }
            Insn::Clrf { .. } => {
                self.k.gie = gie_cleared(self);
                self.k.peie = false;
                self.k.t0ie = false;
            }
            Insn::Bsf { b, .. } => match b {
                7 => self.k.gie = Some(true),
                6 => self.k.peie = true,
                5 => self.k.t0ie = true,
                3 | 4 => panic!("generator bug: INTE/RBIE set"),
                _ => {}
            },
            Insn::Bcf { b, .. } => match b {
                7 => self.k.gie = gie_cleared(self),
                6 => self.k.peie = false,
                5 => self.k.t0ie = false,
                _ => {}
            },
            _ => panic!("generator bug: {insn} on INTCON"),
        }
    }

    // ------------------------------------------------------------------
    // Banks, PCLATH and jumps
    // ------------------------------------------------------------------

    /// Select bank `b` with BSF/BCF on RP0/RP1 (or a MOVWF/XORWF STATUS
    /// when W may be clobbered).
    fn bank(&mut self, b: u8) {
        if self.k.bank == b {
            return;
        }
        let st = STATUS;
        match self.rng.below(6) {
            0 => {
                let k = (b << 5) | ((self.k.irp as u8) << 7) | self.rng.below(8) as u8;
                self.emit(Insn::Movlw { k });
                self.emit(Insn::Movwf { f: st });
            }
            1 => {
                let k = (b ^ self.k.bank) << 5;
                self.emit(Insn::Movlw { k });
                self.emit(Insn::Xorwf { f: st, d: Dest::F });
            }
            _ => {
                for bit in [5u8, 6] {
                    let want = b >> (bit - 5) & 1 != 0;
                    let have = self.k.bank >> (bit - 5) & 1 != 0;
                    if want != have {
                        let insn = if want {
                            Insn::Bsf { f: st, b: bit }
                        } else {
                            Insn::Bcf { f: st, b: bit }
                        };
                        self.emit(insn);
                    }
                }
            }
        }
        assert_eq!(self.k.bank, b);
    }

    fn set_irp(&mut self, irp: bool) {
        if self.k.irp != irp {
            let insn = if irp {
                Insn::Bsf { f: STATUS, b: 7 }
            } else {
                Insn::Bcf { f: STATUS, b: 7 }
            };
            self.emit(insn);
        }
    }

    fn set_fsr(&mut self, v: u8) {
        if self.k.fsr != Some(v) {
            self.emit(Insn::Movlw { k: v });
            self.emit(Insn::Movwf { f: FSR });
        }
    }

    /// Make PCLATH<4:3> select `pg` (at most two words).
    fn page_bits(&mut self, pg: u8) {
        match self.k.pclath {
            Some(p) if (p >> 3) & 3 == pg => {}
            Some(p) if self.rng.chance(70) => {
                for bit in [3u8, 4] {
                    let want = pg >> (bit - 3) & 1 != 0;
                    if (p >> bit & 1 != 0) != want {
                        let insn = if want {
                            Insn::Bsf { f: PCLATH, b: bit }
                        } else {
                            Insn::Bcf { f: PCLATH, b: bit }
                        };
                        self.emit(insn);
                    }
                }
            }
            _ => {
                let k = (pg << 3) | self.rng.below(8) as u8;
                self.emit(Insn::Movlw { k });
                self.emit(Insn::Movwf { f: PCLATH });
            }
        }
        assert_eq!(self.k.pclath.map(|p| (p >> 3) & 3), Some(pg));
    }

    /// A GOTO to `target` with PCLATH<4:3> set for it (at most 3 words).
    fn goto(&mut self, target: u16) {
        self.page_bits(page(target));
        self.put(Insn::Goto { k: target & 0x7FF });
    }

    /// A GOTO whose target is patched later (the target must lie in the
    /// current page and PCLATH<4:3> must already select it).
    fn goto_later(&mut self) -> u16 {
        assert_eq!(
            self.k.pclath.map(|p| (p >> 3) & 3),
            Some(page(self.cur)),
            "generator bug: local GOTO at {:04X} with PCLATH {:02X?}",
            self.cur,
            self.k.pclath
        );
        self.put(Insn::Goto { k: 0 })
    }

    fn patch(&mut self, at: u16, target: u16) {
        assert_eq!(
            page(at),
            page(target),
            "generator bug: local goto across pages"
        );
        self.mem[at as usize] = Some(encode(Insn::Goto { k: target & 0x7FF }));
    }

    // ------------------------------------------------------------------
    // Operands
    // ------------------------------------------------------------------

    /// A main-data register of the current bank or common RAM (7-bit f).
    fn data_f(&mut self) -> u8 {
        if self.in_isr {
            return if self.rng.chance(70) && self.k.bank == 0 {
                0x60 + self.rng.below(16) as u8
            } else {
                ISR_COUNT
            };
        }
        if self.rng.chance(25) {
            return self.rng.pick(&COMMON);
        }
        loop {
            let f = self.rng.range(0x10, 0x6F) as u8;
            if main_data(((self.k.bank as u16) << 7) | f as u16) {
                return f;
            }
        }
    }

    /// A register to read (7-bit f): data, common RAM (any of 70h-7Fh), the
    /// SFRs mirrored in this bank, or INDF when FSR points somewhere safe.
    fn src_f(&mut self) -> u8 {
        if self.in_isr {
            // Not INTCON: gpsim keeps GIE set in the handler (DIVERGENCES.md
            // #2), which is not what this differential is after.
            return match self.rng.below(3) {
                0 => self.rng.pick(&[TMR0, PCL, STATUS, FSR, PCLATH]),
                1 => self.rng.range(0x70, 0x7F) as u8,
                _ => self.data_f(),
            };
        }
        match self.rng.weighted(&[45, 15, 30, 10]) {
            0 => self.data_f(),
            1 => self.rng.range(0x70, 0x7F) as u8,
            2 => self
                .rng
                .pick(&[TMR0, PCL, STATUS, FSR, PCLATH, INTCON, STATUS, PCLATH]),
            _ => match self.k.fsr {
                Some(_) if safe_read(self.target(INDF)) => INDF,
                _ => self.data_f(),
            },
        }
    }

    /// A random one-word instruction that writes only main data or W.
    fn pure(&mut self) -> Insn {
        let d = if self.rng.chance(50) {
            Dest::W
        } else {
            Dest::F
        };
        let byte_ops: [fn(u8, Dest) -> Insn; 12] = [
            |f, d| Insn::Addwf { f, d },
            |f, d| Insn::Andwf { f, d },
            |f, d| Insn::Comf { f, d },
            |f, d| Insn::Decf { f, d },
            |f, d| Insn::Incf { f, d },
            |f, d| Insn::Iorwf { f, d },
            |f, d| Insn::Movf { f, d },
            |f, d| Insn::Rlf { f, d },
            |f, d| Insn::Rrf { f, d },
            |f, d| Insn::Subwf { f, d },
            |f, d| Insn::Swapf { f, d },
            |f, d| Insn::Xorwf { f, d },
        ];
        match self.rng.weighted(&[50, 8, 6, 16, 10, 3]) {
            0 => {
                let op = self.rng.pick(&byte_ops);
                let f = if d == Dest::W {
                    self.src_f()
                } else {
                    self.data_f()
                };
                op(f, d)
            }
            1 => Insn::Movwf { f: self.data_f() },
            2 => {
                if self.rng.chance(50) {
                    Insn::Clrf { f: self.data_f() }
                } else {
                    Insn::Clrw
                }
            }
            3 => {
                let k = self.rng.byte();
                self.rng.pick(&[
                    Insn::Movlw { k },
                    Insn::Addlw { k },
                    Insn::Andlw { k },
                    Insn::Iorlw { k },
                    Insn::Sublw { k },
                    Insn::Xorlw { k },
                ])
            }
            4 => {
                let (f, b) = (self.data_f(), self.rng.below(8) as u8);
                if self.rng.chance(50) {
                    Insn::Bsf { f, b }
                } else {
                    Insn::Bcf { f, b }
                }
            }
            _ => Insn::Nop,
        }
    }

    /// A skip instruction testing a readable register, or counting main data.
    fn skip(&mut self) -> Insn {
        let b = self.rng.below(8) as u8;
        match self.rng.below(4) {
            0 => Insn::Btfsc { f: self.src_f(), b },
            1 => Insn::Btfss { f: self.src_f(), b },
            2 => Insn::Decfsz {
                f: self.data_f(),
                d: Dest::F,
            },
            _ => Insn::Incfsz {
                f: self.src_f(),
                d: Dest::W,
            },
        }
    }

    /// `n` random pure instructions, with skips over one of them.
    fn pure_run(&mut self, n: usize) {
        for _ in 0..n {
            if self.rng.chance(15) {
                let s = self.skip();
                self.emit_op(s);
            } else {
                let p = self.pure();
                self.emit(p);
            }
        }
    }

    /// Emit `insn`; when it is a skip, a pure instruction follows it (the one
    /// it may skip) and W is unknown afterwards (two words then).
    fn emit_op(&mut self, insn: Insn) {
        self.emit(insn);
        if matches!(
            insn,
            Insn::Btfsc { .. } | Insn::Btfss { .. } | Insn::Decfsz { .. } | Insn::Incfsz { .. }
        ) {
            let p = self.pure();
            self.emit(p);
            self.k.w = None;
        }
    }

    // ------------------------------------------------------------------
    // Blocks
    // ------------------------------------------------------------------

    fn block(&mut self) {
        let depth_left = self.max_depth.saturating_sub(self.k.depth);
        let r = self.restricted;
        let ints = self.ints && !self.in_isr;
        let weights = [
            (Block::Alu, 16),
            (Block::StatusDest, 12),
            (Block::Bank, 12),
            (Block::Indirect, 12),
            (Block::PclJump, 12),
            (Block::JumpTable, 6),
            (Block::RetlwTable, if depth_left >= 1 { 8 } else { 0 }),
            (Block::PageJump, 6),
            (Block::Call, if depth_left >= 1 { 7 } else { 0 }),
            (Block::Loop, if self.loop_level < 2 { 5 } else { 0 }),
            (Block::If, 4),
            (Block::Timer0, 8),
            (Block::Poll, if r { 0 } else { 3 }),
            (
                Block::IntToggle,
                match (r || !ints, self.k.gie == Some(true) && self.k.t0ie) {
                    (true, _) => 0,
                    (false, false) => 12,
                    (false, true) => 3,
                },
            ),
            (Block::SleepAdc, if r || self.in_isr { 0 } else { 1 }),
            (Block::Clrwdt, 2),
        ];
        let i = self
            .rng
            .weighted(&weights.iter().map(|w| w.1).collect::<Vec<_>>());
        let b = weights[i].0;
        *self.blocks.entry(b.name()).or_insert(0) += 1;
        match b {
            Block::Alu => self.alu_block(),
            Block::StatusDest => self.status_block(),
            Block::Bank => self.bank_block(),
            Block::Indirect => self.indirect_block(),
            Block::PclJump => self.pcl_jump(),
            Block::JumpTable => self.jump_table(),
            Block::RetlwTable => self.retlw_table(),
            Block::PageJump => self.page_jump(),
            Block::Call => {
                // Sometimes a chain of calls down to the deepest level.
                let chain = if self.rng.chance(30) {
                    self.max_depth
                } else {
                    0
                };
                self.call_block(chain)
            }
            Block::Loop => self.loop_block(),
            Block::If => self.if_block(),
            Block::Timer0 => self.timer0_block(),
            Block::Poll => self.poll_block(),
            Block::IntToggle => self.int_block(),
            Block::SleepAdc => self.sleep_adc(),
            Block::Clrwdt => {
                self.ensure(1, false);
                self.emit(Insn::Clrwdt);
            }
        }
        // Every block leaves room for the jump the next one may need.
        let c = self.cur as usize;
        assert!(
            (c..c + JUMP).all(|a| self.usable(a)),
            "generator bug: block {} ended at {c:04X} without room for a jump",
            b.name()
        );
    }

    fn alu_block(&mut self) {
        let n = self.rng.range(2, 6) as usize;
        self.ensure(2 * n, false);
        self.note("alu");
        self.pure_run(n);
    }

    /// One instruction with STATUS as its destination (directly or through
    /// INDF with FSR = 03h/83h and either IRP), then reads in the new bank.
    fn status_block(&mut self) {
        self.ensure(12, false);
        let via_indf = self.rng.chance(25);
        let f = if via_indf {
            let irp = self.rng.chance(50);
            self.set_irp(irp);
            let v = self.rng.pick(&[0x03, 0x83]);
            self.set_fsr(v);
            INDF
        } else {
            STATUS
        };
        let b = self.rng.below(8) as u8;
        let insn = match self.rng.weighted(&[30, 12, 12, 8, 6, 6, 3, 15]) {
            0 => {
                if self.rng.chance(50) {
                    Insn::Bsf { f, b }
                } else {
                    Insn::Bcf { f, b }
                }
            }
            1 => {
                let k = self.rng.byte();
                self.emit(Insn::Movlw { k });
                Insn::Movwf { f }
            }
            2 => {
                let k = self.rng.byte();
                self.emit(Insn::Movlw { k });
                let op: [fn(u8) -> Insn; 3] = [
                    |f| Insn::Xorwf { f, d: Dest::F },
                    |f| Insn::Andwf { f, d: Dest::F },
                    |f| Insn::Iorwf { f, d: Dest::F },
                ];
                self.rng.pick(&op)(f)
            }
            3 => {
                let k = (self.rng.below(8) as u8) << 5;
                self.emit(Insn::Movlw { k });
                if self.rng.chance(50) {
                    Insn::Addwf { f, d: Dest::F }
                } else {
                    Insn::Subwf { f, d: Dest::F }
                }
            }
            4 => Insn::Comf { f, d: Dest::F },
            5 => Insn::Movf { f, d: Dest::F },
            6 => Insn::Clrf { f },
            _ => {
                let op: [fn(u8) -> Insn; 8] = [
                    |f| Insn::Swapf { f, d: Dest::W },
                    |f| Insn::Rlf { f, d: Dest::W },
                    |f| Insn::Rrf { f, d: Dest::W },
                    |f| Insn::Incf { f, d: Dest::W },
                    |f| Insn::Decf { f, d: Dest::W },
                    |f| Insn::Addwf { f, d: Dest::W },
                    |f| Insn::Subwf { f, d: Dest::W },
                    |f| Insn::Comf { f, d: Dest::W },
                ];
                self.rng.pick(&op)(f)
            }
        };
        self.note(format!("status-dest {insn}"));
        self.emit(insn);
        let sets_flags = match insn {
            Insn::Clrf { .. } => true,
            Insn::Movwf { .. } | Insn::Bsf { .. } | Insn::Bcf { .. } => false,
            _ => writes_file(insn).is_some(),
        };
        if sets_flags && self.rng.chance(85) {
            // C and DC from an ADDLW/SUBLW, the same in both simulators:
            // gpsim wrote them from the result (DIVERGENCES.md #4), and
            // the comparison leaves them out until they agree again.
            let k = self.rng.byte();
            let insn = if self.rng.chance(50) {
                Insn::Addlw { k }
            } else {
                Insn::Sublw { k }
            };
            self.emit(insn);
        }
        let n = self.rng.range(1, 3) as usize;
        self.ensure(2 * n + 2, false);
        if self.rng.chance(40) {
            self.emit(Insn::Movf {
                f: STATUS,
                d: Dest::W,
            });
            let f = self.data_f();
            self.emit(Insn::Movwf { f });
        }
        self.pure_run(n);
    }

    /// Switch to a random bank and work on its registers and the mirrored
    /// SFRs there.
    fn bank_block(&mut self) {
        self.ensure(16, false);
        let b = self.rng.below(4) as u8;
        self.note(format!("bank {b}"));
        self.bank(b);
        for _ in 0..self.rng.range(2, 5) {
            let insn = match self.rng.below(6) {
                0 | 1 => {
                    let f = self
                        .rng
                        .pick(&[STATUS, FSR, PCLATH, INTCON, PCL, TMR0, 0x70, 0x7F]);
                    Insn::Movf { f, d: Dest::W }
                }
                2 => {
                    // FSR and PCLATH are plain registers: any ALU op.
                    let f = self.rng.pick(&[FSR, PCLATH]);
                    let d = Dest::F;
                    let b = self.rng.below(8) as u8;
                    self.rng.pick(&[
                        Insn::Incf { f, d },
                        Insn::Decf { f, d },
                        Insn::Comf { f, d },
                        Insn::Swapf { f, d },
                        Insn::Rlf { f, d },
                        Insn::Xorwf { f, d },
                        Insn::Movwf { f },
                        Insn::Bsf { f, b },
                    ])
                }
                3 => {
                    let f = self.src_f();
                    Insn::Btfsc {
                        f,
                        b: self.rng.below(8) as u8,
                    }
                }
                _ => self.pure(),
            };
            self.emit_op(insn);
        }
        let f = self.data_f();
        self.emit(Insn::Movwf { f });
    }

    /// FSR and IRP onto a random target, then INDF operations.
    fn indirect_block(&mut self) {
        self.ensure(20, false);
        let a: u16 = match self.rng.weighted(&[45, 12, 30, 8]) {
            0 => loop {
                let a = self.rng.below(0x200) as u16;
                if main_data(a) {
                    break a;
                }
            },
            1 => {
                let f = self.rng.pick(&COMMON) as u16;
                (self.rng.below(4) as u16) << 7 | f
            }
            2 => {
                let f = self
                    .rng
                    .pick(&[STATUS, FSR, PCLATH, INTCON, INDF, TMR0, PCL])
                    as u16;
                let bank = self.rng.below(4) as u16;
                let bank = if f == TMR0 as u16 { bank & 2 } else { bank };
                if f == TMR0 as u16 && self.rng.chance(40) {
                    // OPTION_REG at 81h/181h, read only here.
                    (bank | 1) << 7 | 1
                } else {
                    bank << 7 | f
                }
            }
            _ => self.rng.pick(&UNIMPLEMENTED),
        };
        self.note(format!("indirect {a:03X}"));
        self.set_irp(a & 0x100 != 0);
        self.set_fsr(a as u8);
        for _ in 0..self.rng.range(1, 4) {
            let t = self.target(INDF);
            let insn = self.indf_op(t);
            self.emit_op(insn);
            if self.rng.chance(30) {
                let d = Dest::F;
                let step = if self.rng.chance(60) {
                    Insn::Incf { f: FSR, d }
                } else {
                    Insn::Decf { f: FSR, d }
                };
                self.emit(step);
            }
        }
    }

    /// An instruction on INDF whose target is `t` (reads of anything safe,
    /// writes where the generator knows the effect).
    fn indf_op(&mut self, t: u16) -> Insn {
        let f = INDF;
        let reg = reg_of(t);
        if !safe_read(t) {
            return self.pure();
        }
        let read = |g: &mut Gen| {
            let d = Dest::W;
            let b = g.rng.below(8) as u8;
            g.rng.pick(&[
                Insn::Movf { f, d },
                Insn::Addwf { f, d },
                Insn::Swapf { f, d },
                Insn::Xorwf { f, d },
                Insn::Rrf { f, d },
                Insn::Btfsc { f, b },
                Insn::Btfss { f, b },
                Insn::Incfsz { f, d },
            ])
        };
        let any_write = |g: &mut Gen| {
            let d = Dest::F;
            let b = g.rng.below(8) as u8;
            g.rng.pick(&[
                Insn::Movwf { f },
                Insn::Clrf { f },
                Insn::Incf { f, d },
                Insn::Decf { f, d },
                Insn::Comf { f, d },
                Insn::Rlf { f, d },
                Insn::Addwf { f, d },
                Insn::Swapf { f, d },
                Insn::Bsf { f, b },
                Insn::Bcf { f, b },
                Insn::Decfsz { f, d },
            ])
        };
        let writable = match reg {
            Reg::Gpr => main_data(t),
            Reg::Indf | Reg::Tmr0 | Reg::Pclath | Reg::Unimpl => true,
            _ => false,
        };
        if self.rng.chance(50) || !(writable || matches!(reg, Reg::Status | Reg::Fsr)) {
            return read(self);
        }
        match reg {
            Reg::Status => {
                let b = self.rng.below(8) as u8;
                if self.rng.chance(50) {
                    Insn::Bsf { f, b }
                } else {
                    Insn::Bcf { f, b }
                }
            }
            Reg::Fsr => {
                // INDF -> FSR itself: the new FSR must be known and safe.
                let v = self.rng.pick(&[0x20u8, 0x74, 0x03, 0xA5, 0x0A]);
                self.emit(Insn::Movlw { k: v });
                Insn::Movwf { f }
            }
            _ => any_write(self),
        }
    }

    /// A computed jump: PCLATH set, then an instruction writing PCL (or INDF
    /// with FSR on PCL); the generator works out the target and continues
    /// there.
    fn pcl_jump(&mut self) {
        self.ensure(10, false);
        for _ in 0..40 {
            let p = self.rng.below(0x20) as u8;
            let indf = self.rng.chance(20);
            // Setup: movlw P, movwf PCLATH, [movlw FSR, movwf FSR, bsf/bcf
            // IRP], [movlw k], op: count the words to know the op's address.
            let irp = self.rng.chance(50);
            let fsr_v = self.rng.pick(&[0x02u8, 0x82]);
            let indf_setup = if indf {
                2 * (self.k.fsr != Some(fsr_v)) as u16 + (self.k.irp != irp) as u16
            } else {
                0
            };
            let k = self.rng.byte();
            let b = self.rng.below(8) as u8;
            let f = if indf { INDF } else { PCL };
            let d = Dest::F;
            let (insn, needs_w) = match self
                .rng
                .weighted(&[25, 20, 6, 6, 6, 6, 6, 4, 4, 4, 4, 4, 5])
            {
                0 => (Insn::Movwf { f }, true),
                1 => (Insn::Addwf { f, d }, true),
                2 => (Insn::Subwf { f, d }, true),
                3 => (Insn::Xorwf { f, d }, true),
                4 => (Insn::Iorwf { f, d }, true),
                5 => (Insn::Andwf { f, d }, true),
                6 => (Insn::Incf { f, d }, false),
                7 => (Insn::Decf { f, d }, false),
                8 => (Insn::Comf { f, d }, false),
                9 => (Insn::Swapf { f, d }, false),
                10 => (Insn::Movf { f, d }, false),
                11 => (Insn::Clrf { f }, false),
                _ => (
                    if self.rng.chance(50) {
                        Insn::Bsf { f, b }
                    } else {
                        Insn::Bcf { f, b }
                    },
                    false,
                ),
            };
            let op_at = self.cur + 2 + indf_setup + needs_w as u16;
            let pcl_read = (op_at.wrapping_add(1) & 0xFF) as u8;
            let low = alu(insn, Some(pcl_read), Some(k)).expect("PCL op result");
            let t = ((p as u16) << 8) | low as u16;
            if !self.region_ok(t as usize, REGION / 2) {
                continue;
            }
            self.note(format!("pcl-jump {insn} with PCLATH {p:02X} -> {t:04X}"));
            self.emit(Insn::Movlw { k: p });
            self.emit(Insn::Movwf { f: PCLATH });
            if indf {
                self.set_fsr(fsr_v);
                self.set_irp(irp);
            }
            if needs_w {
                self.emit(Insn::Movlw { k });
            }
            assert_eq!(self.cur, op_at, "pcl-jump setup length");
            self.put(insn);
            self.spent += self.mult;
            self.cur = t;
            return;
        }
        // No free landing place found: a plain jump.
        let r = self.alloc(REGION);
        self.goto(r);
        self.cur = r;
    }

    /// `movf src,w; andlw N-1; addwf PCL,f` followed by N GOTOs to stubs of
    /// pure code, all ending at one continuation.
    fn jump_table(&mut self) {
        let n: u16 = self.rng.pick(&[2, 4, 8]);
        let stub_max = 4;
        let total = 8 + n as usize * (stub_max + 2) + 2;
        self.ensure(total, true);
        // The addwf's address must leave the N entries in PCL's 256-word
        // block: setup is [page bits <=2] movlw P, movwf PCLATH, movf, andlw.
        for _ in 0..4 {
            let op_at = self.cur + 4;
            if (op_at + 1) & 0xFF <= 0x100 - n && page(op_at + 1) == page(self.cur) {
                break;
            }
            let r = self.alloc(total + JUMP);
            self.goto(r);
            self.cur = r;
            self.ensure(total, true);
        }
        let op_at = self.cur + 4;
        if (op_at + 1) & 0xFF > 0x100 - n {
            // Still straddling (unlikely): plain code instead.
            self.alu_block();
            return;
        }
        let p = ((op_at + 1) >> 8) as u8;
        self.note(format!("jump-table of {n} with PCLATH {p:02X}"));
        self.emit(Insn::Movlw { k: p });
        self.emit(Insn::Movwf { f: PCLATH });
        let src = self.src_f();
        self.emit(Insn::Movf { f: src, d: Dest::W });
        self.emit(Insn::Andlw { k: (n - 1) as u8 });
        assert_eq!(self.cur, op_at);
        self.put(Insn::Addwf { f: PCL, d: Dest::F });
        self.spent += self.mult;
        let entries: Vec<u16> = (0..n).map(|_| self.goto_later()).collect();
        let mut ends = Vec::new();
        let saved_spent = self.spent;
        for (i, &e) in entries.iter().enumerate() {
            let here = self.cur;
            self.patch(e, here);
            self.note(format!("jump-table entry {i}"));
            let len = self.rng.below(stub_max as u64 / 2 + 1) as usize;
            for _ in 0..len {
                let p = self.pure();
                self.emit(p);
            }
            if i + 1 < n as usize {
                ends.push(self.goto_later());
            }
        }
        // Only one stub runs: count about one.
        self.spent = saved_spent + (self.spent - saved_spent) / n as u64;
        let cont = self.cur;
        for e in ends {
            self.patch(e, cont);
        }
        self.k.w = None;
    }

    /// A call of a RETLW table: `addwf PCL,f` then the entries. Either W is
    /// masked to a power of two (the table stays inside one 256-word block),
    /// or W is a literal index into a table that crosses a 256-word
    /// boundary, with PCLATH set for the entry's block (the datasheet's
    /// "computed GOTO" with carry).
    fn retlw_table(&mut self) {
        self.ensure(8, false);
        let masked = self.rng.chance(40);
        let (at, len, idx) = if !masked && !self.tables.is_empty() && self.rng.chance(30) {
            let t = self.rng.below(self.tables.len() as u64) as usize;
            let len = self.tables[t].values.len();
            (self.tables[t].at, len, self.rng.below(len as u64) as u16)
        } else {
            let len: usize = if masked {
                self.rng.pick(&[2, 4, 8, 16])
            } else {
                self.rng.range(3, 24) as usize
            };
            let Some(at) = self.place_table(len, masked) else {
                self.alu_block();
                return;
            };
            let values: Vec<u8> = (0..len).map(|_| self.rng.byte()).collect();
            let saved = self.cur;
            self.cur = at;
            self.note(format!("retlw table of {len}"));
            self.put(Insn::Addwf { f: PCL, d: Dest::F });
            for &v in &values {
                self.put(Insn::Retlw { k: v });
            }
            self.cur = saved;
            // Count the table's cost at the call, not here.
            self.spent -= (1 + 2 * len as u64) * self.mult;
            if !masked {
                self.tables.push(Table { at, values });
            }
            (at, len, self.rng.below(len as u64) as u16)
        };
        let entry = at + 1 + idx;
        let p = if masked {
            ((at + 1) >> 8) as u8
        } else {
            (entry >> 8) as u8
        };
        assert_eq!(page(at), page(entry));
        self.note(format!(
            "call retlw table {at:04X}{} with PCLATH {p:02X}",
            if masked {
                " (W masked)".to_string()
            } else {
                format!(" index {idx}")
            }
        ));
        self.emit(Insn::Movlw { k: p });
        self.emit(Insn::Movwf { f: PCLATH });
        if masked {
            let src = self.src_f();
            self.emit(Insn::Movf { f: src, d: Dest::W });
            self.emit(Insn::Andlw { k: (len - 1) as u8 });
        } else {
            self.emit(Insn::Movlw { k: idx as u8 });
        }
        self.put(Insn::Call { k: at & 0x7FF });
        self.spent += 5 * self.mult;
        self.k.w = if masked {
            None
        } else {
            let t = self.tables.iter().find(|t| t.at == at).expect("table");
            Some(t.values[idx as usize])
        };
        let _ = len;
    }

    /// Where a table of `len` entries goes: one page; a masked table inside
    /// one 256-word block, a literal-index one across a 256-word boundary.
    fn place_table(&mut self, len: usize, masked: bool) -> Option<u16> {
        for _ in 0..400 {
            let a = if masked {
                let a = (self.rng.below(4) * 0x800 + self.rng.below(0x800)) as u16;
                if ((a + 1) & 0xFF) as usize + len > 0x100 {
                    continue;
                }
                a
            } else {
                // Entries on both sides of a 256-word boundary.
                let blk = self.rng.range(1, 31) as u16;
                let before = self.rng.range(1, len as u64 - 1) as u16;
                blk * 0x100 - before - 1
            };
            if page(a) == page(a + len as u16) && self.region_ok(a as usize, len + 1) {
                return Some(a);
            }
        }
        None
    }

    /// Jump to a region in a random page: PCLATH's page bits by BSF/BCF, a
    /// MOVWF (in any bank: PCLATH is mirrored) or MOVWF INDF with FSR on a
    /// PCLATH mirror; a region that starts just before a page boundary is
    /// run straight across it.
    fn page_jump(&mut self) {
        self.ensure(8, false);
        let r = self.alloc(REGION);
        if self.rng.chance(25) {
            let pv = (page(r) << 3) | self.rng.below(8) as u8;
            let m = self.rng.pick(&[0x0Au8, 0x8A]);
            let irp = self.rng.chance(50);
            self.note(format!("page-jump through INDF -> PCLATH {pv:02X}"));
            self.set_irp(irp);
            self.set_fsr(m);
            self.emit(Insn::Movlw { k: pv });
            self.emit(Insn::Movwf { f: INDF });
        } else {
            self.note("page-jump");
        }
        self.goto(r);
        self.cur = r;
        let to_boundary = 0x800 - (r as usize & 0x7FF);
        if to_boundary <= 8 {
            self.note("straight across the page boundary");
            self.pure_run(to_boundary + 2);
        }
    }

    /// A subroutine in a random page: its own blocks (nested calls while the
    /// depth allows; a call on to the next level while the depth is below
    /// `chain`), then RETURN or RETLW.
    fn call_block(&mut self, chain: u8) {
        self.ensure(4, false);
        let s = self.alloc(REGION);
        self.note(format!("call {s:04X}"));
        self.page_bits(page(s));
        self.put(Insn::Call { k: s & 0x7FF });
        let ret = self.cur;
        self.suspended.push(ret);
        self.cur = s;
        self.k.depth += 1;
        self.note(format!("subroutine (depth {})", self.k.depth));
        if self.k.depth < chain {
            let n = self.rng.range(0, 1);
            for _ in 0..n {
                self.block();
            }
            self.call_block(chain);
            if self.rng.chance(50) {
                self.block();
            }
        } else {
            for _ in 0..self.rng.range(1, 3) {
                self.block();
            }
        }
        self.ensure(1, false);
        if self.rng.chance(60) {
            self.put(Insn::Return);
        } else {
            let k = self.rng.byte();
            self.emit(Insn::Retlw { k });
        }
        self.k.depth -= 1;
        self.suspended.pop();
        self.cur = ret;
    }

    /// A counted loop (2-4 times) around restricted blocks; the closing code
    /// restores FSR, IRP and the bank the loop head had.
    fn loop_block(&mut self) {
        self.ensure(4, false);
        let c = LOOP_COUNTERS[self.loop_level];
        let n = self.rng.range(2, 4);
        self.note(format!("loop x{n} on {c:02X}"));
        self.emit(Insn::Movlw { k: n as u8 });
        self.emit(Insn::Movwf { f: c });
        let head = self.cur;
        self.k.w = None;
        self.k.pclath = None;
        let (bank, irp, fsr) = (self.k.bank, self.k.irp, self.k.fsr);
        let was_restricted = self.restricted;
        self.restricted = true;
        self.loop_level += 1;
        self.mult *= n;
        for _ in 0..self.rng.range(1, 2) {
            self.block();
        }
        self.ensure(12, false);
        if let Some(v) = fsr {
            self.set_fsr(v);
        }
        self.set_irp(irp);
        self.bank(bank);
        self.ensure(5, true);
        self.page_bits(page(head));
        self.emit(Insn::Decfsz { f: c, d: Dest::F });
        self.put(Insn::Goto { k: head & 0x7FF });
        self.mult /= n;
        self.loop_level -= 1;
        self.restricted = was_restricted;
        // The state after the loop is the closing state (checked above) with
        // W from the last iteration.
        self.k.w = None;
    }

    /// `btfsc/btfss` choosing between two arms of pure code.
    fn if_block(&mut self) {
        self.ensure(16, true);
        let pg = page(self.cur);
        self.page_bits(pg);
        self.note("if");
        let f = self.src_f();
        let b = self.rng.below(8) as u8;
        let t = if self.rng.chance(50) {
            Insn::Btfsc { f, b }
        } else {
            Insn::Btfss { f, b }
        };
        self.emit(t);
        let to_else = self.goto_later();
        let n = self.rng.range(1, 3) as usize;
        for _ in 0..n {
            let p = self.pure();
            self.emit(p);
        }
        let to_end = self.goto_later();
        let here = self.cur;
        self.patch(to_else, here);
        for _ in 0..self.rng.range(1, 3) {
            let p = self.pure();
            self.emit(p);
        }
        let here = self.cur;
        self.patch(to_end, here);
        self.k.w = None;
    }

    /// OPTION_REG (prescaler, PSA; through bank 1 or its mirror in bank 3),
    /// TMR0 writes and reads (bank 0 or its mirror in bank 2).
    fn timer0_block(&mut self) {
        self.ensure(14, false);
        if !self.restricted && self.rng.chance(45) {
            if self.rng.chance(70) || self.wdt || self.k.option & 0x20 != 0 {
                let v = self.option_value();
                self.write_option(v);
            } else {
                let b = self.rng.pick(&[1u8, 3]);
                self.bank(b);
                // One bit of PSA or PS.
                let bit = self.rng.pick(&[0u8, 1, 2, 3]);
                let insn = if self.k.option >> bit & 1 == 0 {
                    Insn::Bsf { f: TMR0, b: bit }
                } else {
                    Insn::Bcf { f: TMR0, b: bit }
                };
                let old = self.k.option;
                self.emit(insn);
                self.tmr0_after_option(old);
            }
        }
        let b = self.rng.pick(&[0u8, 2]);
        self.bank(b);
        self.note(format!("TMR0 in bank {b}"));
        for _ in 0..self.rng.range(1, 3) {
            let f = TMR0;
            let insn = match self.rng.below(7) {
                0 => {
                    let k = self.rng.byte();
                    self.emit(Insn::Movlw { k });
                    Insn::Movwf { f }
                }
                1 => Insn::Clrf { f },
                2 => Insn::Incf { f, d: Dest::F },
                3 => Insn::Bsf {
                    f,
                    b: self.rng.below(8) as u8,
                },
                4 => Insn::Btfsc {
                    f,
                    b: self.rng.below(8) as u8,
                },
                _ => {
                    self.emit(Insn::Movf { f, d: Dest::W });
                    Insn::Movwf { f: self.data_f() }
                }
            };
            self.emit_op(insn);
        }
    }

    /// OPTION_REG = `v` (RBPU set, T0CS clear) through bank 1 or 3.
    fn write_option(&mut self, v: u8) {
        self.ensure(10, false);
        let old = self.k.option;
        let b = self.rng.pick(&[1u8, 3]);
        self.bank(b);
        self.note(format!("OPTION_REG = {v:02X} in bank {b}"));
        self.emit(Insn::Movlw { k: v });
        self.emit(Insn::Movwf { f: TMR0 });
        self.tmr0_after_option(old);
        // Room for what the caller emits next.
        self.ensure(10, false);
    }

    /// After OPTION_REG changed T0SE, PSA or PS: mostly a TMR0 write, as
    /// the datasheet's prescaler-change sequences have (gpsim's TMR0 stops
    /// without one, DIVERGENCES.md #17, which ends the comparison).
    fn tmr0_after_option(&mut self, old: u8) {
        if (old ^ self.k.option) & 0x1F != 0 && self.rng.chance(85) {
            let b = self.rng.pick(&[0u8, 2]);
            self.bank(b);
            if self.rng.chance(30) {
                self.emit(Insn::Clrf { f: TMR0 });
            } else {
                let k = self.rng.byte();
                self.emit(Insn::Movlw { k });
                self.emit(Insn::Movwf { f: TMR0 });
            }
        }
    }

    /// A random OPTION_REG value: RBPU set, T0CS clear, PSA clear in
    /// programs with the WDT on (so the WDT period stays 18 ms).
    fn option_value(&mut self) -> u8 {
        let psa = if self.wdt { 0 } else { self.rng.below(2) as u8 };
        // Programs with the TMR0 interrupt mostly keep the prescale small,
        // so that interrupts come every few hundred cycles.
        let ps = if self.ints && self.rng.chance(70) {
            self.rng.below(2) as u8
        } else {
            self.rng.below(8) as u8
        };
        0x80 | (self.rng.below(2) as u8) << 6 | (self.rng.below(2) as u8) << 4 | psa << 3 | ps
    }

    /// TMR0 set close to overflow, T0IF cleared, `btfss INTCON,T0IF; goto
    /// $-1` (only while the interrupt handler cannot clear T0IF first, and
    /// with TMR0 on the instruction clock).
    fn poll_block(&mut self) {
        if self.irq_possible() {
            return self.alu_block();
        }
        if self.k.option & 0x20 != 0 {
            self.ensure(4, false);
            let v = self.option_value();
            self.write_option(v);
        }
        self.ensure(8, false);
        let ps = if self.k.option & 0x08 == 0 {
            2u64 << (self.k.option & 7)
        } else {
            1
        };
        let ticks = self.rng.range(1, (256 / ps).clamp(1, 200));
        let v = (256 - ticks) as u8;
        let b = self.rng.pick(&[0u8, 2]);
        self.bank(b);
        self.note(format!("poll T0IF: TMR0 = {v:02X}, prescale {ps}"));
        self.emit(Insn::Movlw { k: v });
        self.emit(Insn::Movwf { f: TMR0 });
        let written = self.spent;
        self.emit(Insn::Bcf { f: INTCON, b: 2 });
        self.ensure(5, true);
        let pg = page(self.cur);
        self.page_bits(pg);
        // TMR0 rolls over (reads 00) 2 + ticks * ps cycles after the write;
        // the loop reads INTCON every 3 cycles from `first`. A read in the
        // rollover cycle itself meets gpsim's late T0IF (DIVERGENCES.md
        // #15), which ends the comparison: mostly shift the loop by a NOP.
        let first = 1 + (self.spent - written) / self.mult;
        if ((2 + ticks * ps) as i64 - first as i64).rem_euclid(3) == 0 && self.rng.chance(85) {
            self.emit(Insn::Nop);
        }
        let at = self.emit(Insn::Btfss { f: INTCON, b: 2 });
        self.put(Insn::Goto { k: at & 0x7FF });
        self.spent += ticks * ps * self.mult;
        if self.rng.chance(50) {
            self.emit(Insn::Bcf { f: INTCON, b: 2 });
        }
    }

    /// Enable or disable the TMR0 interrupt (BSF/BCF, or MOVWF INTCON of a
    /// known value, sometimes with T0IF already set).
    fn int_block(&mut self) {
        self.ensure(12, false);
        let enable = !(self.k.gie == Some(true) && self.k.t0ie) || self.rng.chance(70);
        if enable {
            if self.k.option & 0x20 != 0
                || (self.k.option & 0x08 == 0 && self.k.option & 7 >= 3 && self.rng.chance(50))
            {
                // TMR0 on the instruction clock, prescaler at most 1:4.
                let v = self.option_value() & !0x07 | self.rng.below(2) as u8;
                self.write_option(v);
            }
            if self.rng.chance(80) {
                // The first interrupt soon.
                let b = self.rng.pick(&[0u8, 2]);
                self.bank(b);
                let k = self.rng.range(0xB0, 0xFD) as u8;
                self.emit(Insn::Movlw { k });
                self.emit(Insn::Movwf { f: TMR0 });
            }
            self.note("enable the TMR0 interrupt");
            // Mostly with T0IF clear: a flag already set makes gpsim take the
            // interrupt an instruction early (DIVERGENCES.md #3), which ends
            // the comparison of the program.
            if self.rng.chance(50) {
                let k = 0xA0 | (self.k.peie as u8) << 6 | (self.rng.chance(10) as u8) << 2;
                self.emit(Insn::Movlw { k });
                self.emit(Insn::Movwf { f: INTCON });
            } else {
                if self.rng.chance(85) {
                    self.emit(Insn::Bcf { f: INTCON, b: 2 });
                }
                self.emit(Insn::Bsf { f: INTCON, b: 5 });
                self.emit(Insn::Bsf { f: INTCON, b: 7 });
            }
        } else {
            self.note("disable");
            let b = if self.rng.chance(50) { 5 } else { 7 };
            self.emit(Insn::Bcf { f: INTCON, b });
        }
    }

    /// SLEEP woken by the A/D converter (RC clock, ADIE and PEIE set); with
    /// GIE set the handler runs after the instruction that follows SLEEP.
    fn sleep_adc(&mut self) {
        self.ensure(32, false);
        self.note("sleep, woken by the A/D converter");
        self.bank(1);
        let adcon1 = self.rng.pick(&[0x0Eu8, 0x8E, 0x00, 0x04]);
        self.emit(Insn::Movlw { k: adcon1 });
        self.emit(Insn::Movwf { f: ADCON0 });
        self.emit(Insn::Bsf { f: PIR1, b: 6 });
        self.bank(0);
        self.emit(Insn::Movlw { k: 0xC1 });
        self.emit(Insn::Movwf { f: ADCON0 });
        self.emit(Insn::Bcf { f: PIR1, b: 6 });
        self.emit(Insn::Bsf { f: INTCON, b: 6 });
        if self.k.t0ie && self.rng.chance(50) {
            self.emit(Insn::Bcf { f: INTCON, b: 5 });
        }
        self.emit(Insn::Bsf { f: ADCON0, b: 2 });
        self.emit(Insn::Sleep);
        let p = self.pure();
        self.emit(p);
        self.spent += 260 * self.mult;
        // The handler (GIE on) or this clears ADIF.
        self.bank(0);
        self.emit(Insn::Bcf { f: PIR1, b: 6 });
        if self.rng.chance(50) {
            self.emit(Insn::Movf {
                f: ADRES,
                d: Dest::W,
            });
            let f = self.data_f();
            self.emit(Insn::Movwf { f });
        }
        self.bank(1);
        self.emit(Insn::Bcf { f: PIR1, b: 6 });
        if self.rng.chance(50) {
            self.emit(Insn::Movf {
                f: ADRES,
                d: Dest::W,
            });
        }
        if self.rng.chance(50) {
            self.bank(0);
            self.emit(Insn::Clrf { f: ADCON0 });
        }
    }

    /// SLEEP with the TMR0 interrupt condition already set (T0IE, T0IF) and
    /// GIE surely clear: DS39582 §14.14.2 makes it a NOP.
    fn sleep_pending(&mut self) {
        self.ensure(14, true);
        self.note("sleep with an interrupt pending");
        let pg = page(self.cur);
        self.page_bits(pg);
        let was_gie = self.k.gie;
        if self.k.gie != Some(false) {
            let at = self.emit(Insn::Bcf { f: INTCON, b: 7 });
            self.emit(Insn::Btfsc { f: INTCON, b: 7 });
            self.put(Insn::Goto { k: at & 0x7FF });
            self.k.gie = Some(false);
        }
        self.emit(Insn::Bsf { f: INTCON, b: 5 });
        self.emit(Insn::Bsf { f: INTCON, b: 2 });
        self.emit(Insn::Sleep);
        self.emit(Insn::Nop);
        self.emit(Insn::Bcf { f: INTCON, b: 2 });
        if was_gie == Some(true) {
            self.emit(Insn::Bsf { f: INTCON, b: 7 });
        }
    }

    /// SLEEP until the watchdog wakes the chip (WDT at 1:1: the prescaler is
    /// given to Timer0 first).
    fn sleep_wdt(&mut self) {
        self.ensure(10, false);
        self.note("sleep until the WDT wakes the chip");
        if self.k.option & 0x08 != 0 {
            let v = self.k.option & !0x08;
            self.write_option(v);
            self.ensure(3, false);
        }
        self.emit(Insn::Sleep);
        let p = self.pure();
        self.emit(p);
        self.spent += 91_000;
    }

    /// The interrupt handler at 0004h: context saved in common RAM, T0IF and
    /// ADIF cleared, TMR0 reloaded, some work (maybe a call into another
    /// page), context restored, RETFIE.
    fn isr(&mut self) -> u8 {
        self.cur = ISR;
        self.in_isr = true;
        self.restricted = true;
        self.note("interrupt handler");
        self.emit(Insn::Movwf { f: W_T });
        self.emit(Insn::Swapf {
            f: STATUS,
            d: Dest::W,
        });
        self.emit(Insn::Movwf { f: STATUS_T });
        // The bank is unknown here: select bank 0 (CLRF STATUS is the
        // datasheet's example; it also clears C and DC in gpsim).
        if self.rng.chance(8) {
            self.note("clrf STATUS (DIVERGENCES.md #4 in gpsim)");
            self.put(Insn::Clrf { f: STATUS });
        } else {
            self.put(Insn::Bcf { f: STATUS, b: 5 });
            self.put(Insn::Bcf { f: STATUS, b: 6 });
        }
        self.k.bank = 0;
        self.emit(Insn::Movf {
            f: PCLATH,
            d: Dest::W,
        });
        self.emit(Insn::Movwf { f: PCLATH_T });
        self.emit(Insn::Movf { f: FSR, d: Dest::W });
        self.emit(Insn::Movwf { f: FSR_T });
        self.k.pclath = None;
        self.k.fsr = None;
        self.k.w = None;
        self.emit(Insn::Bcf { f: INTCON, b: 2 });
        self.emit(Insn::Bcf { f: PIR1, b: 6 });
        let reload = self.rng.range(0x40, 0xD0) as u8;
        if self.rng.chance(30) {
            self.note("TMR0 reload through its bank 2 mirror");
            self.bank(2);
        }
        self.emit(Insn::Movlw { k: reload });
        self.emit(Insn::Movwf { f: TMR0 });
        self.bank(0);
        self.emit(Insn::Incf {
            f: ISR_COUNT,
            d: Dest::F,
        });
        let depth = if self.rng.chance(30) {
            let target = self.alloc(REGION);
            self.note("call from the handler");
            self.page_bits(page(target));
            self.put(Insn::Call { k: target & 0x7FF });
            let ret = self.cur;
            self.suspended.push(ret);
            self.cur = target;
            let n = self.rng.range(1, 4) as usize;
            self.pure_run(n);
            self.put(Insn::Return);
            self.suspended.pop();
            self.cur = ret;
            2
        } else {
            1
        };
        if self.rng.chance(40) {
            let a = 0x60 + self.rng.below(16) as u8;
            // IRP is the interrupted code's: clear it for this access.
            self.put(Insn::Bcf { f: STATUS, b: 7 });
            self.k.irp = false;
            self.set_fsr(a);
            self.emit(Insn::Incf {
                f: INDF,
                d: Dest::F,
            });
        }
        let n = self.rng.range(0, 3) as usize;
        self.pure_run(n);
        self.emit(Insn::Movf {
            f: FSR_T,
            d: Dest::W,
        });
        self.emit(Insn::Movwf { f: FSR });
        self.emit(Insn::Movf {
            f: PCLATH_T,
            d: Dest::W,
        });
        self.emit(Insn::Movwf { f: PCLATH });
        self.put(Insn::Swapf {
            f: STATUS_T,
            d: Dest::W,
        });
        self.put(Insn::Movwf { f: STATUS });
        self.put(Insn::Swapf { f: W_T, d: Dest::F });
        self.put(Insn::Swapf { f: W_T, d: Dest::W });
        self.put(Insn::Retfie);
        assert!(self.cur < 0x0080, "handler too long");
        self.in_isr = false;
        self.restricted = false;
        depth
    }
}

/// The program of `seed` (see the module documentation for the contract).
pub fn generate(seed: u64) -> Program {
    let mut rng = Rng::new(seed);
    let ints = rng.chance(60);
    // A SLEEP woken by the watchdog costs 90 000 gpsim steps (20 s to
    // several minutes): only in seeds 200, 400, ... (10 of the 2,000-program
    // campaign, none in the CI sample).
    let wdt = seed.is_multiple_of(200);
    let pending = !wdt && rng.chance(3);
    let config = if wdt {
        CONFIG_RC_WDT
    } else if rng.chance(8) {
        CONFIG_HS
    } else {
        CONFIG_RC
    };
    let budget = rng.range(200, 900);
    let mut g = Gen {
        rng,
        mem: vec![None; WORDS],
        notes: BTreeMap::new(),
        cur: 0,
        suspended: Vec::new(),
        k: Known {
            w: Some(0),
            fsr: Some(0),
            pclath: Some(0),
            bank: 0,
            irp: false,
            gie: Some(false),
            peie: false,
            t0ie: false,
            adie: false,
            option: 0xFF,
            depth: 0,
        },
        max_depth: 8,
        ints,
        wdt,
        spent: 0,
        budget,
        mult: 1,
        loop_level: 0,
        restricted: false,
        in_isr: false,
        tables: Vec::new(),
        blocks: BTreeMap::new(),
    };
    // Reserve the reset vector, then the handler at 0004h (in every
    // program: it is where a stray interrupt would go).
    for a in 0..4 {
        g.mem[a] = Some(encode(Insn::Nop));
    }
    let reset_state = g.k.clone();
    let isr_depth = g.isr();
    g.k = reset_state;
    g.spent = 0;
    if ints {
        g.max_depth = 8 - isr_depth;
    }
    // Reset: jump to main in a random page.
    let main = g.alloc(REGION);
    for a in 0..4 {
        g.mem[a] = None;
    }
    g.cur = 0;
    g.note("reset");
    g.goto(main);
    g.cur = main;
    g.note("main");
    if g.rng.chance(85) {
        let v = g.option_value();
        g.write_option(v);
    }
    if ints && g.rng.chance(50) {
        *g.blocks.entry(Block::IntToggle.name()).or_insert(0) += 1;
        g.int_block();
    }
    let pending_at = if pending {
        Some(g.rng.range(budget / 4, budget))
    } else {
        None
    };
    let wdt_at = if wdt {
        Some(g.rng.range(budget / 4, budget))
    } else {
        None
    };
    let (mut pending_done, mut wdt_done) = (false, false);
    while g.spent < g.budget {
        g.block();
        if pending_at.is_some_and(|c| g.spent >= c) && !pending_done {
            pending_done = true;
            *g.blocks.entry("sleep-pending").or_insert(0) += 1;
            g.sleep_pending();
        }
        if wdt_at.is_some_and(|c| g.spent >= c) && !wdt_done {
            wdt_done = true;
            *g.blocks.entry("sleep-wdt").or_insert(0) += 1;
            g.sleep_wdt();
        }
    }
    g.ensure(4, true);
    let pg = page(g.cur + 2);
    g.page_bits(pg);
    let done = g.cur;
    g.note("done");
    g.put(Insn::Goto { k: done & 0x7FF });
    assert_eq!(g.k.depth, 0);
    Program {
        seed,
        words: g.mem,
        notes: g.notes,
        config,
        done,
        blocks: g.blocks,
        interrupts: ints,
    }
}

//! The hot loop: instruction execution over the predecoded program
//! (`ops.rs`) with the core's most used state in local variables.
//!
//! # Local state
//! - `pc`, `w`;
//! - time as a count-down: `left` cycles remain before `end`, the next
//!   scheduled event (the cycle counter is `end - left`);
//! - the arithmetic flags outside STATUS: Z is set exactly when `z == 0`
//!   (`z` holds the last Z-affecting result), C is bit 8 and DC bit 4 of
//!   `fx` (for an addition `fx = a ^ b ^ (a + b)`, whose bits 8 and 4 are
//!   the carries out of bits 7 and 3); IRP, RP1:RP0, TO and PD stay in the
//!   STATUS register, and `code` is the copy of the predecoded program for
//!   the current RP1:RP0 (the fetch is `code[pc]`).
//!
//! Everything that is not plain RAM or a side-effect-free SFR read leaves
//! the fast path through `sync!`/`resync!`, which write the locals back to
//! the [`Mcu`] (STATUS assembled from the flags) and reload them after the
//! call, so the SFR handlers in `periph` see exactly the state the datasheet
//! defines: the PC already points at the next instruction and the cycle
//! counter at the cycle in which the instruction started (its data accesses
//! happen in that cycle). Outside this loop the STATUS register itself is
//! the only copy of the flags.
//!
//! # Semantics (DS39582 §15, Table 15-2)
//! - Cycles: 1 per instruction; 2 for GOTO, CALL, RETURN, RETLW, RETFIE
//!   and a skip that skips; a write to PCL adds the second cycle itself
//!   (the prefetch flush, in the SFR path).
//! - Flags: each ALU arm sets exactly the flags of its Table 15-2 row
//!   (`z_op!`: Z, `cz_op!`: C, DC, Z, `c_op!`: C).
//! - STATUS as destination (§2.2.2.1): TO and PD are never written; a
//!   flag-setting instruction writes only IRP:RP1:RP0 and then sets its
//!   flags (`wr_flagged!`, CLRF included); one that sets no flags (MOVWF,
//!   SWAPF, BCF/BSF, DECFSZ/INCFSZ) writes the flags as well (`wr!`).
//!
//! # Legend: what leaves the fast path
//! | macro / arm | leaves how | why |
//! |---|---|---|
//! | `ram!`, `fetch!`, `page!`, `skip_if!`, `skip_on_flag!`, `counted_loop!`, `poll!`, the class B forms of `operand!`/`result!`/`z_op!`/`cz_op!`/`c_op!`, the wrap entries (`Kind::Wrap`) | never | plain RAM, the program, PCLATH |
//! | `rd!` (the class S `operand!`) on an SFR with a read handler | writes `pc` and the cycle only, reloads the window | a read changes neither W nor STATUS but may move an event (RCREG, PORTB) |
//! | `store!` / `wr!` / `wr_flagged!` (the class S `result!`) / `skip_s!` on an SFR (not STATUS) | `sync!` … `resync!` | the handler may jump (PCL), add a cycle, schedule an event |
//! | CALL / RETURN / RETLW | a call to `push`/`pop` (no sync) | stack overflow/underflow warnings only (`mcu/stack.rs`) |
//! | RETFIE, CLRWDT, SLEEP, OPTION, TRIS | `sync!` … `resync!` | GIE and the interrupt line (`mcu/interrupts.rs`), WDT, sleep, the mapped SFRs |
//! | an observer (`O::ACTIVE`) | `sync!`, program back, `obs.step`, `resync!` | the observer sees the chip after every instruction |
//! | a breakpoint (`BRK` at `break_pc`, `Kind::Break`) | `sync!` and return `true` | the debugger stops before the instruction |
//! | the window (`left <= 0`) | `sync!` and return `false` | the next event, which `Mcu::slow_path` services (`mcu/schedule.rs`) |
//! | a translated block (`JIT`, looked up off the straight line: after a jump, a skip, a block, an SFR access) | a call with W, `z`, `fx` as arguments; PC, cycles, W and the flags come back packed (`jit::Exit`) | host code for a hot region (`jit/`), only when the window holds its longest path |
//!
//! `JIT` is set only for runs nothing observes instruction by instruction
//! (no observer, breakpoint or counters: `Mcu::run_translated`).
//!
//! With `PROF` the counters (`profile.rs`) are a local too: `sync!` gives
//! them back to the chip and `resync!` takes them again.

use crate::jit::{self, Exit};
use crate::mcu::{intcon, status, Mcu, Observer, Step, SPECIAL};
use crate::ops::{self, Kind, Op};
use crate::sfr::addr;

/// `a + b`: the result and its `fx` (C in bit 8, DC in bit 4).
#[inline(always)]
fn add(a: u8, b: u8) -> (u8, u32) {
    let s = a as u32 + b as u32;
    (s as u8, (a ^ b) as u32 ^ s)
}

/// `a - b` as the ALU does it, `a + !b + 1`: C = no borrow, DC = no digit
/// borrow (the carries of that addition).
#[inline(always)]
fn sub(a: u8, b: u8) -> (u8, u32) {
    let nb = !b;
    let s = a as u32 + nb as u32 + 1;
    (s as u8, (a ^ nb) as u32 ^ s)
}

/// RLF: rotate left through C.
#[inline(always)]
fn rlf(a: u8, fx: u32) -> (u8, u32) {
    let t = ((a as u32) << 1) | ((fx >> 8) & 1);
    (t as u8, (fx & !0x100) | (t & 0x100))
}

/// RRF: rotate right through C.
#[inline(always)]
fn rrf(a: u8, fx: u32) -> (u8, u32) {
    let r = (a >> 1) | ((((fx >> 8) & 1) as u8) << 7);
    (r, (fx & !0x100) | ((a as u32 & 1) << 8))
}

/// The flag locals `(z, fx)` for a STATUS value.
#[inline(always)]
fn flags_in(st: u8) -> (u8, u32) {
    let z = u8::from(st & status::Z == 0);
    let fx = ((st & status::C) as u32) << 8 | ((st & status::DC) as u32) << 3;
    (z, fx)
}

/// STATUS from its stored upper bits and the flag locals.
#[inline(always)]
fn status_out(stored: u8, z: u8, fx: u32) -> u8 {
    let zf = if z == 0 { status::Z } else { 0 };
    (stored & 0xF8) | zf | ((fx >> 3) & 2) as u8 | ((fx >> 8) & 1) as u8
}

/// The predecoded program's copy for the RP1:RP0 of a STATUS value
/// (`ops.rs`).
#[inline(always)]
fn copy_of(ops: &[Op], st: u8) -> &[Op; ops::BANK_STRIDE] {
    ops[ops::index(u16::from(st & 0x60) >> 5, 0)..]
        .first_chunk()
        .expect("four bank copies")
}

/// The count-down window from `cycle` to `next`: `(end, left)`.
#[inline(always)]
fn window(cycle: u64, next: u64) -> (u64, i64) {
    let left = next.saturating_sub(cycle).min(i64::MAX as u64);
    (cycle + left, left as i64)
}

/// How many turns of a spin loop (a fused pair whose GOTO jumps back to
/// its first instruction, 3 cycles a turn) start inside a window with
/// `left >= 2` cycles, each with its GOTO inside the window too: the first
/// at `left`, the last at `left - 3 (n - 1) >= 2`. The window then has
/// `left - 3 n` (-1, 0 or 1) cycles left, as after single turns.
#[inline(always)]
fn spin_turns(left: i64) -> i64 {
    (left - 2) / 3 + 1
}

/// The turns of a DECFSZ spin loop from a non-zero result `r` on whose
/// result is not zero (`r`, `r - 1`, ..., 1).
#[inline(always)]
fn turns_down(r: u8) -> i64 {
    i64::from(r)
}

/// The same for INCFSZ (`r`, `r + 1`, ..., 0xFF).
#[inline(always)]
fn turns_up(r: u8) -> i64 {
    256 - i64::from(r)
}

impl Mcu {
    /// Run instructions until `self.next_event` (or a breakpoint when `BRK`).
    /// Returns `true` when it stopped at the breakpoint. With `PROF` every
    /// instruction is counted in `self.prof` (`profile.rs`), which must be
    /// attached.
    // `resync!` reloads every local, also one the arm overwrites next.
    #[allow(unused_assignments)]
    #[inline(always)]
    pub(crate) fn run_fast<O: Observer, const BRK: bool, const PROF: bool, const JIT: bool>(
        &mut self,
        obs: &mut O,
        mut jit: Option<&mut jit::Blocks>,
    ) -> bool {
        const ST: usize = addr::STATUS as usize;
        const FSR: usize = addr::FSR as usize;
        const PCLATH: usize = addr::PCLATH as usize;
        // The program is moved out of `self` for the loop (no reload of its
        // address after every call); it goes back before anything that may
        // use it (events can rewrite flash) and on every exit.
        let mut ops = std::mem::take(&mut self.ops);
        assert_eq!(ops.len(), 4 * ops::BANK_STRIDE);
        let mut pc = (self.pc & 0x1FFF) as usize;
        let mut w = self.w;
        let (mut end, mut left) = window(self.cycle, self.next_event);
        let (mut z, mut fx) = flags_in(self.regs[ST]);
        let mut code = copy_of(&ops, self.regs[ST]);
        // The counters, like the program, are a local of the loop (no
        // reload through `self` after every store); `sync!` puts them back
        // for the slow paths (an interrupt source's latency, a reset) and
        // `resync!` takes them again.
        let mut prof = if PROF { self.prof.take() } else { None };
        // Spans are added before a run, never during one.
        let marks = PROF && prof.as_ref().is_some_and(|p| p.any_marks);
        // With `JIT`: the PC of the instruction after the one just
        // interpreted (the block table is looked up only elsewhere).
        let mut seq = usize::MAX;

        // The cycle counter.
        macro_rules! now {
            () => {
                end.wrapping_sub(left as u64)
            };
        }
        // Write the locals back before a call that may read or change them.
        macro_rules! sync {
            () => {
                self.pc = (pc & 0x1FFF) as u16;
                self.w = w;
                self.cycle = now!();
                self.regs[ST] = status_out(self.regs[ST], z, fx);
                if PROF && prof.is_some() {
                    self.prof = prof.take();
                }
            };
        }
        // Reload them after such a call (an SFR write may jump, add a cycle,
        // change STATUS or schedule an event earlier than `end`).
        macro_rules! resync {
            () => {
                pc = (self.pc & 0x1FFF) as usize;
                w = self.w;
                (end, left) = window(self.cycle, self.next_event);
                (z, fx) = flags_in(self.regs[ST]);
                code = copy_of(&ops, self.regs[ST]);
                if PROF && prof.is_none() {
                    prof = self.prof.take();
                }
                // (After an SFR access the next instruction may start a
                // translated block.)
                seq = usize::MAX;
            };
        }
        // With `PROF`: run `$e` on the counters (`p`), which are attached
        // except between a `sync!` and its `resync!`.
        macro_rules! counters {
            (|$p:ident| $e:expr) => {
                if PROF {
                    if let Some($p) = prof.as_deref_mut() {
                        $e;
                    }
                }
            };
        }
        // A class B operand (its storage slot) as a place.
        macro_rules! ram {
            ($k:expr) => {
                *{
                    let i = $k as usize;
                    debug_assert!(i < self.regs.len());
                    // SAFETY: a class B op's `k` is a `Slot` (`Op::plain`,
                    // the only constructor of class B ops; `Op::new`
                    // refuses them), below `SLOTS`, the length of `regs`
                    // (`mcu/slot.rs`). (The mask or bounds check this skips cost
                    // 0.7 host instructions per emulated cycle on loop.asm,
                    // benches/README.md.)
                    #[allow(unsafe_code)]
                    unsafe {
                        self.regs.get_unchecked_mut(i)
                    }
                }
            };
        }
        // The data address INDF reaches: IRP:FSR (`Mcu::indirect_addr`,
        // spelled out here: calling it made periph.asm and the firmware
        // 5-8% slower at the same instruction count).
        macro_rules! indirect {
            () => {
                ((((self.regs[ST] & status::IRP) as usize) << 1) | self.regs[FSR] as usize) & 0x1FF
            };
        }
        // The slot a class S operand reaches through `map`; for INDF
        // (`ops::INDIRECT`) the slot of its target.
        macro_rules! slot {
            ($map:ident, $a:expr) => {{
                if $a & ops::INDIRECT != 0 {
                    self.$map[indirect!()]
                } else {
                    self.$map[($a & 0x1FF) as usize]
                }
            }};
        }
        // What the SFR path is given for slot `s` of operand `$a`: INDF
        // itself when INDF reaches an SFR (`periph` follows it).
        macro_rules! special {
            ($a:expr, $s:expr) => {
                if $a & ops::INDIRECT != 0 {
                    SPECIAL | addr::INDF
                } else {
                    $s
                }
            };
        }
        // Read a class S operand.
        macro_rules! rd {
            ($f:expr) => {{
                let s = slot!(rmap, $f);
                if s & SPECIAL == 0 {
                    self.regs[(s & 0x1FF) as usize]
                } else if s == SPECIAL | addr::STATUS {
                    status_out(self.regs[ST], z, fx)
                } else {
                    // A read needs the PC (PCL) and the cycle (timers) and
                    // changes neither W nor STATUS nor the PC, but it may
                    // move an event (reading RCREG or PORTB).
                    self.pc = (pc & 0x1FFF) as u16;
                    self.cycle = now!();
                    let v = self.read_special(special!($f, s));
                    (end, left) = window(self.cycle, self.next_event);
                    v
                }
            }};
        }
        // Write `$v` to a class S operand; a write to STATUS stores
        // `$status` (computed from the value `$x`).
        macro_rules! store {
            ($f:expr, $v:expr, |$x:ident| $status:expr) => {{
                let $x = $v;
                let s = slot!(wmap, $f);
                if s & SPECIAL == 0 {
                    self.regs[(s & 0x1FF) as usize] = $x;
                } else if s == SPECIAL | addr::STATUS {
                    let st = $status;
                    self.regs[ST] = st;
                    code = copy_of(&ops, st);
                } else {
                    let (a, before) = (at!(), now!());
                    sync!();
                    self.write_special(special!($f, s), $x);
                    resync!();
                    // A PCL write's second cycle is the instruction's.
                    if PROF {
                        let added = now!().wrapping_sub(before);
                        if added != 0 {
                            counters!(|p| p.extra(a, added));
                        }
                    }
                }
            }};
        }
        // Write a class S operand (an instruction that sets no flags): TO
        // and PD are read-only (DS39582 §2.2.2.1), the flags take the value.
        macro_rules! wr {
            ($f:expr, $v:expr) => {
                store!($f, $v, |v| {
                    let st = (self.regs[ST] & 0x18) | (v & 0xE7);
                    (z, fx) = flags_in(st);
                    st
                })
            };
        }
        // Write a flag-setting result to a class S operand: with STATUS as
        // destination only IRP:RP1:RP0 take the value (DS39582 §2.2.2.1);
        // the caller then sets the flags.
        macro_rules! wr_flagged {
            ($f:expr, $v:expr) => {
                store!($f, $v, |v| (self.regs[ST] & 0x1F) | (v & 0xE0))
            };
        }
        // The operand of a byte-oriented instruction: class B storage or
        // the SFR path.
        macro_rules! operand {
            (B, $k:expr) => {
                ram!($k)
            };
            (S, $k:expr) => {
                rd!($k)
            };
        }
        // Its result to W or to f (with the STATUS-destination rule).
        macro_rules! result {
            ($c:ident, W, $k:expr, $v:expr) => {
                w = $v
            };
            (B, F, $k:expr, $v:expr) => {
                ram!($k) = $v
            };
            (S, F, $k:expr, $v:expr) => {
                wr_flagged!($k, $v)
            };
        }
        // One-cycle ALU operations, by the flags they set: `$r` computes the
        // result from the operand's value `$a` (and W), for C/DC/Z and C as
        // `(result, fx)`.
        macro_rules! z_op {
            ($c:ident, $d:ident, $k:expr, |$a:ident| $r:expr) => {{
                let $a = operand!($c, $k);
                let r = $r;
                result!($c, $d, $k, r);
                z = r;
                left -= 1;
            }};
        }
        macro_rules! cz_op {
            ($c:ident, $d:ident, $k:expr, |$a:ident| $r:expr) => {{
                let $a = operand!($c, $k);
                let (r, x) = $r;
                result!($c, $d, $k, r);
                (z, fx) = (r, x);
                left -= 1;
            }};
        }
        macro_rules! c_op {
            ($c:ident, $d:ident, $k:expr, |$a:ident| $r:expr) => {{
                let $a = operand!($c, $k);
                let (r, x) = $r;
                result!($c, $d, $k, r);
                fx = x;
                left -= 1;
            }};
        }
        // A skip on a counter or a file bit is a real branch: with a
        // conditional move the next fetch would wait for the tested value (a
        // store-to-load chain in DECFSZ/GOTO loops and flag polls), while a
        // predicted branch lets the host run ahead. (`cold_path` is the only
        // stable way to say so; it also lays out the skip out of line.)
        macro_rules! skip_if {
            ($cond:expr) => {
                if $cond {
                    std::hint::cold_path();
                    counters!(|p| p.extra(at!(), 1));
                    pc += 1;
                    2
                } else {
                    1
                }
            };
        }
        // A skip on C or Z follows data (compares, carries), which a host
        // branch predicts badly: left to the compiler, it becomes a select.
        macro_rules! skip_on_flag {
            ($cond:expr) => {
                if $cond {
                    counters!(|p| p.extra(at!(), 1));
                    pc += 1;
                    2
                } else {
                    1
                }
            };
        }
        // DECFSZ/INCFSZ on a class S operand: a result written to PCL has
        // already flushed the prefetch (2 cycles in all, Table 15-2 note 3)
        // and chosen the PC; no further skip.
        macro_rules! skip_s {
            ($f:expr, $r:expr, $store:ident) => {{
                let r = $r;
                let before = now!();
                $store!($f, r);
                if now!() != before {
                    1
                } else {
                    skip_if!(r == 0)
                }
            }};
        }
        // The op at `$pc` in the current bank's copy.
        macro_rules! fetch {
            ($pc:expr) => {{
                let i: usize = $pc;
                // SAFETY: `code` holds BANK_STRIDE (0x4000) ops and `pc` is
                // at most 0x2001 (see the loop). (The bounds check this
                // skips costs 2 of the ~16 host instructions per emulated
                // instruction; benches/README.md.)
                debug_assert!(i < code.len());
                #[allow(unsafe_code)]
                unsafe {
                    *code.get_unchecked(i)
                }
            }};
        }
        // The GOTO of a fused pair (at `pc`) whose first instruction did
        // not skip: it runs in the same step when it starts inside the
        // window and nothing watches single instructions (an observer, a
        // breakpoint), counted as the instruction it is; a GOTO back to the
        // pair (a spin) evaluates `$spin`, the cycles of every turn that
        // starts inside the window, unless the counters count the turns.
        // Evaluates to the pair's cycles (1: the first instruction alone).
        macro_rules! fused_goto {
            ($spin:expr) => {{
                if O::ACTIVE || BRK || left < 2 {
                    1
                } else {
                    counters!(|p| p.count_fused(pc as u16));
                    let from = pc - 1;
                    pc = page!(fetch!(pc).k);
                    if !PROF && pc == from {
                        $spin
                    } else {
                        3
                    }
                }
            }};
        }
        // DECFSZ/INCFSZ f,F + GOTO (`ops::fuse`): the GOTO runs in the same
        // step when it starts inside the window and nothing watches single
        // instructions (an observer, a breakpoint on the GOTO); else the
        // counter instruction runs alone (`$step`: the counter's
        // `wrapping_sub` or `wrapping_add`). A GOTO back to the counter (a
        // spin loop; `$turns`: how many turns from a result on still give a
        // non-zero result) runs all its turns that start inside the window
        // at once, unless the counters count them (the counter is plain
        // storage: nothing else changes it before the window ends).
        // Evaluates to the cycles.
        macro_rules! counted_loop {
            ($k:expr, $step:ident, $turns:ident) => {{
                let r = ram!($k).$step(1);
                ram!($k) = r;
                if r == 0 {
                    std::hint::cold_path();
                    counters!(|p| p.extra(at!(), 1));
                    pc += 1;
                    2
                } else {
                    fused_goto!({
                        let n = spin_turns(left).min($turns(r));
                        ram!($k) = r.$step((n - 1) as u8);
                        3 * n
                    })
                }
            }};
        }
        // BTFSC/BTFSS on plain storage + GOTO (`ops::fuse`), run like a
        // counted loop: a GOTO back to the test (a flag poll) spins to the
        // end of the window, since nothing changes the bit before then.
        macro_rules! poll {
            ($skip:expr) => {{
                if $skip {
                    std::hint::cold_path();
                    counters!(|p| p.extra(at!(), 1));
                    pc += 1;
                    2
                } else {
                    fused_goto!(3 * spin_turns(left))
                }
            }};
        }
        macro_rules! to_w {
            ($f:expr, $v:expr) => {
                w = $v
            };
        }
        macro_rules! page {
            ($k:expr) => {
                (((((self.regs[PCLATH] as u16) & 0x18) << 8) | $k) & 0x1FFF) as usize
            };
        }

        // The address of the executing instruction (`pc` has moved on).
        macro_rules! at {
            () => {
                (pc.wrapping_sub(1) & 0x1FFF) as u16
            };
        }

        // `pc` is at most 0x2001: every jump masks it to 13 bits, and it
        // only runs past 0x1FFF by the increment after a fetch at 0x1FFF
        // and a skip, onto the wrap entries (`ops.rs`). The window is
        // tested at the end of each step, where the decrement has just set
        // the flags.
        if left > 0 {
            loop {
                if BRK && pc == self.break_pc as usize {
                    sync!();
                    self.ops = ops;
                    return true;
                }
                // Only where the interpreter did not just run the previous
                // instruction in sequence: after a jump, a skip, a block, an
                // SFR access or at the loop's entry.
                if JIT && pc != seq {
                    if let Some(blocks) = jit.as_deref_mut() {
                        // The translated block starting here in this bank
                        // (`jit/`), when the window holds its longest path.
                        let key = ((self.regs[ST] as usize & 0x60) << 9) + pc;
                        let mut e = blocks.entry(key);
                        if e & jit::BLOCK == 0 && e != jit::NEVER {
                            // (A block made now runs at once.)
                            let code = jit::Code {
                                ops: &ops,
                                words: &self.words,
                                rmap: &self.rmap,
                                wmap: &self.wmap,
                            };
                            e = blocks.count(key, e, code);
                        }
                        if e & jit::BLOCK != 0 {
                            let b = blocks.block(e);
                            if left >= b.max_cycles {
                                // SAFETY: a block of this program, which
                                // has not changed since it was compiled
                                // (`jit::Cache::clear`), given this chip;
                                // it touches only the fields `jit/codegen.rs`
                                // names, none of them borrowed here.
                                #[allow(unsafe_code)]
                                let r = unsafe { (b.run)(self, w as u32, z as u32, fx) };
                                let x = Exit::unpack(r);
                                (pc, w, z, fx) = (x.pc, x.w, x.z, x.fx);
                                left -= x.cycles;
                                code = copy_of(&ops, self.regs[ST]);
                                if left <= 0 {
                                    break;
                                }
                                if !x.side {
                                    continue;
                                }
                            }
                        }
                    }
                }
                let at = pc as u16;
                seq = pc + 1;
                let start = now!();
                let op = fetch!(pc);
                // Counted when it starts, in the context it runs in (a
                // debugger's mark and the wrap entry are no instructions:
                // their arms take the count back, off the common path).
                counters!(|p| {
                    p.count(at);
                    if marks && p.is_marked(at) {
                        p.marked(at, start)
                    }
                });
                let (f, k) = (op.f, op.k);
                pc += 1;
                match op.kind {
                    Kind::AddwfBW => cz_op!(B, W, k, |a| add(a, w)),
                    Kind::AddwfBF => cz_op!(B, F, k, |a| add(a, w)),
                    Kind::AddwfSW => cz_op!(S, W, k, |a| add(a, w)),
                    Kind::AddwfSF => cz_op!(S, F, k, |a| add(a, w)),
                    Kind::SubwfBW => cz_op!(B, W, k, |a| sub(a, w)),
                    Kind::SubwfBF => cz_op!(B, F, k, |a| sub(a, w)),
                    Kind::SubwfSW => cz_op!(S, W, k, |a| sub(a, w)),
                    Kind::SubwfSF => cz_op!(S, F, k, |a| sub(a, w)),
                    Kind::AndwfBW => z_op!(B, W, k, |a| a & w),
                    Kind::AndwfBF => z_op!(B, F, k, |a| a & w),
                    Kind::AndwfSW => z_op!(S, W, k, |a| a & w),
                    Kind::AndwfSF => z_op!(S, F, k, |a| a & w),
                    Kind::IorwfBW => z_op!(B, W, k, |a| a | w),
                    Kind::IorwfBF => z_op!(B, F, k, |a| a | w),
                    Kind::IorwfSW => z_op!(S, W, k, |a| a | w),
                    Kind::IorwfSF => z_op!(S, F, k, |a| a | w),
                    Kind::XorwfBW => z_op!(B, W, k, |a| a ^ w),
                    Kind::XorwfBF => z_op!(B, F, k, |a| a ^ w),
                    Kind::XorwfSW => z_op!(S, W, k, |a| a ^ w),
                    Kind::XorwfSF => z_op!(S, F, k, |a| a ^ w),
                    Kind::ComfBW => z_op!(B, W, k, |a| !a),
                    Kind::ComfBF => z_op!(B, F, k, |a| !a),
                    Kind::ComfSW => z_op!(S, W, k, |a| !a),
                    Kind::ComfSF => z_op!(S, F, k, |a| !a),
                    Kind::DecfBW => z_op!(B, W, k, |a| a.wrapping_sub(1)),
                    Kind::DecfBF => z_op!(B, F, k, |a| a.wrapping_sub(1)),
                    Kind::DecfSW => z_op!(S, W, k, |a| a.wrapping_sub(1)),
                    Kind::DecfSF => z_op!(S, F, k, |a| a.wrapping_sub(1)),
                    Kind::IncfBW => z_op!(B, W, k, |a| a.wrapping_add(1)),
                    Kind::IncfBF => z_op!(B, F, k, |a| a.wrapping_add(1)),
                    Kind::IncfSW => z_op!(S, W, k, |a| a.wrapping_add(1)),
                    Kind::IncfSF => z_op!(S, F, k, |a| a.wrapping_add(1)),
                    Kind::MovfBW => z_op!(B, W, k, |a| a),
                    Kind::MovfBF => z_op!(B, F, k, |a| a),
                    Kind::MovfSW => z_op!(S, W, k, |a| a),
                    Kind::MovfSF => z_op!(S, F, k, |a| a),
                    Kind::RlfBW => c_op!(B, W, k, |a| rlf(a, fx)),
                    Kind::RlfBF => c_op!(B, F, k, |a| rlf(a, fx)),
                    Kind::RlfSW => c_op!(S, W, k, |a| rlf(a, fx)),
                    Kind::RlfSF => c_op!(S, F, k, |a| rlf(a, fx)),
                    Kind::RrfBW => c_op!(B, W, k, |a| rrf(a, fx)),
                    Kind::RrfBF => c_op!(B, F, k, |a| rrf(a, fx)),
                    Kind::RrfSW => c_op!(S, W, k, |a| rrf(a, fx)),
                    Kind::RrfSF => c_op!(S, F, k, |a| rrf(a, fx)),
                    Kind::SwapfBW => {
                        w = ram!(k).rotate_left(4);
                        left -= 1;
                    }
                    Kind::SwapfBF => {
                        ram!(k) = ram!(k).rotate_left(4);
                        left -= 1;
                    }
                    Kind::SwapfSW => {
                        w = rd!(k).rotate_left(4);
                        left -= 1;
                    }
                    Kind::SwapfSF => {
                        let r = rd!(k).rotate_left(4);
                        wr!(k, r);
                        left -= 1;
                    }
                    Kind::DecfszBW => {
                        w = ram!(k).wrapping_sub(1);
                        left -= skip_if!(w == 0);
                    }
                    Kind::DecfszBF => {
                        ram!(k) = ram!(k).wrapping_sub(1);
                        left -= skip_if!(ram!(k) == 0);
                    }
                    Kind::DecfszGoto => left -= counted_loop!(k, wrapping_sub, turns_down),
                    Kind::IncfszGoto => left -= counted_loop!(k, wrapping_add, turns_up),
                    Kind::DecfszSW => left -= skip_s!(k, rd!(k).wrapping_sub(1), to_w),
                    Kind::DecfszSF => left -= skip_s!(k, rd!(k).wrapping_sub(1), wr),
                    Kind::IncfszBW => {
                        w = ram!(k).wrapping_add(1);
                        left -= skip_if!(w == 0);
                    }
                    Kind::IncfszBF => {
                        ram!(k) = ram!(k).wrapping_add(1);
                        left -= skip_if!(ram!(k) == 0);
                    }
                    Kind::IncfszSW => left -= skip_s!(k, rd!(k).wrapping_add(1), to_w),
                    Kind::IncfszSF => left -= skip_s!(k, rd!(k).wrapping_add(1), wr),
                    Kind::MovwfB => {
                        ram!(k) = w;
                        left -= 1;
                    }
                    Kind::MovwfS => {
                        wr!(k, w);
                        left -= 1;
                    }
                    Kind::ClrfB => {
                        ram!(k) = 0;
                        z = 0;
                        left -= 1;
                    }
                    Kind::ClrfS => {
                        wr_flagged!(k, 0);
                        z = 0;
                        left -= 1;
                    }
                    Kind::BcfB => {
                        ram!(k) &= !(f);
                        left -= 1;
                    }
                    Kind::BcfS => {
                        let r = rd!(k) & !(f);
                        wr!(k, r);
                        left -= 1;
                    }
                    Kind::BsfB => {
                        ram!(k) |= f;
                        left -= 1;
                    }
                    Kind::BsfS => {
                        let r = rd!(k) | f;
                        wr!(k, r);
                        left -= 1;
                    }
                    Kind::BtfscB => left -= skip_if!(ram!(k) & f == 0),
                    Kind::BtfscS => left -= skip_if!(rd!(k) & f == 0),
                    Kind::BtfssB => left -= skip_if!(ram!(k) & f != 0),
                    Kind::BtfssS => left -= skip_if!(rd!(k) & f != 0),
                    Kind::BtfscGoto => left -= poll!(ram!(k) & f == 0),
                    Kind::BtfssGoto => left -= poll!(ram!(k) & f != 0),
                    Kind::BcfStatusBank => {
                        self.regs[ST] &= !(f);
                        code = copy_of(&ops, self.regs[ST]);
                        left -= 1;
                    }
                    Kind::BsfStatusBank => {
                        self.regs[ST] |= f;
                        code = copy_of(&ops, self.regs[ST]);
                        left -= 1;
                    }
                    Kind::ClrC => {
                        fx &= !0x100;
                        left -= 1;
                    }
                    Kind::SetC => {
                        fx |= 0x100;
                        left -= 1;
                    }
                    Kind::ClrZ => {
                        z = 1;
                        left -= 1;
                    }
                    Kind::SetZ => {
                        z = 0;
                        left -= 1;
                    }
                    Kind::BtfscC => left -= skip_on_flag!(fx & 0x100 == 0),
                    Kind::BtfssC => left -= skip_on_flag!(fx & 0x100 != 0),
                    Kind::BtfscZ => left -= skip_on_flag!(z != 0),
                    Kind::BtfssZ => left -= skip_on_flag!(z == 0),
                    Kind::Movlw => {
                        w = f;
                        left -= 1;
                    }
                    Kind::Addlw => {
                        (w, fx) = add(f, w);
                        z = w;
                        left -= 1;
                    }
                    Kind::Sublw => {
                        (w, fx) = sub(f, w);
                        z = w;
                        left -= 1;
                    }
                    Kind::Andlw => {
                        w &= f;
                        z = w;
                        left -= 1;
                    }
                    Kind::Iorlw => {
                        w |= f;
                        z = w;
                        left -= 1;
                    }
                    Kind::Xorlw => {
                        w ^= f;
                        z = w;
                        left -= 1;
                    }
                    Kind::Retlw => {
                        w = f;
                        pc = (self.pop(now!(), at!()) & 0x1FFF) as usize;
                        counters!(|p| p.ret(now!() + 2));
                        left -= 2;
                    }
                    Kind::Call => {
                        self.push((pc & 0x1FFF) as u16, now!(), at!());
                        pc = page!(k);
                        counters!(|p| p.call(at, pc as u16, now!() + 2, self.depth));
                        left -= 2;
                    }
                    Kind::Goto => {
                        pc = page!(k);
                        left -= 2;
                    }
                    Kind::Return => {
                        pc = (self.pop(now!(), at!()) & 0x1FFF) as usize;
                        counters!(|p| p.ret(now!() + 2));
                        left -= 2;
                    }
                    Kind::Retfie => {
                        pc = (self.pop(now!(), at!()) & 0x1FFF) as usize;
                        counters!(|p| p.ret(now!() + 2));
                        self.regs[addr::INTCON as usize] |= intcon::GIE;
                        sync!();
                        let start = self.cycle;
                        self.retfie_check(start);
                        // GIE is set at the end of RETFIE's second cycle.
                        self.update_irq(start + 1);
                        resync!();
                        left -= 2;
                    }
                    Kind::Clrw => {
                        w = 0;
                        z = 0;
                        left -= 1;
                    }
                    Kind::Nop => left -= 1,
                    Kind::Clrwdt => {
                        sync!();
                        self.clrwdt();
                        resync!();
                        left -= 1;
                    }
                    Kind::Sleep => {
                        sync!();
                        self.sleep();
                        resync!();
                        left -= 1;
                    }
                    Kind::Option => {
                        sync!();
                        self.write(addr::OPTION_REG, w);
                        resync!();
                        left -= 1;
                    }
                    Kind::Tris => {
                        sync!();
                        self.write(0x80 | f as u16, w);
                        resync!();
                        left -= 1;
                    }
                    Kind::Wrap => {
                        counters!(|p| p.uncount(at));
                        pc = k as usize;
                        continue;
                    }
                    Kind::Break => {
                        // A debugger's mark (`debug.rs`): stop before it.
                        counters!(|p| p.uncount(at));
                        pc = at as usize;
                        sync!();
                        self.ops = ops;
                        return true;
                    }
                }
                // (A PCL write has already added its extra cycle.)
                if O::ACTIVE {
                    let before = now!();
                    sync!();
                    self.ops = ops;
                    if self.next_event < self.cycle {
                        self.service_due_events();
                    }
                    let op = self.words[at as usize];
                    obs.step(
                        self,
                        Step::Insn {
                            cycle: start,
                            pc: at,
                            op,
                        },
                    );
                    ops = std::mem::take(&mut self.ops);
                    resync!();
                    // A core stall serviced there is the instruction's, as
                    // on the slow path (`mcu/schedule.rs`).
                    if PROF {
                        let stalled = now!().wrapping_sub(before);
                        if stalled != 0 {
                            counters!(|p| p.extra(at, stalled));
                        }
                    }
                }
                if left <= 0 {
                    break;
                }
            }
        }
        sync!();
        self.ops = ops;
        false
    }
}

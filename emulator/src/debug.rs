//! The debugger's marks on the chip: breakpoints and watchpoints that cost
//! nothing until they are hit.
//!
//! # Breakpoints
//! A breakpoint replaces the word's op in the four bank copies of the
//! predecoded program (`ops.rs`) by [`Kind::Break`]; the hot loop stops when
//! it fetches one, before the instruction, exactly as it stops at the end of
//! its event window. A counted loop whose GOTO is marked is unfused, so the
//! pair runs singly there. Removing the mark predecodes the word again. An
//! unmarked word runs exactly as without a debugger: no per-instruction
//! test.
//!
//! # Watchpoints
//! A watched general purpose register has its read and/or write slot in the
//! data-memory maps flagged [`WATCHED`] (on top of the `SPECIAL` bit), and the
//! program is predecoded again, so every instruction that reaches it
//! (directly, in any bank it is mapped in, or through INDF) takes the SFR
//! path, which stores the value as the plain path would and records the hit.
//! The hit sets a stop that the slow path reports as
//! [`StopReason::Watchpoint`] after the instruction completes. Only
//! general purpose RAM (common RAM included) can be watched: SFRs have side
//! effects of their own on that path.
//!
//! # Snapshots
//! [`Mcu::take_program`] / [`Mcu::put_program`] move the predecoded program
//! (about 400 KiB) out of the chip so that a debugger can clone the rest
//! cheaply (program memory itself is shared between copies until flash is
//! written); [`Mcu::rebuild_program`] predecodes a copy that has none.
//!
//! [`StopReason::Watchpoint`]: crate::StopReason::Watchpoint

use crate::mcu::{slot_maps_for, Mcu, SPECIAL};
use crate::ops::{self, fuse, predecode_all, Kind, Maps, Op, BANK_STRIDE};
use crate::sfr::Location;

/// Bit 14 of a map slot: a watched register (the slot's low 9 bits are its
/// storage).
pub(crate) const WATCHED: u16 = 0x4000;

/// The storage slot of a map entry without its watch flag.
#[inline(always)]
pub(crate) fn unwatched(slot: u16) -> u16 {
    if slot & WATCHED != 0 {
        slot & 0x1FF
    } else {
        slot
    }
}

/// Which accesses a watchpoint reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum WatchKind {
    /// Instruction reads.
    Read,
    /// Instruction writes.
    Write,
    /// Both.
    Access,
}

/// A watchpoint: a general purpose register (any of its addresses), which
/// accesses stop, and an optional value the read or written byte must equal.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct WatchMark {
    /// A data address (0x000-0x1FF) of general purpose RAM.
    pub addr: u16,
    /// The accesses that stop.
    pub kind: WatchKind,
    /// Stop only when the byte read or written equals this.
    pub equals: Option<u8>,
}

/// What stopped the chip at a watchpoint: the first watched access of the
/// instruction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct WatchHit {
    /// The storage address (canonical data address) accessed.
    pub addr: u16,
    /// True for a write.
    pub write: bool,
    /// The byte read or written.
    pub value: u8,
    /// The register's value before a write (the value, for a read).
    pub old: u8,
    /// The cycle the instruction started in.
    pub cycle: u64,
}

/// The chip's debugger marks.
#[derive(Clone, Debug, Default)]
pub(crate) struct Marks {
    /// Program addresses marked with [`Kind::Break`], sorted.
    breaks: Vec<u16>,
    /// Watchpoints by storage slot.
    watches: Vec<(u16, WatchMark)>,
    /// A watched access happened: stop after the instruction.
    pub(crate) watch_stop: bool,
    hit: Option<WatchHit>,
}

/// The predecoded program moved out of a chip ([`Mcu::take_program`]).
#[derive(Debug)]
pub struct Predecoded(Box<[Op]>);

impl Mcu {
    /// Mark exactly these program addresses as breakpoints (replacing the
    /// previous set): [`Mcu::run_until`] returns
    /// [`crate::StopReason::Breakpoint`] before executing a marked word,
    /// also when it starts there (step over it by removing its mark first).
    /// Independent of [`Mcu::set_breakpoint`].
    pub fn set_break_marks(&mut self, addrs: &[u16]) {
        let mut new: Vec<u16> = addrs.iter().map(|a| a & 0x1FFF).collect();
        new.sort_unstable();
        new.dedup();
        let old = std::mem::take(&mut self.marks.breaks);
        for a in old.iter().filter(|a| new.binary_search(a).is_err()) {
            let w = self.words[*a as usize];
            self.rewrite_program_unmarked(*a as usize, &[w]);
        }
        self.marks.breaks = new;
        self.apply_break_marks();
    }

    /// The program addresses marked as breakpoints.
    pub fn break_marks(&self) -> &[u16] {
        &self.marks.breaks
    }

    /// Watch exactly these registers (replacing the previous set). Errors
    /// name the first address that is not general purpose RAM.
    pub fn set_watches(&mut self, marks: &[WatchMark]) -> Result<(), u16> {
        let mut watches = Vec::new();
        for m in marks {
            match self.options.part.locate(m.addr & 0x1FF) {
                Location::Gpr(slot) => watches.push((slot, *m)),
                _ => return Err(m.addr),
            }
        }
        let (mut rmap, mut wmap) = slot_maps_for(self.options.part);
        for a in 0..512 {
            for (slot, m) in &watches {
                if rmap[a] == *slot && matches!(m.kind, WatchKind::Read | WatchKind::Access) {
                    rmap[a] = SPECIAL | WATCHED | slot;
                }
                if wmap[a] == *slot && matches!(m.kind, WatchKind::Write | WatchKind::Access) {
                    wmap[a] = SPECIAL | WATCHED | slot;
                }
            }
        }
        self.rmap = rmap;
        self.wmap = wmap;
        self.marks.watches = watches;
        self.rebuild_program();
        Ok(())
    }

    /// The watchpoints set.
    pub fn watches(&self) -> Vec<WatchMark> {
        self.marks.watches.iter().map(|(_, m)| *m).collect()
    }

    /// The watched access that stopped the chip, if any (taken once).
    pub fn take_watch_hit(&mut self) -> Option<WatchHit> {
        self.marks.hit.take()
    }

    /// Move the predecoded program out (the chip cannot run until
    /// [`Mcu::put_program`] or [`Mcu::rebuild_program`]); a clone made
    /// meanwhile is small.
    pub fn take_program(&mut self) -> Predecoded {
        Predecoded(std::mem::take(&mut self.ops))
    }

    /// Put back what [`Mcu::take_program`] took.
    pub fn put_program(&mut self, p: Predecoded) {
        self.jit.clear();
        self.ops = p.0;
    }

    /// Predecode the program again from program memory, the maps and the
    /// marks (for a copy made without it).
    pub fn rebuild_program(&mut self) {
        let maps = Maps {
            read: &self.rmap,
            write: &self.wmap,
        };
        self.jit.clear();
        self.ops = predecode_all(&self.words, &maps);
        self.apply_break_marks();
    }

    /// Predecode `words` written at `base` (flash self-programming), keeping
    /// the breakpoint marks there.
    pub(crate) fn rewrite_program(&mut self, base: usize, words: &[u16]) {
        if let Some(p) = self.prof.as_deref_mut() {
            for (i, &w) in words.iter().enumerate() {
                p.rewrite(base + i, w);
            }
        }
        self.rewrite_program_unmarked(base, words);
        if self
            .marks
            .breaks
            .iter()
            .any(|&a| (a as usize) >= base && (a as usize) < base + words.len())
        {
            self.apply_break_marks();
        }
    }

    fn rewrite_program_unmarked(&mut self, base: usize, words: &[u16]) {
        let maps = Maps {
            read: &self.rmap,
            write: &self.wmap,
        };
        self.jit.clear();
        ops::rewrite_words(&mut self.ops, base, words, &maps);
    }

    fn apply_break_marks(&mut self) {
        self.jit.clear();
        for bank in 0..4 {
            for &a in &self.marks.breaks {
                let i = ops::index(bank, a as usize);
                self.ops[i] = Op::new(Kind::Break, 0, 0);
                if a > 0 {
                    // Unfuse a counted loop whose GOTO this is.
                    fuse(&mut self.ops[i - 1..]);
                }
            }
        }
        debug_assert_eq!(self.ops.len(), 4 * BANK_STRIDE);
    }

    fn watch_check(&mut self, slot: u16, write: bool, value: u8, old: u8) {
        let slot = slot & 0x1FF;
        let hit = self.marks.watches.iter().any(|(s, m)| {
            *s == slot
                && match m.kind {
                    WatchKind::Read => !write,
                    WatchKind::Write => write,
                    WatchKind::Access => true,
                }
                && m.equals.is_none_or(|e| e == value)
        });
        if hit && self.marks.hit.is_none() {
            self.marks.hit = Some(WatchHit {
                addr: slot,
                write,
                value,
                old,
                cycle: self.cycle,
            });
            self.marks.watch_stop = true;
            self.next_event = self.cycle;
        }
    }

    /// An instruction's read of a watched register.
    #[cold]
    pub(crate) fn watched_read(&mut self, slot: u16) -> u8 {
        let v = self.regs[(slot & 0x1FF) as usize];
        self.watch_check(slot, false, v, v);
        v
    }

    /// An instruction's write of a watched register.
    #[cold]
    pub(crate) fn watched_write(&mut self, slot: u16, v: u8) {
        let i = (slot & 0x1FF) as usize;
        let old = self.regs[i];
        self.regs[i] = v;
        self.watch_check(slot, true, v, old);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::image::Image;
    use crate::isa::{encode, Dest, Insn};
    use crate::{McuOptions, StopReason};

    /// 0: MOVLW 3 / 1: MOVWF 0x20 / 2: DECFSZ 0x20,F / 3: GOTO 2 /
    /// 4: MOVLW 0xA0 / 5: MOVWF FSR / 6: INCF INDF,F / 7: GOTO 0
    fn chip() -> Mcu {
        let mut image = Image::default();
        let prog = [
            Insn::Movlw { k: 3 },
            Insn::Movwf { f: 0x20 },
            Insn::Decfsz {
                f: 0x20,
                d: Dest::F,
            },
            Insn::Goto { k: 2 },
            Insn::Movlw { k: 0xA0 },
            Insn::Movwf { f: 0x04 },
            Insn::Incf {
                f: 0x00,
                d: Dest::F,
            },
            Insn::Goto { k: 0 },
        ];
        for (a, i) in prog.iter().enumerate() {
            image.program[a] = Some(encode(*i));
        }
        Mcu::new(&image, McuOptions::default())
    }

    #[test]
    fn a_marked_goto_of_a_counted_loop_stops_every_turn() {
        let mut m = chip();
        m.set_break_marks(&[3]);
        let mut stops = Vec::new();
        for _ in 0..3 {
            assert_eq!(m.run_until(1000), StopReason::Breakpoint(3));
            stops.push(m.cycle());
            // Step over the mark.
            m.set_break_marks(&[]);
            m.run_until(m.cycle() + 1);
            m.set_break_marks(&[3]);
        }
        // MOVLW, MOVWF, DECFSZ (3 cycles); GOTO + DECFSZ (3 per turn); the
        // skip, the tail and the next pass (12 more).
        assert_eq!(stops, [3, 6, 18]);
        // Unmarked, the program runs as if never marked.
        let mut a = chip();
        let mut b = chip();
        b.set_break_marks(&[3, 6]);
        b.set_break_marks(&[]);
        a.run_until(5000);
        b.run_until(5000);
        assert_eq!(
            (a.cycle(), a.pc(), a.peek(0xA0)),
            (b.cycle(), b.pc(), b.peek(0xA0))
        );
    }

    #[test]
    fn watches_see_indirect_writes_and_conditions() {
        let mut m = chip();
        m.set_watches(&[WatchMark {
            addr: 0xA0,
            kind: WatchKind::Write,
            equals: Some(2),
        }])
        .unwrap();
        assert_eq!(m.run_until(5000), StopReason::Watchpoint);
        let hit = m.take_watch_hit().unwrap();
        assert_eq!(
            (hit.addr, hit.write, hit.value, hit.old),
            (0xA0, true, 2, 1)
        );
        // Stopped after the INCF INDF,F of the second turn.
        assert_eq!(m.pc(), 7);
        assert_eq!(m.peek(0xA0), 2);
        // Watching a register that is not RAM is refused.
        assert_eq!(
            m.set_watches(&[WatchMark {
                addr: 0x01,
                kind: WatchKind::Read,
                equals: None
            }]),
            Err(0x01)
        );
        // A watched run ends in the state of an unwatched one.
        let mut a = chip();
        a.run_until(m.cycle());
        assert_eq!(
            (a.cycle(), a.pc(), a.peek(0x20), a.peek(0xA0)),
            (m.cycle(), m.pc(), m.peek(0x20), m.peek(0xA0))
        );
    }

    #[test]
    fn a_copy_without_its_program_rebuilds_it() {
        let mut m = chip();
        m.set_break_marks(&[6]);
        m.run_until(1000);
        let p = m.take_program();
        let mut copy = m.clone();
        m.put_program(p);
        copy.rebuild_program();
        assert_eq!(copy.break_marks(), [6]);
        m.set_break_marks(&[]);
        copy.set_break_marks(&[]);
        m.run_until(4000);
        copy.run_until(4000);
        assert_eq!(
            (m.cycle(), m.pc(), m.peek(0xA0)),
            (copy.cycle(), copy.pc(), copy.peek(0xA0))
        );
    }
}

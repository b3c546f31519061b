//! Running: [`Mcu::run_until`], the slow path taken between runs of the hot
//! loop (`exec.rs`), and the peripheral events scheduled by cycle.

use super::{intcon, Mcu, NoObserver, Observer, Step, StopReason};
use crate::periph::{Event, EVENT_COUNT};
use crate::sfr::addr;

impl Mcu {
    /// Forget what only the last [`Mcu::run_until`] left behind: its
    /// limit, the next-event cache, which every run recomputes, and the
    /// schedule's change count (meaningful only within one
    /// `service_due_events`). Two chips in the same state are then equal
    /// field by field (the debugger's machine fingerprint compares their
    /// rendering).
    pub fn forget_run_limit(&mut self) {
        self.limit = 0;
        self.next_event = 0;
        self.sched_gen = 0;
    }

    /// Run until the cycle counter reaches `limit` (see the module doc).
    pub fn run_until(&mut self, limit: u64) -> StopReason {
        self.run_until_with(limit, &mut NoObserver)
    }

    /// [`Mcu::run_until`] with an observer that sees every step.
    pub fn run_until_with<O: Observer>(&mut self, limit: u64, obs: &mut O) -> StopReason {
        self.limit = limit;
        self.next_event = self.next_event.min(limit);
        self.recompute_next_event();
        if self.asleep {
            // Re-entered while asleep: the hot loop must not run instructions.
            self.next_event = self.cycle;
        }
        if !O::ACTIVE && self.break_pc == u16::MAX && self.prof.is_none() && self.jit.wanted() {
            if let Some(stop) = self.run_translated(obs) {
                return stop;
            }
        }
        loop {
            if self.cycle >= self.next_event {
                if let Some(stop) = self.slow_path(obs) {
                    return stop;
                }
                continue;
            }
            let at_breakpoint = match (self.break_pc == u16::MAX, self.prof.is_some()) {
                (true, false) => self.run_fast::<O, false, false, false>(obs, None),
                (false, false) => self.run_fast::<O, true, false, false>(obs, None),
                (_, true) => self.run_counted(obs),
            };
            if at_breakpoint {
                return StopReason::Breakpoint(self.pc);
            }
        }
    }

    /// [`Mcu::run_fast`] with the counters (`profile.rs`), out of line so
    /// that the loop without them keeps its code and register allocation.
    #[inline(never)]
    fn run_counted<O: Observer>(&mut self, obs: &mut O) -> bool {
        if self.break_pc == u16::MAX {
            self.run_fast::<O, false, true, false>(obs, None)
        } else {
            self.run_fast::<O, true, true, false>(obs, None)
        }
    }

    /// The loop of [`Mcu::run_until_with`] with the hot loop entering the
    /// translated blocks (`jit/`), out of line like [`Mcu::run_counted`].
    /// The blocks are taken out of the chip for the whole run and go back
    /// unless the program changed meanwhile; when a slow path changes it (a
    /// flash self-write), the run goes on with new ones. `None` when the
    /// host has no translator: the caller runs the interpreter.
    #[inline(never)]
    fn run_translated<O: Observer>(&mut self, obs: &mut O) -> Option<StopReason> {
        let mut generation = self.jit.generation;
        let mut blocks = self.jit.take()?;
        let stop = loop {
            if self.cycle >= self.next_event {
                if let Some(stop) = self.slow_path(obs) {
                    break stop;
                }
                if self.jit.generation != generation {
                    generation = self.jit.generation;
                    blocks = self.jit.take()?;
                }
                continue;
            }
            if self.run_fast::<O, false, false, true>(obs, Some(&mut blocks)) {
                break StopReason::Breakpoint(self.pc);
            }
        };
        if self.jit.generation == generation {
            self.jit.blocks = Some(blocks);
        }
        Some(stop)
    }

    /// Everything that is not an ordinary instruction: due peripheral
    /// events, pin stops, the limit, interrupts and SLEEP.
    #[cold]
    fn slow_path<O: Observer>(&mut self, obs: &mut O) -> Option<StopReason> {
        let before = self.cycle;
        // The earliest deadline left; kept up to date by whatever below
        // may schedule before the final recomputation.
        let mut earliest = self.service_due_events();
        if self.cycle != before {
            // A program-memory access stalled the core (`ee_stall`).
            let at = self.pc.wrapping_sub(3) & 0x1FFF;
            if let Some(p) = self.prof.as_deref_mut() {
                p.extra(at, self.cycle - before);
            }
        }
        if self.pin_stop || self.cycle >= self.lazy_stop {
            self.pin_stop = false;
            self.lazy_stop = u64::MAX;
            self.recompute_next_event();
            return Some(StopReason::PinChange);
        }
        if self.cycle >= self.irq_at {
            if self.asleep {
                // Woken by an interrupt: execution resumes after SLEEP; with
                // GIE set the instruction after SLEEP runs first.
                self.wake();
                earliest = self.earliest_deadline().1;
            } else {
                // The acknowledge ends two cycles after the request is due:
                // when a 2-cycle instruction straddled that cycle, its second
                // (flush) cycle served as the first dummy cycle, and the
                // latency is the same as after a 1-cycle instruction
                // (DS39582 §14.11, DIVERGENCES.md).
                let vector_at = self.irq_at + 2;
                self.irq_at = u64::MAX;
                let ret = self.pc;
                let start = self.cycle;
                self.push(ret, start, ret);
                self.regs[addr::INTCON as usize] &= !intcon::GIE;
                self.isr_entry = Some((
                    self.w,
                    self.regs[addr::STATUS as usize],
                    self.regs[addr::PCLATH as usize],
                ));
                self.pc = 0x0004;
                self.cycle = vector_at.max(start + 1);
                let (cycle, depth) = (self.cycle, self.depth);
                if let Some(p) = self.prof.as_deref_mut() {
                    p.interrupt(start, cycle, depth);
                }
                obs.step(self, Step::Interrupt { cycle: start, ret });
                // The acknowledge changed no deadline (the observer sees
                // the chip read-only).
                self.set_next_event(earliest);
                return None;
            }
        }
        if self.marks.watch_stop {
            self.marks.watch_stop = false;
            self.recompute_next_event();
            return Some(StopReason::Watchpoint);
        }
        if self.cycle >= self.limit {
            self.recompute_next_event();
            return Some(StopReason::CycleLimit);
        }
        if self.asleep {
            self.recompute_next_event();
            // periph/wdt.rs: WDT, enabled inputs, events of enabled sources.
            let wake_possible = self.irq_at != u64::MAX || self.periph_wake_possible();
            if !wake_possible {
                return Some(StopReason::SleepForever);
            }
            // Sleep to the next event; an observer sees every cycle as a
            // `Step::Sleep`. The whole way, observed or not: the loop in
            // `run_until_with` runs instructions whenever the cycle is
            // below `next_event`, so stopping short would wake the core.
            let (at, asleep_from) = (self.pc.wrapping_sub(1) & 0x1FFF, self.cycle);
            if O::ACTIVE {
                while self.cycle < self.next_event {
                    let c = self.cycle;
                    self.cycle += 1;
                    obs.step(
                        self,
                        Step::Sleep {
                            cycle: c,
                            pc: self.pc,
                        },
                    );
                }
            } else {
                self.cycle = self.cycle.max(self.next_event);
            }
            if let Some(p) = self.prof.as_deref_mut() {
                p.extra(at, self.cycle - asleep_from);
            }
            return None;
        }
        self.set_next_event(earliest);
        None
    }

    /// Recompute `next_event` from the limit, the interrupt request, the
    /// events and the pin and watch stops.
    pub(crate) fn recompute_next_event(&mut self) {
        self.set_next_event(self.earliest_deadline().1);
    }

    /// [`Mcu::recompute_next_event`] with the earliest deadline known.
    #[inline(always)]
    fn set_next_event(&mut self, earliest: u64) {
        let mut n = self.limit.min(self.irq_at);
        n = n.min(earliest);
        n = n.min(self.lazy_stop);
        if self.pin_stop || self.marks.watch_stop {
            n = self.cycle;
        }
        self.next_event = n;
    }

    /// The earliest scheduled event `(index, cycle)`: the lowest index
    /// among equal cycles; `(0, u64::MAX)` when none is.
    #[inline(always)]
    fn earliest_deadline(&self) -> (usize, u64) {
        const _: () = assert!(EVENT_COUNT <= 32, "one bit of `armed` per event");
        debug_assert!(
            (0..EVENT_COUNT).all(|e| self.armed & (1 << e) != 0 || self.deadlines[e] == u64::MAX)
        );
        let (mut i, mut at) = (0, u64::MAX);
        let mut armed = self.armed;
        while armed != 0 {
            let j = armed.trailing_zeros() as usize;
            armed &= armed - 1;
            let d = self.deadlines[j];
            if d < at {
                (i, at) = (j, d);
            }
        }
        (i, at)
    }

    /// Schedule `event` at `cycle` (replacing an earlier schedule).
    pub(crate) fn schedule(&mut self, event: Event, cycle: u64) {
        self.deadlines[event as usize] = cycle;
        self.armed |= 1 << event as u32;
        self.sched_gen = self.sched_gen.wrapping_add(1);
        if cycle < self.next_event {
            self.next_event = cycle;
        }
    }

    /// Cancel `event`.
    pub(crate) fn cancel(&mut self, event: Event) {
        self.deadlines[event as usize] = u64::MAX;
        self.armed &= !(1 << event as u32);
        self.sched_gen = self.sched_gen.wrapping_add(1);
    }

    /// The earliest scheduled event `(index, cycle)` as
    /// [`Mcu::earliest_deadline`] finds it, and the earliest cycle among
    /// the others (`u64::MAX` when there is none; the same cycle when
    /// another event is due with it).
    #[inline(always)]
    fn two_earliest_deadlines(&self) -> (usize, u64, u64) {
        let (mut i, mut at, mut next) = (0, u64::MAX, u64::MAX);
        let mut armed = self.armed;
        while armed != 0 {
            let j = armed.trailing_zeros() as usize;
            armed &= armed - 1;
            let d = self.deadlines[j];
            if d < at {
                (i, next, at) = (j, at, d);
            } else {
                next = next.min(d);
            }
        }
        (i, at, next)
    }

    /// Service every event due at the current cycle, earliest first (the
    /// lowest index among equal cycles); an event's handler may schedule
    /// another, due at once. Returns the earliest deadline left (after now).
    ///
    /// One scan of the armed events finds the earliest and the next
    /// deadline; when the handler neither scheduled nor cancelled anything
    /// (`sched_gen` unchanged) the next one is the earliest left, without a
    /// second scan.
    #[inline(always)]
    pub(crate) fn service_due_events(&mut self) -> u64 {
        let (mut i, mut at, mut next) = self.two_earliest_deadlines();
        while at <= self.cycle {
            self.deadlines[i] = u64::MAX;
            self.armed &= !(1 << i);
            let gen = self.sched_gen;
            self.service_event(Event::ALL[i], at);
            if self.sched_gen == gen && next > self.cycle {
                return next;
            }
            (i, at, next) = self.two_earliest_deadlines();
        }
        at
    }
}

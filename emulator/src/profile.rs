//! Run-time counters for code coverage, cycle profiles and budgets: a cost
//! cell per program word, kept by the hot loop itself (`exec.rs`) when a
//! [`Profile`] is attached to the chip ([`crate::Mcu::enable_profile`]).
//! Without one the loop is the same code as before (a const generic turns
//! the counting off), so an unprofiled run pays nothing.
//!
//! # What is counted
//! - Every executed instruction adds 1 to its word's `count` and its cycles
//!   (1 or 2; 2 for a skip that skipped, 3 for a PCL write's extra cycle
//!   included) to `cycles`, in the plane of the routine *context* it ran in
//!   (see below). A fused DECFSZ/INCFSZ/BTFSC/BTFSS + GOTO (`ops.rs`) counts as the two
//!   instructions it is. Time the core spends asleep is added to the SLEEP
//!   word's `cycles` (not its `count`); so is a program-memory access's
//!   core stall to the BSF that started it.
//! - For a skip instruction (BTFSC, BTFSS, DECFSZ, INCFSZ) that does not
//!   write PCL, `cycles - count` is the number of times it skipped: a skip
//!   costs exactly one cycle more than a fall-through.
//! - A context is a routine entered by CALL (keyed by its entry address),
//!   the interrupt handler entered by the interrupt (entry 0x0004), or the
//!   reset root (entry 0x0000, also after a WDT or MCLR reset). A shadow
//!   call stack follows CALL, RETURN, RETLW, RETFIE and the interrupt
//!   acknowledge; it holds at most 8 frames like the hardware stack (a 9th
//!   push drops the oldest frame; a return with no frame stays in the
//!   current context). A word executed in two contexts (a shared tail
//!   reached by GOTO) has a cell in each.
//! - Each completed call (a return that pops its frame) records its cycles
//!   from its first instruction's start to the end of its return
//!   instruction, with and without the cycles spent in interrupts meanwhile
//!   (acknowledge and handler), per context ([`RoutineStats`]) and per call
//!   site ([`EdgeCost`]).
//! - The interrupt acknowledges' cycles (1 or 2 each) belong to no word:
//!   [`Profile::ack_cycles`].
//! - Interrupt latency: for every interrupt source (a flag with its enable
//!   bits set), the cycles from the moment the request became visible to
//!   the first instruction of the handler that followed it, worst over the
//!   run ([`Profile::worst_latency`]).
//! - Spans ([`Profile::add_span`]): the cycles from the start of the
//!   instruction at `from` to the start of the next instruction at `to`.
//!
//! Counters are `u64`: they do not wrap in any run the emulator can make.
//!
//! # How it is kept cheap
//! The hot loop adds only the execution (`count`) of each instruction. A
//! word's cycles are `count × base + extra`, where `base` is the word's
//! cycle count without a skip (1, or 2 for GOTO, CALL, RETURN, RETLW and
//! RETFIE; [`base_cycles`]) and `extra` collects the rest where it happens
//! off the common path: a skip that skipped (+1, in the skip's taken
//! branch), the extra cycle of a PCL write and a core stall (in the SFR
//! path and the slow path), time asleep. When firmware rewrites a word
//! (flash self-programming) its `extra` is rebased so that the cycles
//! counted so far keep their value. A CALL finds its callee's context and
//! its call-graph edge in per-address caches (`call_ctx`, `edge_cache`),
//! and a return adds to the edge by index: no map is searched on the
//! common path.

use std::collections::BTreeMap;

/// Program words with a counter (the PIC16F877A's 8K words).
pub const WORDS: usize = 0x2000;

/// No context or edge yet (`call_ctx`, `edge_cache`).
const NONE: u32 = u32::MAX;

/// The costs of one program word in one context.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WordCost {
    /// Executions.
    pub count: u64,
    /// Cycles, see the module doc.
    pub cycles: u64,
}

/// The counters of one word in one context, as the hot loop keeps them
/// (see "How it is kept cheap").
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Cell {
    pub(crate) count: u64,
    /// Cycles past `count × base` (wrapping: a rebase may take it below
    /// zero for a while, the sum stays exact).
    extra: u64,
}

/// One plane of counters.
type Plane = [Cell; WORDS];

fn new_plane() -> Box<Plane> {
    vec![Cell::default(); WORDS]
        .into_boxed_slice()
        .try_into()
        .expect("WORDS cells")
}

/// The cycles of the instruction `word` when it does not skip
/// ([`crate::isa::Insn::base_cycles`]).
pub fn base_cycles(word: u16) -> u8 {
    crate::isa::decode(word).base_cycles() as u8
}

/// How a context was entered.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Entry {
    /// The reset root: from power-on (or any reset) at 0x0000.
    Reset,
    /// A routine entered by CALL at this address.
    Call(u16),
    /// The interrupt handler entered by the interrupt at 0x0004.
    Interrupt,
}

impl Entry {
    /// The program address the context starts at.
    pub fn addr(self) -> u16 {
        match self {
            Entry::Reset => 0,
            Entry::Call(a) => a,
            Entry::Interrupt => 4,
        }
    }
}

/// Completed calls of one context.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RoutineStats {
    /// Completed calls (returns that popped the call's frame).
    pub calls: u64,
    /// Longest call, interrupts included (wall cycles).
    pub worst_wall: u64,
    /// Longest call without the cycles spent in interrupts.
    pub worst_own: u64,
    /// Shortest call without interrupts (`u64::MAX` before the first).
    pub best_own: u64,
    /// All calls, interrupts included.
    pub total_wall: u64,
    /// All calls, without interrupts.
    pub total_own: u64,
}

impl RoutineStats {
    fn add(&mut self, wall: u64, own: u64) {
        if self.calls == 0 {
            self.best_own = u64::MAX;
        }
        self.calls += 1;
        self.worst_wall = self.worst_wall.max(wall);
        self.worst_own = self.worst_own.max(own);
        self.best_own = self.best_own.min(own);
        self.total_wall += wall;
        self.total_own += own;
    }
}

/// The inclusive cost of the calls from one call site to one context
/// (interrupt cycles excluded, so that the costs of a call graph add up).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EdgeCost {
    /// Calls.
    pub calls: u64,
    /// Cycles of the callee and everything it called.
    pub cycles: u64,
    /// Instructions of the callee and everything it called.
    pub insns: u64,
}

/// A call site: the calling context and the address of the CALL (for an
/// interrupt: `caller` is `None` and `site` 0x0004).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Site {
    /// Index of the calling context in [`Profile::contexts`]; `None` for the
    /// interrupt root.
    pub caller: Option<usize>,
    /// Address of the CALL.
    pub site: u16,
    /// Index of the called context.
    pub callee: usize,
}

#[derive(Clone, Copy, Debug)]
struct Frame {
    ctx: usize,
    /// Index of the call's edge in `edge_costs`.
    edge: usize,
    /// Cycle the callee's first instruction starts at.
    start: u64,
    /// Instructions executed before it.
    insns0: u64,
    /// `isr_cycles`/`isr_insns` at the start.
    isr0: (u64, u64),
    interrupt: bool,
    /// An interrupt's acknowledge cycles (0 for a call).
    ack: u64,
}

/// A measured span (see [`Profile::add_span`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SpanStats {
    /// Start address.
    pub from: u16,
    /// End address.
    pub to: u16,
    /// Completed spans.
    pub count: u64,
    /// Longest, interrupts included.
    pub worst_wall: u64,
    /// Longest without interrupts.
    pub worst_own: u64,
    /// Total, interrupts included.
    pub total_wall: u64,
    /// Total without interrupts.
    pub total_own: u64,
    open: Option<(u64, u64)>,
}

/// Interrupt sources: INTCON's T0IF, INTF, RBIF (bits 0-2), PIR1 (bits
/// 3-10), PIR2 (bits 11-18).
const SOURCES: usize = 19;

/// The counters of a run (see the module doc).
#[derive(Clone, Debug)]
pub struct Profile {
    /// The current context's plane (the others are in `planes`).
    pub(crate) active: Box<Plane>,
    /// [`base_cycles`] of every program word.
    base: Box<[u8; WORDS]>,
    cur: usize,
    planes: Vec<Option<Box<Plane>>>,
    contexts: Vec<Entry>,
    index: BTreeMap<Entry, usize>,
    /// Per program address: the context a CALL to it enters (`NONE` before
    /// the first), so a call does not search `index`.
    call_ctx: Box<[u32; WORDS]>,
    stats: Vec<RoutineStats>,
    stack: Vec<Frame>,
    /// The call graph's edges, in the order first taken; `edge_index`
    /// finds one by its site, `edge_cache` (per CALL address: the last
    /// caller, callee and edge seen there) before it.
    edges: Vec<(Site, EdgeCost)>,
    edge_index: BTreeMap<Site, usize>,
    edge_cache: Box<[(u32, u32, u32); WORDS]>,
    /// Instructions executed.
    pub(crate) insns: u64,
    isr_cycles: u64,
    isr_insns: u64,
    ack_cycles: u64,
    acks: u64,
    max_depth: u8,
    spans: Vec<SpanStats>,
    /// Per word: nonzero where a span starts or ends.
    marks: Vec<u8>,
    pub(crate) any_marks: bool,
    since: [u64; SOURCES],
    served: u32,
    worst_latency: Option<u64>,
}

impl Profile {
    /// Empty counters for the program `words` (program memory from word
    /// 0), in the reset root.
    pub fn new(words: &[u16]) -> Profile {
        let mut index = BTreeMap::new();
        index.insert(Entry::Reset, 0);
        let mut base = Box::new([1u8; WORDS]);
        for (b, &w) in base.iter_mut().zip(words) {
            *b = base_cycles(w);
        }
        Profile {
            active: new_plane(),
            base,
            cur: 0,
            planes: vec![None],
            contexts: vec![Entry::Reset],
            index,
            call_ctx: Box::new([NONE; WORDS]),
            stats: vec![RoutineStats::default()],
            stack: Vec::new(),
            edges: Vec::new(),
            edge_index: BTreeMap::new(),
            edge_cache: Box::new([(NONE, NONE, NONE); WORDS]),
            insns: 0,
            isr_cycles: 0,
            isr_insns: 0,
            ack_cycles: 0,
            acks: 0,
            max_depth: 0,
            spans: Vec::new(),
            marks: vec![0; WORDS],
            any_marks: false,
            since: [u64::MAX; SOURCES],
            served: 0,
            worst_latency: None,
        }
    }

    /// Measure the span from `from` to `to` (program addresses): it opens
    /// when the instruction at `from` starts (unless open) and closes when
    /// the instruction at `to` starts; `to == from` measures the time
    /// between two arrivals. Returns the span's index in [`Profile::spans`].
    pub fn add_span(&mut self, from: u16, to: u16) -> usize {
        let (from, to) = (from & 0x1FFF, to & 0x1FFF);
        self.spans.push(SpanStats {
            from,
            to,
            ..SpanStats::default()
        });
        self.any_marks = true;
        // Several spans on one word: the slow path below walks them all.
        for a in [from, to] {
            self.marks[a as usize] = 1;
        }
        self.spans.len() - 1
    }

    /// The instruction at `at` starts: its execution is counted.
    #[inline(always)]
    pub(crate) fn count(&mut self, at: u16) {
        self.active[at as usize & (WORDS - 1)].count += 1;
        self.insns += 1;
    }

    /// Take back the [`Profile::count`] of `at`: what started there was no
    /// instruction (a debugger's mark, the wrap entry past 0x1FFF).
    #[cold]
    pub(crate) fn uncount(&mut self, at: u16) {
        self.active[at as usize & (WORDS - 1)].count -= 1;
        self.insns -= 1;
    }

    /// Whether a span starts or ends at `at` (then call
    /// [`Profile::marked`] with the start cycle). Only asked when
    /// `any_marks`.
    #[inline(always)]
    pub(crate) fn is_marked(&self, at: u16) -> bool {
        self.marks[at as usize & (WORDS - 1)] != 0
    }

    /// The GOTO of a fused pair (`ops::fuse`) at `at`.
    #[inline(always)]
    pub(crate) fn count_fused(&mut self, at: u16) {
        self.active[at as usize & (WORDS - 1)].count += 1;
        self.insns += 1;
    }

    /// The spans at `at`, whose instruction starts at `start`.
    #[cold]
    pub(crate) fn marked(&mut self, at: u16, start: u64) {
        let isr = self.isr_cycles;
        for s in &mut self.spans {
            if s.to == at {
                if let Some((t0, i0)) = s.open.take() {
                    let wall = start - t0;
                    let own = wall.saturating_sub(isr - i0);
                    s.count += 1;
                    s.worst_wall = s.worst_wall.max(wall);
                    s.worst_own = s.worst_own.max(own);
                    s.total_wall += wall;
                    s.total_own += own;
                }
            }
            if s.from == at && s.open.is_none() {
                s.open = Some((start, isr));
            }
        }
    }

    /// Cycles the instruction at `at` took beyond its base: a skip, a PCL
    /// write's second cycle, a core stall, time asleep after SLEEP.
    #[inline(always)]
    pub(crate) fn extra(&mut self, at: u16, cycles: u64) {
        let c = &mut self.active[at as usize & (WORDS - 1)];
        c.extra = c.extra.wrapping_add(cycles);
    }

    /// Program word `at` now holds `word` (flash self-programming): the
    /// cycles counted so far keep their value in every context.
    pub(crate) fn rewrite(&mut self, at: usize, word: u16) {
        let i = at & (WORDS - 1);
        let (old, new) = (u64::from(self.base[i]), u64::from(base_cycles(word)));
        if old == new {
            return;
        }
        let planes = self.planes.iter_mut().flatten();
        for p in std::iter::once(&mut self.active).chain(planes) {
            let c = &mut p[i];
            c.extra = c
                .extra
                .wrapping_add(c.count * old)
                .wrapping_sub(c.count * new);
        }
        self.base[i] = new as u8;
    }

    fn context(&mut self, e: Entry) -> usize {
        if let Some(&i) = self.index.get(&e) {
            return i;
        }
        let i = self.contexts.len();
        self.contexts.push(e);
        self.index.insert(e, i);
        self.planes.push(None);
        self.stats.push(RoutineStats::default());
        i
    }

    fn switch(&mut self, ctx: usize) {
        if ctx == self.cur {
            return;
        }
        let plane = self.planes[ctx].take().unwrap_or_else(new_plane);
        let old = std::mem::replace(&mut self.active, plane);
        self.planes[self.cur] = Some(old);
        self.cur = ctx;
    }

    fn push(&mut self, f: Frame, depth: u8) {
        if self.stack.len() == 8 {
            self.stack.remove(0);
        }
        self.stack.push(f);
        self.max_depth = self.max_depth.max(depth);
        self.switch(f.ctx);
    }

    /// A CALL at `site` to `target`, whose first instruction starts at
    /// `start`; `depth` is the hardware stack depth after the push.
    pub(crate) fn call(&mut self, site: u16, target: u16, start: u64, depth: u8) {
        let t = target as usize & (WORDS - 1);
        let ctx = match self.call_ctx[t] {
            NONE => {
                let c = self.context(Entry::Call(target));
                self.call_ctx[t] = c as u32;
                c
            }
            c => c as usize,
        };
        let caller = self.cur;
        let cached = self.edge_cache[site as usize & (WORDS - 1)];
        let edge = if cached.0 == caller as u32 && cached.1 == ctx as u32 {
            cached.2 as usize
        } else {
            let e = self.edge(Site {
                caller: Some(caller),
                site,
                callee: ctx,
            });
            self.edge_cache[site as usize & (WORDS - 1)] = (caller as u32, ctx as u32, e as u32);
            e
        };
        let f = Frame {
            ctx,
            edge,
            start,
            insns0: self.insns,
            isr0: (self.isr_cycles, self.isr_insns),
            interrupt: false,
            ack: 0,
        };
        self.push(f, depth);
    }

    /// The index of the edge `site` in `edges`, added when new.
    fn edge(&mut self, site: Site) -> usize {
        if let Some(&i) = self.edge_index.get(&site) {
            return i;
        }
        self.edges.push((site, EdgeCost::default()));
        self.edge_index.insert(site, self.edges.len() - 1);
        self.edges.len() - 1
    }

    /// An interrupt acknowledged at `ack` whose handler starts at `start`;
    /// `depth` as for [`Profile::call`]. Every source whose request is
    /// pending and not yet served gets its latency.
    pub(crate) fn interrupt(&mut self, ack: u64, start: u64, depth: u8) {
        self.ack_cycles += start - ack;
        self.acks += 1;
        for (i, since) in self.since.iter_mut().enumerate() {
            if *since != u64::MAX && self.served & (1 << i) == 0 {
                let l = start.saturating_sub(*since);
                self.worst_latency = Some(self.worst_latency.map_or(l, |w| w.max(l)));
                self.served |= 1 << i;
            }
        }
        let ctx = self.context(Entry::Interrupt);
        let edge = self.edge(Site {
            caller: None,
            site: 4,
            callee: ctx,
        });
        let f = Frame {
            ctx,
            edge,
            start,
            insns0: self.insns,
            isr0: (self.isr_cycles, self.isr_insns),
            interrupt: true,
            ack: start - ack,
        };
        self.push(f, depth);
    }

    /// A RETURN, RETLW or RETFIE that ends at cycle `end`.
    pub(crate) fn ret(&mut self, end: u64) {
        let Some(f) = self.stack.pop() else {
            return;
        };
        let wall = end - f.start;
        let insns = self.insns - f.insns0;
        let (isr_c, isr_i) = (self.isr_cycles - f.isr0.0, self.isr_insns - f.isr0.1);
        let own = wall.saturating_sub(isr_c);
        let own_insns = insns.saturating_sub(isr_i);
        self.stats[f.ctx].add(wall, own);
        let e = &mut self.edges[f.edge].1;
        e.calls += 1;
        e.cycles += own;
        e.insns += own_insns;
        if f.interrupt {
            // The whole interrupt (its acknowledge too) is interrupt time
            // for every frame below; nested interrupts are in `isr_c`.
            self.isr_cycles += own + f.ack;
            self.isr_insns += own_insns;
        }
        // With no frame left: the reset root, context 0.
        let back = self.stack.last().map_or(0, |f| f.ctx);
        self.switch(back);
    }

    /// A reset: the shadow stack empties, execution is in the reset root.
    pub(crate) fn reset(&mut self) {
        self.stack.clear();
        self.switch(0);
    }

    /// The pending interrupt sources changed: `mask` has a bit per source
    /// whose flag and enable bits are set, seen from cycle `visible`.
    pub(crate) fn sources(&mut self, mask: u32, visible: u64) {
        for i in 0..SOURCES {
            if mask & (1 << i) != 0 {
                if self.since[i] == u64::MAX {
                    self.since[i] = visible;
                    self.served &= !(1 << i);
                }
            } else {
                self.since[i] = u64::MAX;
                self.served &= !(1 << i);
            }
        }
    }

    // ---- results ----

    /// The contexts in the order they were first entered (the reset root
    /// first).
    pub fn contexts(&self) -> &[Entry] {
        &self.contexts
    }

    fn cells(&self, i: usize) -> Option<&Plane> {
        if i == self.cur {
            Some(&self.active)
        } else {
            self.planes.get(i)?.as_deref()
        }
    }

    /// The word costs of context `i` (one per program word; `None` for a
    /// context that never ran).
    pub fn plane(&self, i: usize) -> Option<Vec<WordCost>> {
        let p = self.cells(i)?;
        Some(
            p.iter()
                .zip(self.base.iter())
                .map(|(c, &b)| WordCost {
                    count: c.count,
                    cycles: (c.count * u64::from(b)).wrapping_add(c.extra),
                })
                .collect(),
        )
    }

    /// Every word's costs summed over the contexts.
    pub fn flat(&self) -> Vec<WordCost> {
        let mut out = vec![WordCost::default(); WORDS];
        for i in 0..self.contexts.len() {
            if let Some(p) = self.plane(i) {
                for (o, c) in out.iter_mut().zip(p.iter()) {
                    o.count += c.count;
                    o.cycles += c.cycles;
                }
            }
        }
        out
    }

    /// Completed calls of context `i`.
    pub fn stats(&self, i: usize) -> RoutineStats {
        self.stats.get(i).copied().unwrap_or_default()
    }

    /// The index of a context.
    pub fn context_index(&self, e: Entry) -> Option<usize> {
        self.index.get(&e).copied()
    }

    /// The call graph's edges with their inclusive costs, calls still open
    /// at cycle `now` (the run ended inside them) counted up to `now`.
    pub fn edges_at(&self, now: u64) -> BTreeMap<Site, EdgeCost> {
        let mut edges: BTreeMap<Site, EdgeCost> = self.edges.iter().copied().collect();
        let mut isr = (self.isr_cycles, self.isr_insns);
        for f in self.stack.iter().rev() {
            let wall = now.saturating_sub(f.start);
            let own = wall.saturating_sub(isr.0 - f.isr0.0);
            let own_insns = (self.insns - f.insns0).saturating_sub(isr.1 - f.isr0.1);
            let e = edges.entry(self.edges[f.edge].0).or_default();
            e.calls += 1;
            e.cycles += own;
            e.insns += own_insns;
            if f.interrupt {
                isr = (isr.0 + own + f.ack, isr.1 + own_insns);
            }
        }
        edges
    }

    /// Cycles of all interrupt acknowledges, and their number.
    pub fn ack_cycles(&self) -> (u64, u64) {
        (self.ack_cycles, self.acks)
    }

    /// Instructions executed.
    pub fn insns(&self) -> u64 {
        self.insns
    }

    /// The deepest hardware stack seen after a CALL or an interrupt.
    pub fn max_depth(&self) -> u8 {
        self.max_depth
    }

    /// The measured spans, in the order added.
    pub fn spans(&self) -> &[SpanStats] {
        &self.spans
    }

    /// The worst interrupt latency (cycles from a request to its handler's
    /// first instruction); `None` when no interrupt was taken.
    pub fn worst_latency(&self) -> Option<u64> {
        self.worst_latency
    }
}

//! The block translator: the hot straight-line runs of the program compiled
//! to host code with Cranelift, entered from the hot loop (`exec.rs`).
//!
//! # Contract
//! A translated block does exactly what the interpreter's arms do for the
//! same instructions (`codegen.rs` mirrors them one by one), and runs only
//! where the interpreter would run those instructions back to back without
//! anything else happening between them:
//! - only when nothing watches single steps: no observer, no breakpoint,
//!   no profile counters ([`Mcu::run_until`] picks the loop);
//! - only when the event window has at least [`region::Region::max_cycles`]
//!   cycles left, so no event, interrupt or limit falls inside the block;
//! - only over instructions with no side effect beyond W, the flags, plain
//!   storage, STATUS and the stack (`region.rs`), so nothing the block does
//!   can move an event.
//!
//! The interpreter remains the reference: `--engine interpreter` selects it
//! alone, and the engine differential test (`emulator/tests/core/engine.rs`)
//! runs random programs — with interrupts, SLEEP and flash self-writes — on
//! both and compares them at every stop.
//!
//! # When a block is made
//! The hot loop counts how often it starts an instruction at each PC in
//! each bank that has no block yet; at [`HOT`] starts it asks for a block
//! there. An entry where no region starts (an SFR access, say) is marked
//! and not asked again. A change of the predecoded program (flash
//! self-programming, breakpoint marks, watchpoints) drops every block
//! ([`Cache::clear`]); a clone of the chip starts without blocks.
//!
//! # Fidelity
//! | aspect | how |
//! |---|---|
//! | results, flags, STATUS-destination rules | as the interpreter (`exec.rs`), arm by arm |
//! | cycles | counted per path through the block, returned |
//! | events and interrupts | never inside a block (the window test) |
//! | INDF to an SFR, stack overflow/underflow | side exit: the interpreter runs it |
//! | hosts without a Cranelift backend | the interpreter alone |

mod codegen;
mod region;

use crate::mcu::Mcu;
use crate::ops::{Maps, Op, BANK_STRIDE};
use cranelift_codegen::settings::{self, Configurable};
use cranelift_codegen::Context;
use cranelift_frontend::FunctionBuilderContext;
use cranelift_jit::{JITBuilder, JITModule};
use cranelift_module::Module;

/// How the chip runs instructions.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Engine {
    /// The interpreter alone (`exec.rs`).
    Interpreter,
    /// The interpreter with translated blocks for hot straight-line code
    /// (the default; the interpreter alone where the host has no backend).
    #[default]
    Translator,
}

/// The engine of chips made from now on ([`Mcu::new`]): a process-wide
/// choice for front ends (`picsim --engine`), set before any chip is made.
static DEFAULT_ENGINE: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(true);

impl Engine {
    /// Make `self` the engine of every chip made from now on (each chip can
    /// still change its own, [`Mcu::set_engine`]).
    pub fn set_default(self) {
        DEFAULT_ENGINE.store(
            self == Engine::Translator,
            std::sync::atomic::Ordering::Relaxed,
        );
    }

    /// The engine new chips get ([`Engine::Translator`] unless
    /// [`Engine::set_default`] said otherwise).
    pub fn current_default() -> Engine {
        if DEFAULT_ENGINE.load(std::sync::atomic::Ordering::Relaxed) {
            Engine::Translator
        } else {
            Engine::Interpreter
        }
    }
}

/// A translated block: `fn(mcu, w, z, fx) -> exit` (`codegen.rs`).
pub(crate) type BlockFn = unsafe extern "C" fn(*mut Mcu, u32, u32, u32) -> u64;

/// Set in an exit when the block stopped before an instruction it could
/// not complete (the interpreter runs it next).
pub(crate) const SIDE: u32 = 0x8000;

/// Starts of an instruction without a block before one is asked for. A
/// block of a dozen instructions costs about 1.4 million host instructions
/// to compile (callgrind) and saves about 10 per instruction it runs: it
/// pays for itself after some ten thousand runs.
pub(crate) const HOT: u16 = 10_000;

/// The most blocks one program gets (bounds compile time and memory).
const MAX_BLOCKS: usize = 4096;

/// Table entry: no region starts here. (Below [`BLOCK`], any other entry
/// counts down the starts left before a block is asked for.)
pub(crate) const NEVER: u32 = 0;
/// Table entry flag: the rest is the index of the block in `blocks`.
pub(crate) const BLOCK: u32 = 0x8000_0000;

/// What a block's result says (`codegen.rs` packs it).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Exit {
    /// The PC to go on at (at most 0x2001).
    pub(crate) pc: usize,
    /// Stopped before an instruction the interpreter must run.
    pub(crate) side: bool,
    pub(crate) cycles: i64,
    pub(crate) w: u8,
    pub(crate) z: u8,
    pub(crate) fx: u32,
}

impl Exit {
    #[inline(always)]
    pub(crate) fn unpack(r: u64) -> Exit {
        Exit {
            pc: (r & 0x7FFF) as usize,
            side: r as u32 & SIDE != 0,
            cycles: ((r >> 16) & 0xFFFF) as i64,
            w: (r >> 32) as u8,
            z: (r >> 40) as u8,
            fx: (r >> 48) as u32,
        }
    }
}

/// What a region is built from: the predecoded program (all four bank
/// copies), the program words and the slot maps.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Code<'a> {
    pub(crate) ops: &'a [Op],
    pub(crate) words: &'a [u16],
    pub(crate) rmap: &'a [u16; 512],
    pub(crate) wmap: &'a [u16; 512],
}

/// A compiled block and the cycles it may take at most.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Block {
    pub(crate) run: BlockFn,
    pub(crate) max_cycles: i64,
}

/// The chip's blocks, made on demand (see the module doc). Cloning gives
/// an empty cache with the same engine.
pub(crate) struct Cache {
    pub(crate) engine: Engine,
    pub(crate) blocks: Option<Box<Blocks>>,
    /// Starts of an instruction before it gets a block ([`HOT`]).
    pub(crate) hot: u16,
    /// Counts [`Cache::clear`]s: blocks taken out for a run go back only
    /// if none happened meanwhile.
    pub(crate) generation: u64,
    /// The host has no backend: the interpreter runs alone.
    unavailable: bool,
}

impl Default for Cache {
    fn default() -> Self {
        Cache {
            engine: Engine::current_default(),
            blocks: None,
            hot: HOT,
            generation: 0,
            unavailable: false,
        }
    }
}

impl Clone for Cache {
    fn clone(&self) -> Self {
        Cache {
            engine: self.engine,
            blocks: None,
            hot: self.hot,
            generation: 0,
            unavailable: self.unavailable,
        }
    }
}

impl std::fmt::Debug for Cache {
    // Constant: the blocks are no state of the chip (two chips in the same
    // state render the same, whatever each has compiled).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("jit::Cache")
    }
}

impl Cache {
    /// Drop every block (the predecoded program changed).
    pub(crate) fn clear(&mut self) {
        self.blocks = None;
        self.generation += 1;
    }

    /// Whether the hot loop should use blocks.
    pub(crate) fn wanted(&self) -> bool {
        self.engine == Engine::Translator && !self.unavailable
    }

    /// Take the blocks out for a run of the hot loop (made empty the first
    /// time); `None` when the host has no backend.
    pub(crate) fn take(&mut self) -> Option<Box<Blocks>> {
        if self.blocks.is_none() {
            match Blocks::new(self.hot) {
                Some(b) => self.blocks = Some(Box::new(b)),
                None => self.unavailable = true,
            }
        }
        self.blocks.take()
    }
}

/// The compiled blocks of one program, indexed like the bank copies of the
/// predecoded program (`ops::index`).
pub(crate) struct Blocks {
    module: Option<JITModule>,
    ctx: Context,
    fctx: FunctionBuilderContext,
    /// Per bank and PC: [`NEVER`], [`BLOCK`] | the index in `blocks`, or
    /// the starts left before a block is asked for (from [`Cache::hot`]).
    table: Box<[u32]>,
    blocks: Vec<Block>,
}

// SAFETY: `Blocks` is owned by one chip and used by one thread at a time
// (the chip is `Send`, never shared); the JIT module holds the compiled
// code's memory and the ISA description, no thread-bound state.
#[allow(unsafe_code)]
unsafe impl Send for Blocks {}

impl Drop for Blocks {
    fn drop(&mut self) {
        if let Some(m) = self.module.take() {
            // SAFETY: the code lives as long as `self`: its function
            // pointers are copied out only for a call made while the hot
            // loop holds this `Blocks`.
            #[allow(unsafe_code)]
            unsafe {
                m.free_memory()
            };
        }
    }
}

impl Blocks {
    /// An empty cache, `None` when Cranelift has no backend for the host.
    fn new(hot: u16) -> Option<Blocks> {
        let hot = hot.max(1);
        let mut flags = settings::builder();
        flags.set("opt_level", "speed").ok()?;
        // The regions are built to be valid (the tests run the verifier's
        // checks' consequences: every block against the interpreter).
        flags.set("enable_verifier", "false").ok()?;
        let isa = cranelift_native::builder()
            .ok()?
            .finish(settings::Flags::new(flags))
            .ok()?;
        let module = JITModule::new(JITBuilder::with_isa(
            isa,
            cranelift_module::default_libcall_names(),
        ));
        let ctx = module.make_context();
        Some(Blocks {
            module: Some(module),
            ctx,
            fctx: FunctionBuilderContext::new(),
            table: vec![u32::from(hot); 4 * BANK_STRIDE].into_boxed_slice(),
            blocks: Vec::new(),
        })
    }

    /// How many blocks are compiled.
    pub(crate) fn len(&self) -> usize {
        self.blocks.len()
    }

    /// The table entry for `key` (`ops::index(bank, pc)`).
    #[inline(always)]
    pub(crate) fn entry(&self, key: usize) -> u32 {
        debug_assert!(key < self.table.len());
        // SAFETY: `key` is `ops::index(bank, pc)` with a bank below 4 and
        // a PC of at most 0x2001 (`exec.rs`), below 4 * BANK_STRIDE, the
        // table's length. (The bounds check cost 2 host instructions per
        // interpreted instruction.)
        #[allow(unsafe_code)]
        unsafe {
            *self.table.get_unchecked(key)
        }
    }

    /// The block of a table entry with [`BLOCK`] set.
    #[inline(always)]
    pub(crate) fn block(&self, entry: u32) -> Block {
        self.blocks[(entry & !BLOCK) as usize]
    }

    /// Count a start of the instruction at `key`, whose entry `e` is a
    /// count; the entry after it (at the last start, the region there
    /// compiled: a block or [`NEVER`]).
    #[inline(always)]
    pub(crate) fn count(&mut self, key: usize, e: u32, code: Code) -> u32 {
        let e = if e > 1 {
            e - 1
        } else {
            std::hint::cold_path();
            self.compile(key, code)
        };
        self.table[key] = e;
        e
    }

    /// The entry for `key` after compiling the region there.
    #[inline(never)]
    fn compile(&mut self, key: usize, code: Code) -> u32 {
        let (bank, pc) = ((key / BANK_STRIDE) as u16, (key % BANK_STRIDE) as u16);
        let maps = Maps {
            read: code.rmap,
            write: code.wmap,
        };
        match region::build(code.ops, code.words, &maps, pc, bank) {
            Some(r) if r.items.len() >= region::MIN_ITEMS && self.blocks.len() < MAX_BLOCKS => {
                match self.translate(&r) {
                    Some(run) => {
                        self.blocks.push(Block {
                            run,
                            max_cycles: r.max_cycles(),
                        });
                        BLOCK | (self.blocks.len() - 1) as u32
                    }
                    None => NEVER,
                }
            }
            _ => NEVER,
        }
    }

    /// Compile `r`; `None` if Cranelift refuses it (the interpreter runs
    /// it then).
    fn translate(&mut self, r: &region::Region) -> Option<BlockFn> {
        let module = self.module.as_mut()?;
        module.clear_context(&mut self.ctx);
        codegen::signature(&mut self.ctx.func.signature);
        let id = module
            .declare_anonymous_function(&self.ctx.func.signature)
            .ok()?;
        codegen::emit(
            &mut self.ctx.func,
            &mut self.fctx,
            r,
            offsets(),
            module.target_config(),
        );
        module.define_function(id, &mut self.ctx).ok()?;
        module.finalize_definitions().ok()?;
        let code = module.get_finalized_function(id);
        // SAFETY: `code` is the function just compiled with the signature
        // `codegen::signature` declares, which is `BlockFn`'s with the
        // host's default calling convention (`extern "C"`).
        #[allow(unsafe_code)]
        Some(unsafe { std::mem::transmute::<*const u8, BlockFn>(code) })
    }
}

/// Where a block finds the chip's fields.
fn offsets() -> codegen::Offsets {
    use std::mem::offset_of;
    let at = |o: usize| o as i32;
    codegen::Offsets {
        regs: at(offset_of!(Mcu, regs)),
        rmap: at(offset_of!(Mcu, rmap)),
        wmap: at(offset_of!(Mcu, wmap)),
        stack: at(offset_of!(Mcu, stack)),
        sp: at(offset_of!(Mcu, sp)),
        depth: at(offset_of!(Mcu, depth)),
    }
}

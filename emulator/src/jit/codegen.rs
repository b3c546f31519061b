//! Cranelift IR for one [`Region`]: each instruction does to W, the flag
//! locals, data storage and the stack exactly what its arm of the hot loop
//! (`exec.rs`) does, and the block returns what the loop needs to go on.
//!
//! # The block function
//! `fn(mcu: *mut Mcu, w: u32, z: u32, fx: u32) -> u64`: W and the flag
//! locals (`exec.rs`: Z set when `z == 0`, C and DC bits 8 and 4 of `fx`)
//! come in as arguments and go back packed in the result, with the PC to
//! go on at and the cycles taken ([`super::Exit`]). Data storage, STATUS's
//! stored bits, the stack, its pointer and depth are read and written in
//! the chip, at their `offset_of!` offsets ([`Offsets`]).
//!
//! # Side exits
//! Where an instruction cannot be completed here — INDF reaching anything
//! but plain storage, a CALL onto a full stack or a RETURN from an empty
//! one (their warnings are the interpreter's) — the block returns before
//! it, with `SIDE` set: the interpreter runs that instruction next.

use super::region::{dest, Item, Operand, Region, Shape};
use crate::isa::{Dest, Insn};
use crate::mcu::SPECIAL;
use crate::ops::Kind;
use crate::sfr::addr;
use cranelift_codegen::ir::condcodes::IntCC;
use cranelift_codegen::ir::{types, AbiParam, Block, InstBuilder, MemFlagsData, Signature, Value};
use cranelift_frontend::{FunctionBuilder, FunctionBuilderContext, Variable};

/// Byte offsets of the chip's fields a block reads and writes.
#[derive(Clone, Copy, Debug)]
pub(super) struct Offsets {
    pub(super) regs: i32,
    pub(super) rmap: i32,
    pub(super) wmap: i32,
    pub(super) stack: i32,
    pub(super) sp: i32,
    pub(super) depth: i32,
}

/// The block function's signature (see the module doc).
pub(super) fn signature(sig: &mut Signature) {
    sig.params.push(AbiParam::new(types::I64));
    for _ in 0..3 {
        sig.params.push(AbiParam::new(types::I32));
    }
    sig.returns.push(AbiParam::new(types::I64));
}

/// Emit `region` into `func` (its signature already set by [`signature`]).
pub(super) fn emit(
    func: &mut cranelift_codegen::ir::Function,
    fctx: &mut FunctionBuilderContext,
    region: &Region,
    at: Offsets,
    target: cranelift_codegen::isa::TargetFrontendConfig,
) {
    let mut b = FunctionBuilder::new(func, fctx);
    let entry = b.create_block();
    b.append_block_params_for_function_params(entry);
    b.switch_to_block(entry);
    let p = b.block_params(entry).to_vec();
    let vars = Vars {
        w: b.declare_var(types::I32),
        z: b.declare_var(types::I32),
        fx: b.declare_var(types::I32),
        cyc: b.declare_var(types::I32),
    };
    b.def_var(vars.w, p[1]);
    b.def_var(vars.z, p[2]);
    b.def_var(vars.fx, p[3]);
    let zero = b.ins().iconst(types::I32, 0);
    b.def_var(vars.cyc, zero);
    let blocks: Vec<Block> = region.items.iter().map(|_| b.create_block()).collect();
    b.ins().jump(blocks[0], &[]);
    let mut e = Emitter {
        b,
        mcu: p[0],
        vars,
        at,
        region,
        blocks,
        exits: Vec::new(),
    };
    for (i, item) in region.items.iter().enumerate() {
        e.b.switch_to_block(e.blocks[i]);
        e.item(i, item);
    }
    for (block, pc, side) in std::mem::take(&mut e.exits) {
        e.b.switch_to_block(block);
        let pc = e.b.ins().iconst(types::I32, i64::from(pc));
        e.ret(pc, side);
    }
    e.b.seal_all_blocks();
    e.b.finalize(target);
}

#[derive(Clone, Copy)]
struct Vars {
    w: Variable,
    z: Variable,
    fx: Variable,
    cyc: Variable,
}

struct Emitter<'a, 'f> {
    b: FunctionBuilder<'f>,
    mcu: Value,
    vars: Vars,
    at: Offsets,
    region: &'a Region,
    blocks: Vec<Block>,
    /// Blocks that return with the PC and `SIDE`, filled at the end.
    exits: Vec<(Block, u16, bool)>,
}

const ST: i32 = addr::STATUS as i32;
const FSR: i32 = addr::FSR as i32;
const PCLATH: i32 = addr::PCLATH as i32;

fn mem() -> MemFlagsData {
    MemFlagsData::trusted()
}

impl Emitter<'_, '_> {
    /// Where execution goes on at `pc`, `ahead` (1 or 2) instructions after
    /// item `i` in program order: the region's block for it when the walk
    /// went on there, else a return to the interpreter.
    fn goto(&mut self, i: usize, ahead: usize) -> Block {
        let items = &self.region.items;
        let pc = items[i].pc + ahead as u16;
        let sequential = (1..=ahead).all(|d| {
            items
                .get(i + d)
                .is_some_and(|n| n.pc == items[i].pc + d as u16)
        });
        if sequential {
            self.blocks[i + ahead]
        } else {
            self.exit(pc, false)
        }
    }

    fn exit(&mut self, pc: u16, side: bool) -> Block {
        let block = self.b.create_block();
        self.exits.push((block, pc, side));
        block
    }

    /// Return `pc`, the cycles, W and the flags (`super::Exit`).
    fn ret(&mut self, pc: Value, side: bool) {
        let v = self.vars;
        let mut r = self.b.ins().uextend(types::I64, pc);
        if side {
            r = self.b.ins().bor_imm_s(r, i64::from(super::SIDE));
        }
        for (var, shift) in [(v.cyc, 16), (v.w, 32), (v.z, 40), (v.fx, 48)] {
            let x = self.b.use_var(var);
            let x = self.b.ins().uextend(types::I64, x);
            let x = self.b.ins().ishl_imm_s(x, shift);
            r = self.b.ins().bor(r, x);
        }
        self.b.ins().return_(&[r]);
    }

    fn add_cycles(&mut self, n: i64) {
        let c = self.b.use_var(self.vars.cyc);
        let c = self.b.ins().iadd_imm_s(c, n);
        self.b.def_var(self.vars.cyc, c);
    }

    fn load_reg(&mut self, slot: i32) -> Value {
        let off = self.at.regs + slot;
        self.b.ins().uload8(types::I32, mem(), self.mcu, off)
    }

    fn store_reg(&mut self, slot: i32, v: Value) {
        let off = self.at.regs + slot;
        self.b.ins().istore8(mem(), v, self.mcu, off);
    }

    /// The address of a byte at a run-time index `i` past `off`.
    fn at_index(&mut self, i: Value, scale: i64) -> Value {
        let i = self.b.ins().imul_imm_s(i, scale);
        let i = self.b.ins().uextend(types::I64, i);
        self.b.ins().iadd(self.mcu, i)
    }

    /// The slot INDF reaches through the map at `map` (IRP:FSR), or a side
    /// exit before the instruction at `pc` when it is not plain storage.
    fn indirect_slot(&mut self, map: i32, pc: u16) -> Value {
        let st = self.load_reg(ST);
        let fsr = self.load_reg(FSR);
        let irp = self.b.ins().band_imm_s(st, 0x80);
        let irp = self.b.ins().ishl_imm_s(irp, 1);
        let a = self.b.ins().bor(irp, fsr);
        let p = self.at_index(a, 2);
        let entry = self.b.ins().uload16(types::I32, mem(), p, map);
        let special = self.b.ins().band_imm_s(entry, i64::from(SPECIAL));
        let side = self.exit(pc, true);
        let go = self.b.create_block();
        self.b.ins().brif(special, side, &[], go, &[]);
        self.b.switch_to_block(go);
        self.b.ins().band_imm_s(entry, 0x1FF)
    }

    fn load_slot(&mut self, slot: Value) -> Value {
        let p = self.at_index(slot, 1);
        self.b.ins().uload8(types::I32, mem(), p, self.at.regs)
    }

    fn store_slot(&mut self, slot: Value, v: Value) {
        let p = self.at_index(slot, 1);
        self.b.ins().istore8(mem(), v, p, self.at.regs);
    }

    /// STATUS as read: the stored upper bits and the flag locals.
    fn status_value(&mut self) -> Value {
        let v = self.vars;
        let st = self.load_reg(ST);
        let upper = self.b.ins().band_imm_s(st, 0xF8);
        let z = self.b.use_var(v.z);
        let is_zero = self.b.ins().icmp_imm_s(IntCC::Equal, z, 0);
        let four = self.b.ins().iconst(types::I32, 4);
        let zero = self.b.ins().iconst(types::I32, 0);
        let zf = self.b.ins().select(is_zero, four, zero);
        let fx = self.b.use_var(v.fx);
        let dc = self.b.ins().ushr_imm_s(fx, 3);
        let dc = self.b.ins().band_imm_s(dc, 2);
        let c = self.b.ins().ushr_imm_s(fx, 8);
        let c = self.b.ins().band_imm_s(c, 1);
        let r = self.b.ins().bor(upper, zf);
        let r = self.b.ins().bor(r, dc);
        self.b.ins().bor(r, c)
    }

    /// Write STATUS: `flagged` (an instruction that then sets its flags)
    /// writes only IRP:RP1:RP0, else the flags take the value too; TO and
    /// PD never (DS39582 §2.2.2.1).
    fn write_status(&mut self, v: Value, flagged: bool) {
        let st = self.load_reg(ST);
        let (keep, take) = if flagged { (0x1F, 0xE0) } else { (0x18, 0xE7) };
        let kept = self.b.ins().band_imm_s(st, keep);
        let taken = self.b.ins().band_imm_s(v, take);
        let new = self.b.ins().bor(kept, taken);
        self.store_reg(ST, new);
        if !flagged {
            // flags_in: z == 0 exactly when Z is set; C to bit 8, DC to 4.
            let zbit = self.b.ins().band_imm_s(new, 4);
            let z = self.b.ins().icmp_imm_s(IntCC::Equal, zbit, 0);
            let z = self.b.ins().uextend(types::I32, z);
            self.b.def_var(self.vars.z, z);
            let c = self.b.ins().band_imm_s(new, 1);
            let c = self.b.ins().ishl_imm_s(c, 8);
            let dc = self.b.ins().band_imm_s(new, 2);
            let dc = self.b.ins().ishl_imm_s(dc, 3);
            let fx = self.b.ins().bor(c, dc);
            self.b.def_var(self.vars.fx, fx);
        }
    }

    /// The file operand's read and write slots for INDF (checked before
    /// anything is changed).
    fn indirect_slots(&mut self, item: &Item) -> (Option<Value>, Option<Value>) {
        if item.operand != Operand::Indirect {
            return (None, None);
        }
        let r = item
            .insn
            .reads_file()
            .then(|| self.indirect_slot(self.at.rmap, item.pc));
        let w = item
            .insn
            .writes_file()
            .then(|| self.indirect_slot(self.at.wmap, item.pc));
        (r, w)
    }

    fn read(&mut self, item: &Item, slot: Option<Value>) -> Value {
        match (item.operand, slot) {
            (Operand::Slot(s), _) => self.load_reg(i32::from(s)),
            (Operand::Indirect, Some(s)) => self.load_slot(s),
            _ => self.status_value(),
        }
    }

    fn write(&mut self, item: &Item, slot: Option<Value>, v: Value, flagged: bool) {
        match (item.operand, slot) {
            (Operand::Slot(s), _) => self.store_reg(i32::from(s), v),
            (Operand::Indirect, Some(s)) => self.store_slot(s, v),
            _ => self.write_status(v, flagged),
        }
    }

    fn item(&mut self, i: usize, item: &Item) {
        let next = item.pc + 1;
        match item.shape {
            Shape::Jump => return self.jump(i, item),
            Shape::Skip => return self.skip(i, item),
            _ => {}
        }
        if !self.special_kind(item) {
            self.file_or_literal(item);
        }
        self.add_cycles(1);
        if item.exits_after() {
            let pc = self.b.ins().iconst(types::I32, i64::from(next));
            self.ret(pc, false);
        } else {
            let to = self.goto(i, 1);
            self.b.ins().jump(to, &[]);
        }
    }

    /// The kinds the predecoder gave STATUS's bits (`ops.rs`); false for
    /// any other.
    fn special_kind(&mut self, item: &Item) -> bool {
        let v = self.vars;
        let f = i64::from(item.op.f);
        match item.op.kind {
            Kind::BcfStatusBank | Kind::BsfStatusBank => {
                let st = self.load_reg(ST);
                let st = if item.op.kind == Kind::BsfStatusBank {
                    self.b.ins().bor_imm_s(st, f)
                } else {
                    self.b.ins().band_imm_s(st, !f & 0xFF)
                };
                self.store_reg(ST, st);
            }
            Kind::ClrC | Kind::SetC => {
                let fx = self.b.use_var(v.fx);
                let fx = if item.op.kind == Kind::SetC {
                    self.b.ins().bor_imm_s(fx, 0x100)
                } else {
                    self.b.ins().band_imm_s(fx, !0x100)
                };
                self.b.def_var(v.fx, fx);
            }
            Kind::ClrZ | Kind::SetZ => {
                let z = i64::from(item.op.kind == Kind::ClrZ);
                let z = self.b.ins().iconst(types::I32, z);
                self.b.def_var(v.z, z);
            }
            Kind::Nop => {}
            _ => return false,
        }
        true
    }

    /// The byte- and bit-oriented operations that do not skip, and the
    /// literal operations.
    fn file_or_literal(&mut self, item: &Item) {
        let v = self.vars;
        let w = self.b.use_var(v.w);
        // Literal operations.
        let literal = |k: u8| i64::from(k);
        match item.insn {
            Insn::Movlw { k } => {
                let r = self.b.ins().iconst(types::I32, literal(k));
                return self.b.def_var(v.w, r);
            }
            Insn::Addlw { k } | Insn::Sublw { k } => {
                let k = self.b.ins().iconst(types::I32, literal(k));
                let (r, fx) = if matches!(item.insn, Insn::Addlw { .. }) {
                    self.add(k, w)
                } else {
                    self.sub(k, w)
                };
                self.b.def_var(v.w, r);
                self.b.def_var(v.z, r);
                return self.b.def_var(v.fx, fx);
            }
            Insn::Andlw { k } | Insn::Iorlw { k } | Insn::Xorlw { k } => {
                let r = match item.insn {
                    Insn::Andlw { .. } => self.b.ins().band_imm_s(w, literal(k)),
                    Insn::Iorlw { .. } => self.b.ins().bor_imm_s(w, literal(k)),
                    _ => self.b.ins().bxor_imm_s(w, literal(k)),
                };
                self.b.def_var(v.w, r);
                return self.b.def_var(v.z, r);
            }
            Insn::Clrw => {
                let r = self.b.ins().iconst(types::I32, 0);
                self.b.def_var(v.w, r);
                return self.b.def_var(v.z, r);
            }
            _ => {}
        }
        // File operations: the slots first (a side exit changes nothing).
        let (rs, ws) = self.indirect_slots(item);
        match item.insn {
            Insn::Movwf { .. } => return self.write(item, ws, w, false),
            Insn::Clrf { .. } => {
                let r = self.b.ins().iconst(types::I32, 0);
                self.write(item, ws, r, true);
                return self.b.def_var(v.z, r);
            }
            Insn::Bcf { b, .. } | Insn::Bsf { b, .. } => {
                let a = self.read(item, rs);
                let mask = 1i64 << b;
                let r = if matches!(item.insn, Insn::Bsf { .. }) {
                    self.b.ins().bor_imm_s(a, mask)
                } else {
                    self.b.ins().band_imm_s(a, !mask & 0xFF)
                };
                return self.write(item, ws, r, false);
            }
            _ => {}
        }
        let a = self.read(item, rs);
        // (result, new z, new fx): what each Table 15-2 row sets.
        let (r, z, fx) = match item.insn {
            Insn::Addwf { .. } => {
                let (r, fx) = self.add(a, w);
                (r, Some(r), Some(fx))
            }
            Insn::Subwf { .. } => {
                let (r, fx) = self.sub(a, w);
                (r, Some(r), Some(fx))
            }
            Insn::Andwf { .. } => {
                let r = self.b.ins().band(a, w);
                (r, Some(r), None)
            }
            Insn::Iorwf { .. } => {
                let r = self.b.ins().bor(a, w);
                (r, Some(r), None)
            }
            Insn::Xorwf { .. } => {
                let r = self.b.ins().bxor(a, w);
                (r, Some(r), None)
            }
            Insn::Comf { .. } => {
                let r = self.b.ins().bxor_imm_s(a, 0xFF);
                (r, Some(r), None)
            }
            Insn::Decf { .. } | Insn::Incf { .. } => {
                let d = if matches!(item.insn, Insn::Incf { .. }) {
                    1
                } else {
                    0xFF
                };
                let r = self.b.ins().iadd_imm_s(a, d);
                let r = self.b.ins().band_imm_s(r, 0xFF);
                (r, Some(r), None)
            }
            Insn::Movf { .. } => (a, Some(a), None),
            Insn::Rlf { .. } => {
                let fx = self.b.use_var(v.fx);
                let c = self.b.ins().ushr_imm_s(fx, 8);
                let c = self.b.ins().band_imm_s(c, 1);
                let t = self.b.ins().ishl_imm_s(a, 1);
                let t = self.b.ins().bor(t, c);
                let r = self.b.ins().band_imm_s(t, 0xFF);
                let keep = self.b.ins().band_imm_s(fx, !0x100);
                let cout = self.b.ins().band_imm_s(t, 0x100);
                (r, None, Some(self.b.ins().bor(keep, cout)))
            }
            Insn::Rrf { .. } => {
                let fx = self.b.use_var(v.fx);
                let c = self.b.ins().ushr_imm_s(fx, 8);
                let c = self.b.ins().band_imm_s(c, 1);
                let c = self.b.ins().ishl_imm_s(c, 7);
                let t = self.b.ins().ushr_imm_s(a, 1);
                let r = self.b.ins().bor(t, c);
                let keep = self.b.ins().band_imm_s(fx, !0x100);
                let cout = self.b.ins().band_imm_s(a, 1);
                let cout = self.b.ins().ishl_imm_s(cout, 8);
                (r, None, Some(self.b.ins().bor(keep, cout)))
            }
            Insn::Swapf { .. } => {
                let hi = self.b.ins().ishl_imm_s(a, 4);
                let lo = self.b.ins().ushr_imm_s(a, 4);
                let r = self.b.ins().bor(hi, lo);
                let r = self.b.ins().band_imm_s(r, 0xFF);
                // No flags; to STATUS it writes them (not a flag setter).
                return match dest(item.insn) {
                    Dest::W => self.b.def_var(v.w, r),
                    Dest::F => self.write(item, ws, r, false),
                };
            }
            other => unreachable!("{other:?} is not in a region's plain shapes"),
        };
        match dest(item.insn) {
            Dest::W => self.b.def_var(v.w, r),
            Dest::F => self.write(item, ws, r, true),
        }
        if let Some(z) = z {
            self.b.def_var(v.z, z);
        }
        if let Some(fx) = fx {
            self.b.def_var(v.fx, fx);
        }
    }

    /// `a + b`: the result and its `fx` (`exec.rs`'s `add`).
    fn add(&mut self, a: Value, b: Value) -> (Value, Value) {
        let s = self.b.ins().iadd(a, b);
        let r = self.b.ins().band_imm_s(s, 0xFF);
        let x = self.b.ins().bxor(a, b);
        (r, self.b.ins().bxor(x, s))
    }

    /// `a - b` as `a + !b + 1` (`exec.rs`'s `sub`).
    fn sub(&mut self, a: Value, b: Value) -> (Value, Value) {
        let nb = self.b.ins().bxor_imm_s(b, 0xFF);
        let s = self.b.ins().iadd(a, nb);
        let s = self.b.ins().iadd_imm_s(s, 1);
        let r = self.b.ins().band_imm_s(s, 0xFF);
        let x = self.b.ins().bxor(a, nb);
        (r, self.b.ins().bxor(x, s))
    }

    /// A skip: 1 cycle to the next instruction, 2 past it.
    fn skip(&mut self, i: usize, item: &Item) {
        let v = self.vars;
        let cond = match item.op.kind {
            Kind::BtfscC | Kind::BtfssC => {
                let fx = self.b.use_var(v.fx);
                let c = self.b.ins().band_imm_s(fx, 0x100);
                let cc = if item.op.kind == Kind::BtfscC {
                    IntCC::Equal
                } else {
                    IntCC::NotEqual
                };
                self.b.ins().icmp_imm_s(cc, c, 0)
            }
            Kind::BtfscZ | Kind::BtfssZ => {
                // Z is set when z == 0: BTFSC skips when Z is clear.
                let z = self.b.use_var(v.z);
                let cc = if item.op.kind == Kind::BtfscZ {
                    IntCC::NotEqual
                } else {
                    IntCC::Equal
                };
                self.b.ins().icmp_imm_s(cc, z, 0)
            }
            _ => self.file_skip(item),
        };
        self.add_cycles(1);
        let skip = self.b.create_block();
        let next = self.goto(i, 1);
        self.b.ins().brif(cond, skip, &[], next, &[]);
        self.b.switch_to_block(skip);
        self.add_cycles(1);
        let past = self.goto(i, 2);
        self.b.ins().jump(past, &[]);
    }

    /// BTFSC/BTFSS, DECFSZ/INCFSZ on a file operand: the skip condition.
    fn file_skip(&mut self, item: &Item) -> Value {
        let (rs, ws) = self.indirect_slots(item);
        let a = self.read(item, rs);
        match item.insn {
            Insn::Btfsc { b, .. } | Insn::Btfss { b, .. } => {
                let bit = self.b.ins().band_imm_s(a, 1i64 << b);
                let cc = if matches!(item.insn, Insn::Btfsc { .. }) {
                    IntCC::Equal
                } else {
                    IntCC::NotEqual
                };
                self.b.ins().icmp_imm_s(cc, bit, 0)
            }
            _ => {
                let d = if matches!(item.insn, Insn::Incfsz { .. }) {
                    1
                } else {
                    0xFF
                };
                let r = self.b.ins().iadd_imm_s(a, d);
                let r = self.b.ins().band_imm_s(r, 0xFF);
                match dest(item.insn) {
                    Dest::W => self.b.def_var(self.vars.w, r),
                    Dest::F => self.write(item, ws, r, false),
                }
                self.b.ins().icmp_imm_s(IntCC::Equal, r, 0)
            }
        }
    }

    /// GOTO, CALL, RETURN, RETLW: 2 cycles, then return the target, or go
    /// on at it when the region follows it and it is the one predicted.
    fn jump(&mut self, i: usize, item: &Item) {
        let target = match item.insn {
            Insn::Goto { k } => self.page(k),
            Insn::Call { k } => {
                let depth = self
                    .b
                    .ins()
                    .uload8(types::I32, mem(), self.mcu, self.at.depth);
                self.unless(depth, 8, item.pc);
                let sp = self.b.ins().uload8(types::I32, mem(), self.mcu, self.at.sp);
                let ret = self
                    .b
                    .ins()
                    .iconst(types::I32, i64::from((item.pc + 1) & 0x1FFF));
                let p = self.at_index(sp, 2);
                self.b.ins().istore16(mem(), ret, p, self.at.stack);
                let sp = self.b.ins().iadd_imm_s(sp, 1);
                let sp = self.b.ins().band_imm_s(sp, 7);
                self.b.ins().istore8(mem(), sp, self.mcu, self.at.sp);
                let depth = self.b.ins().iadd_imm_s(depth, 1);
                self.b.ins().istore8(mem(), depth, self.mcu, self.at.depth);
                self.page(k)
            }
            _ => {
                let depth = self
                    .b
                    .ins()
                    .uload8(types::I32, mem(), self.mcu, self.at.depth);
                self.unless(depth, 0, item.pc);
                let sp = self.b.ins().uload8(types::I32, mem(), self.mcu, self.at.sp);
                let sp = self.b.ins().iadd_imm_s(sp, 7);
                let sp = self.b.ins().band_imm_s(sp, 7);
                self.b.ins().istore8(mem(), sp, self.mcu, self.at.sp);
                let depth = self.b.ins().iadd_imm_s(depth, -1);
                self.b.ins().istore8(mem(), depth, self.mcu, self.at.depth);
                let p = self.at_index(sp, 2);
                let to = self.b.ins().uload16(types::I32, mem(), p, self.at.stack);
                if let Insn::Retlw { k } = item.insn {
                    let k = self.b.ins().iconst(types::I32, i64::from(k));
                    self.b.def_var(self.vars.w, k);
                }
                self.b.ins().band_imm_s(to, 0x1FFF)
            }
        };
        self.add_cycles(2);
        let Some(follow) = item.follow else {
            return self.ret(target, false);
        };
        let on = match self.region.items.get(i + 1) {
            Some(n) if n.pc == follow => self.blocks[i + 1],
            _ => self.exit(follow, false),
        };
        let other = self.b.create_block();
        let predicted = self
            .b
            .ins()
            .icmp_imm_s(IntCC::Equal, target, i64::from(follow));
        self.b.ins().brif(predicted, on, &[], other, &[]);
        self.b.switch_to_block(other);
        self.ret(target, false);
    }

    /// A side exit before the instruction at `pc` when `v == bad`.
    fn unless(&mut self, v: Value, bad: i64, pc: u16) {
        let is_bad = self.b.ins().icmp_imm_s(IntCC::Equal, v, bad);
        let side = self.exit(pc, true);
        let go = self.b.create_block();
        self.b.ins().brif(is_bad, side, &[], go, &[]);
        self.b.switch_to_block(go);
    }

    /// A GOTO/CALL target: PCLATH<4:3> and the 11-bit `k`.
    fn page(&mut self, k: u16) -> Value {
        let pclath = self.load_reg(PCLATH);
        let hi = self.b.ins().band_imm_s(pclath, 0x18);
        let hi = self.b.ins().ishl_imm_s(hi, 8);
        let t = self.b.ins().bor_imm_s(hi, i64::from(k & 0x7FF));
        self.b.ins().band_imm_s(t, 0x1FFF)
    }
}

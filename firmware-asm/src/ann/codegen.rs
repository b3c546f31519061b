//! PIC16F877A assembly generator for the fixed-point forward pass.
//!
//! See [`generate_asm`] for the contract of the generated code.

use super::chip::{Chip, RunError};
use super::fixed::{tanh_table, FixedNet, FixedTrace, THRESHOLD_Q};
use super::pic::{bit, render, sfr, Dst, Ins, Item, Lit, Reg, Section};
use super::{N_IN, N_OUT};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use thiserror::Error;

/// Where the generated code and data go.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CodegenOptions {
    /// First data address of the ANN's `cblock` (full 9-bit address). The
    /// whole block ([`ram_size`] bytes) must lie inside one bank's general
    /// purpose RAM: 0x020–0x07F, 0x0A0–0x0EF, 0x110–0x16F or 0x190–0x1EF.
    /// Default 0x040 (bank 0).
    pub ram_base: u16,
    /// Program address of the 256-word tanh `retlw` table; must be a
    /// multiple of 0x100 (so the table never crosses a 256-word boundary)
    /// below 0x2000. Default 0x0700 (last 256 words of page 0).
    pub table_org: u16,
    /// Program address of the routines, or `None` to place them at the
    /// current location of the including file. The routines must not
    /// straddle a 2K page boundary (checked when an address is given).
    pub code_org: Option<u16>,
}

impl Default for CodegenOptions {
    fn default() -> Self {
        CodegenOptions {
            ram_base: 0x040,
            table_org: 0x0700,
            code_org: None,
        }
    }
}

/// Why code could not be generated.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum CodegenError {
    /// The RAM block does not fit one bank's general purpose RAM.
    #[error("ANN RAM 0x{base:03X}..0x{end:03X} is not inside one bank's general purpose RAM")]
    BadRam {
        /// Requested base.
        base: u16,
        /// One past the last byte.
        end: u16,
    },
    /// The table origin is not 256-aligned or out of program memory.
    #[error("table org 0x{0:04X} must be a multiple of 0x100 below 0x2000")]
    BadTableOrg(u16),
    /// The routines straddle a 2K page, overlap the table, or leave memory.
    #[error("bad code placement: {0}")]
    Placement(String),
    /// The standalone test program's constraints are not met.
    #[error("standalone program: {0}")]
    Standalone(String),
    /// Internal check of the generated code on the emulated chip failed.
    #[error("generated code failed the host check: {0}")]
    Check(String),
}

/// Bytes of RAM the generated code uses for `hidden` hidden units:
/// `22 + 4·hidden`.
pub fn ram_size(hidden: usize) -> usize {
    22 + 4 * hidden
}

/// The RAM symbols in `cblock` order, for `hidden` hidden units.
pub fn ram_symbols(hidden: usize) -> Vec<String> {
    let mut v = vec!["ann_in".to_string(), "ann_dec".to_string()];
    for j in 0..hidden {
        for s in ["_lo", "_hi", "_idx", ""] {
            v.push(format!("ann_h{j}{s}"));
        }
    }
    for k in 0..N_OUT {
        for s in ["_lo", "_hi", "_idx", ""] {
            v.push(format!("ann_o{k}{s}"));
        }
    }
    for s in ["mx", "mb", "ml", "mh", "tl", "th", "tmp", "best"] {
        v.push(format!("ann_{s}"));
    }
    v
}

fn gpr_ok(base: u16, end: u16) -> bool {
    [
        (0x020, 0x080),
        (0x0A0, 0x0F0),
        (0x110, 0x170),
        (0x190, 0x1F0),
    ]
    .iter()
    .any(|&(lo, hi)| base >= lo && end <= hi)
}

/// Facts about one generated build, computed by running the generated
/// instructions on the emulated chip (`chip.rs`) for all 32 inputs.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AnnCodeInfo {
    /// Data address of each RAM symbol.
    pub ram: BTreeMap<String, u16>,
    /// RAM bytes used.
    pub ram_bytes: usize,
    /// Program words of the routines (`ann_forward`, `ann_mul`, `ann_tanh`).
    pub code_words: usize,
    /// Program words of the tanh table (256).
    pub table_words: usize,
    /// Cycles of `ann_forward` for each input pattern, from its first
    /// instruction through its `return` (excluding the caller's `call`).
    pub cycles: [u64; 32],
    /// Largest entry of `cycles`.
    pub worst_cycles: u64,
    /// Smallest entry of `cycles`.
    pub best_cycles: u64,
    /// Hardware stack levels used, counting the caller's `call`.
    pub stack_levels: usize,
}

struct Gen {
    ram: BTreeMap<String, u16>,
    items: Vec<Item>,
    label_no: usize,
}

impl Gen {
    fn r(&self, name: &str) -> Reg {
        Reg::new(name, self.ram[name])
    }
    fn i(&mut self, ins: Ins) {
        self.items.push(Item::Ins(ins, None));
    }
    fn ic(&mut self, ins: Ins, c: &str) {
        self.items.push(Item::Ins(ins, Some(c.to_string())));
    }
    fn label(&mut self, l: &str) {
        self.items.push(Item::Label(l.to_string()));
    }
    fn comment(&mut self, c: &str) {
        self.items.push(Item::Comment(c.to_string()));
    }
    fn fresh(&mut self, stem: &str) -> String {
        self.label_no += 1;
        format!("ann_{stem}{}", self.label_no)
    }
}

fn status() -> Reg {
    Reg::new("STATUS", sfr::STATUS)
}
fn pclath() -> Reg {
    Reg::new("PCLATH", sfr::PCLATH)
}

/// `W <- sat8(HI:LO)` then `movwf IDX`.
fn emit_sat(g: &mut Gen, lo: &Reg, hi: &Reg, idx: &Reg) {
    use Ins::*;
    let ovf = g.fresh("sat_ovf");
    let done = g.fresh("sat_done");
    g.ic(Movf(hi.clone(), Dst::W), "saturate to -128..127:");
    g.ic(Btfsc(lo.clone(), 7), "fits iff hi + lo<7> == 0 (mod 256)");
    g.i(Addlw(1));
    g.i(Btfss(status(), bit::Z));
    g.i(Goto(ovf.clone()));
    g.i(Movf(lo.clone(), Dst::W));
    g.i(Goto(done.clone()));
    g.label(&ovf);
    g.ic(Movlw(Lit::V(0x7F)), "too big: +127 or -128 by sign");
    g.i(Btfsc(hi.clone(), 7));
    g.i(Movlw(Lit::V(0x80)));
    g.label(&done);
    g.i(Movwf(idx.clone()));
}

/// `ACT <- TANH[W]` (W holds the index just stored by [`emit_sat`]) and
/// restore PCLATH to the code page.
fn emit_lookup(g: &mut Gen, act: &Reg) {
    use Ins::*;
    g.ic(
        Call("ann_tanh".into()),
        "W = TANH[W]; leaves PCLATH = table page",
    );
    g.i(Movwf(act.clone()));
    g.i(Movlw(Lit::High("ann_forward".into())));
    g.ic(Movwf(pclath()), "back to this code's page");
}

fn layout_ram(hidden: usize, base: u16) -> Result<BTreeMap<String, u16>, CodegenError> {
    let end = base as usize + ram_size(hidden);
    if end > 0x200 || !gpr_ok(base, end as u16) {
        return Err(CodegenError::BadRam {
            base,
            end: end.min(0xFFFF) as u16,
        });
    }
    Ok(ram_symbols(hidden)
        .into_iter()
        .enumerate()
        .map(|(i, s)| (s, base + i as u16))
        .collect())
}

/// `ann_forward` (the hidden layer, the outputs, the decision) and its
/// two routines `ann_mul` and `ann_tanh`, for `net` with its RAM at
/// `ram` (in the bank of `ram_base`).
fn forward_items(net: &FixedNet, ram: &BTreeMap<String, u16>, ram_base: u16) -> Vec<Item> {
    use Ins::*;
    let mut g = Gen {
        ram: ram.clone(),
        items: Vec::new(),
        label_no: 0,
    };
    g.label("ann_forward");
    let bank = ram_base >> 7;
    let rp = |b: u16, ins_set: bool| {
        if ins_set {
            Bsf(status(), b as u8)
        } else {
            Bcf(status(), b as u8)
        }
    };
    g.ic(
        rp(u16::from(bit::RP0), bank & 1 != 0),
        "select the bank of the ANN RAM",
    );
    g.i(rp(u16::from(bit::RP1), bank & 2 != 0));
    emit_hidden(&mut g, net);
    emit_output_sums(&mut g, net);
    emit_output_activations(&mut g);
    emit_decision(&mut g);
    g.i(Return);
    emit_mul(&mut g);
    emit_tanh(&mut g);
    g.items
}

/// Each hidden unit: acc = bias + the weights of the set inputs, in
/// constant time, then `h_j = TANH[sat8(acc)]`.
fn emit_hidden(g: &mut Gen, net: &FixedNet) {
    use Ins::*;
    let st = status();
    let input = g.r("ann_in");
    for j in 0..net.hidden() {
        let lo = g.r(&format!("ann_h{j}_lo"));
        let hi = g.r(&format!("ann_h{j}_hi"));
        let b = net.hidden_bias[j];
        g.comment("");
        g.comment(&format!(
            "hidden {j}: acc = bias + sum of weights of the set inputs (Q3.4), constant time"
        ));
        g.ic(Movlw(Lit::V(b as u8)), &format!("bias {b}"));
        g.i(Movwf(lo.clone()));
        g.i(Movlw(Lit::V(if b < 0 { 0xFF } else { 0 })));
        g.i(Movwf(hi.clone()));
        for i in 0..N_IN {
            let w = net.hidden_w[j][i];
            if w == 0 {
                continue;
            }
            let inbit = (4 - i) as u8;
            let mag = (i16::from(w)).unsigned_abs() as u8;
            g.ic(Movlw(Lit::V(mag)), &format!("w_X{} = {w}", i + 1));
            g.i(Btfss(input.clone(), inbit));
            g.ic(Movlw(Lit::V(0)), &format!("X{} = 0: add nothing", i + 1));
            if w > 0 {
                g.i(Addwf(lo.clone(), Dst::F));
                g.i(Btfsc(st.clone(), bit::C));
                g.i(Incf(hi.clone(), Dst::F));
            } else {
                g.i(Subwf(lo.clone(), Dst::F));
                g.i(Btfss(st.clone(), bit::C));
                g.i(Decf(hi.clone(), Dst::F));
            }
        }
        let idx = g.r(&format!("ann_h{j}_idx"));
        let act = g.r(&format!("ann_h{j}"));
        emit_sat(g, &lo, &hi, &idx);
        emit_lookup(g, &act);
    }
}

/// Each output: acc = 128 * bias + sum over j of h_j * u_kj (Q4.11).
fn emit_output_sums(g: &mut Gen, net: &FixedNet) {
    use Ins::*;
    let st = status();
    g.comment("");
    g.comment("outputs: acc = 128*bias + sum_j h_j * u_kj (Q4.11)");
    for k in 0..N_OUT {
        let v = (i16::from(net.out_bias[k]) * 128) as u16;
        g.ic(
            Movlw(Lit::V(v as u8)),
            &format!("o{k} bias {} * 128", net.out_bias[k]),
        );
        g.i(Movwf(g.r(&format!("ann_o{k}_lo"))));
        g.i(Movlw(Lit::V((v >> 8) as u8)));
        g.i(Movwf(g.r(&format!("ann_o{k}_hi"))));
    }
    let (mx, ml, mh) = (g.r("ann_mx"), g.r("ann_ml"), g.r("ann_mh"));
    for j in 0..net.hidden() {
        if net.out_w.iter().all(|u| u[j] == 0) {
            continue;
        }
        g.i(Movf(g.r(&format!("ann_h{j}")), Dst::W));
        g.ic(Movwf(mx.clone()), &format!("multiplicand h{j}"));
        for k in 0..N_OUT {
            let u = net.out_w[k][j];
            if u == 0 {
                continue;
            }
            let lo = g.r(&format!("ann_o{k}_lo"));
            let hi = g.r(&format!("ann_o{k}_hi"));
            g.ic(Movlw(Lit::V(u as u8)), &format!("u[o{k}][h{j}] = {u}"));
            g.ic(Call("ann_mul".into()), "ann_mh:ann_ml = h * u");
            g.i(Movf(ml.clone(), Dst::W));
            g.i(Addwf(lo.clone(), Dst::F));
            g.i(Btfsc(st.clone(), bit::C));
            g.i(Incf(hi.clone(), Dst::F));
            g.i(Movf(mh.clone(), Dst::W));
            g.i(Addwf(hi.clone(), Dst::F));
        }
    }
}

/// Each output's activation: `o_k = TANH[sat8(acc >> 7)]`.
fn emit_output_activations(g: &mut Gen) {
    use Ins::*;
    let (tl, th) = (g.r("ann_tl"), g.r("ann_th"));
    for k in 0..N_OUT {
        let lo = g.r(&format!("ann_o{k}_lo"));
        let hi = g.r(&format!("ann_o{k}_hi"));
        let idx = g.r(&format!("ann_o{k}_idx"));
        let act = g.r(&format!("ann_o{k}"));
        g.comment("");
        g.comment(&format!("o{k}: idx = sat8(acc >> 7), o{k} = TANH[idx]"));
        g.ic(Rlf(lo.clone(), Dst::W), "C = acc<7>");
        g.ic(Rlf(hi.clone(), Dst::W), "W = acc<14:7>");
        g.i(Movwf(tl.clone()));
        g.i(Clrf(th.clone()));
        g.i(Btfsc(hi.clone(), 7));
        g.ic(Decf(th.clone(), Dst::F), "th:tl = acc >> 7 (sign-extended)");
        emit_sat(g, &tl, &th, &idx);
        emit_lookup(g, &act);
    }
}

/// The decision: the largest `o_k` above the threshold wins (ties S > L >
/// R); none: 3.
fn emit_decision(g: &mut Gen) {
    use Ins::*;
    let st = status();
    g.comment("");
    g.comment(&format!(
        "decision: largest o_k > {THRESHOLD_Q} wins, ties S > L > R, none -> 3"
    ));
    let best = g.r("ann_best");
    let dec = g.r("ann_dec");
    g.i(Movlw(Lit::V(3)));
    g.i(Movwf(dec.clone()));
    g.ic(
        Movlw(Lit::V((THRESHOLD_Q as u8) + 1)),
        "ann_best = smallest value that beats the current choice",
    );
    g.i(Movwf(best.clone()));
    for k in 0..N_OUT {
        let act = g.r(&format!("ann_o{k}"));
        let next = g.fresh("dec_next");
        g.ic(Btfsc(act.clone(), 7), "negative: never a candidate");
        g.i(Goto(next.clone()));
        g.i(Movf(best.clone(), Dst::W));
        g.ic(Subwf(act.clone(), Dst::W), "C = (o >= best)");
        g.i(Btfss(st.clone(), bit::C));
        g.i(Goto(next.clone()));
        g.i(Movlw(Lit::V(k as u8)));
        g.i(Movwf(dec.clone()));
        g.i(Incf(act.clone(), Dst::W));
        g.i(Movwf(best.clone()));
        g.label(&next);
    }
}

/// `ann_mul`: signed 8x8 multiply, 45 cycles with the return.
fn emit_mul(g: &mut Gen) {
    use Ins::*;
    let st = status();
    let (mx, ml, mh) = (g.r("ann_mx"), g.r("ann_ml"), g.r("ann_mh"));
    let mb = g.r("ann_mb");
    g.comment("");
    g.comment("ann_mul: ann_mh:ann_ml = ann_mx * W, both signed 8-bit; 45 cycles incl. return");
    g.comment("unsigned shift-add product, then subtract 256*b if a < 0 and 256*a if b < 0");
    g.label("ann_mul");
    g.i(Movwf(ml.clone()));
    g.i(Movwf(mb.clone()));
    g.i(Clrf(mh.clone()));
    g.i(Movf(mx.clone(), Dst::W));
    g.i(Bcf(st.clone(), bit::C));
    g.i(Rrf(ml.clone(), Dst::F));
    for _ in 0..8 {
        g.i(Btfsc(st.clone(), bit::C));
        g.i(Addwf(mh.clone(), Dst::F));
        g.i(Rrf(mh.clone(), Dst::F));
        g.i(Rrf(ml.clone(), Dst::F));
    }
    g.i(Btfsc(mb.clone(), 7));
    g.i(Subwf(mh.clone(), Dst::F));
    g.i(Movf(mb.clone(), Dst::W));
    g.i(Btfsc(mx.clone(), 7));
    g.i(Subwf(mh.clone(), Dst::F));
    g.i(Return);
}

/// `ann_tanh`: W = TANH[W] through a computed goto into the table.
fn emit_tanh(g: &mut Gen) {
    use Ins::*;
    g.comment("");
    g.comment("ann_tanh: W = TANH[W] via computed goto into the 256-aligned table");
    g.label("ann_tanh");
    let tmp = g.r("ann_tmp");
    g.i(Movwf(tmp.clone()));
    g.i(Movlw(Lit::High("ann_tanh_tab".into())));
    g.i(Movwf(pclath()));
    g.i(Movf(tmp, Dst::W));
    g.ic(Movwf(Reg::new("PCL", sfr::PCL)), "PC = PCLATH:W");
}

fn table_items() -> Vec<Item> {
    let t = tanh_table();
    let mut v = vec![
        Item::Comment(
            "TANH[n] = round(128*tanh(i8(n)/16)) clamped to +-127 (Q3.4 in, Q0.7 out)".into(),
        ),
        Item::Label("ann_tanh_tab".into()),
    ];
    for (n, &e) in t.iter().enumerate() {
        let x = f64::from(n as u8 as i8) / 16.0;
        v.push(Item::Ins(
            Ins::Retlw(e as u8),
            Some(format!("{n:3}: x = {x:+.4} -> {e}")),
        ));
    }
    v
}

/// Validated sections and RAM map of one build.
struct Built {
    ram: BTreeMap<String, u16>,
    code: Section,
    table: Section,
}

fn build(net: &FixedNet, opts: &CodegenOptions) -> Result<Built, CodegenError> {
    if !opts.table_org.is_multiple_of(0x100) || opts.table_org >= 0x2000 {
        return Err(CodegenError::BadTableOrg(opts.table_org));
    }
    let ram = layout_ram(net.hidden(), opts.ram_base)?;
    let code = Section {
        org: opts.code_org,
        items: forward_items(net, &ram, opts.ram_base),
    };
    let words = code.words() as u32;
    if let Some(o) = opts.code_org {
        let (o, end) = (u32::from(o), u32::from(o) + words);
        let (t0, t1) = (u32::from(opts.table_org), u32::from(opts.table_org) + 0x100);
        if end > 0x2000 {
            return Err(CodegenError::Placement("routines run past 0x1FFF".into()));
        }
        if o / 0x800 != (end - 1) / 0x800 {
            return Err(CodegenError::Placement(format!(
                "routines 0x{o:04X}..0x{end:04X} straddle a 2K page boundary"
            )));
        }
        if o < t1 && t0 < end {
            return Err(CodegenError::Placement("routines overlap the table".into()));
        }
    }
    Ok(Built {
        ram,
        code,
        table: Section {
            org: Some(opts.table_org),
            items: table_items(),
        },
    })
}

/// Reads a [`FixedTrace`] back from data memory.
fn read_trace(m: &Chip, ram: &BTreeMap<String, u16>, hn: usize, pattern: u8) -> FixedTrace {
    let b = |n: &str| m.peek(ram[n]);
    let w = |n: &str| i16::from_le_bytes([b(&format!("{n}_lo")), b(&format!("{n}_hi"))]);
    FixedTrace {
        pattern,
        hidden_acc: (0..hn).map(|j| w(&format!("ann_h{j}"))).collect(),
        hidden_idx: (0..hn).map(|j| b(&format!("ann_h{j}_idx")) as i8).collect(),
        hidden_act: (0..hn).map(|j| b(&format!("ann_h{j}")) as i8).collect(),
        out_acc: std::array::from_fn(|k| w(&format!("ann_o{k}"))),
        out_idx: std::array::from_fn(|k| b(&format!("ann_o{k}_idx")) as i8),
        out_act: std::array::from_fn(|k| b(&format!("ann_o{k}")) as i8),
        decision: super::Decision::from_code(b("ann_dec")).unwrap_or(super::Decision::NoMovement),
    }
}

fn sim_err(e: RunError) -> CodegenError {
    CodegenError::Check(format!("{e:?}"))
}

/// The processor lines every program run for a check starts with.
const HEADER: &str = "        list    p=16f877a\n        #include <p16f877a.inc>\n";

/// Runs the generated routines on the emulated chip (`chip.rs`: the text
/// assembled by picsim's assembler) for all 32 inputs,
/// checks every RAM intermediate against [`FixedNet::forward`], and
/// returns sizes and cycle counts. `assume_code_org` places the routines
/// for the run when `opts.code_org` is `None` (the cycle count does not
/// depend on the placement).
pub fn analyze(net: &FixedNet, opts: &CodegenOptions) -> Result<AnnCodeInfo, CodegenError> {
    let b = build(net, opts)?;
    let code_words = b.code.words();
    let assume = opts
        .code_org
        .unwrap_or(if opts.table_org >= 0x100 + code_words as u16 {
            // just below the table if it fits, else right after it
            opts.table_org - code_words as u16
        } else {
            opts.table_org + 0x100
        });
    let mut code = b.code.clone();
    code.org = Some(assume);
    // A harness at the reset vector: `call ann_forward`, whose return lands
    // on `ann_ret` (the run's stop).
    let harness = Section {
        org: Some(0),
        items: vec![
            Item::Label("ann_call".into()),
            Item::Ins(Ins::Call("ann_forward".into()), None),
            Item::Label("ann_ret".into()),
            Item::Ins(Ins::Goto("ann_ret".into()), None),
        ],
    };
    let text = format!(
        "{HEADER}        __config _HS_OSC & _WDT_OFF & _LVP_OFF\n{}{}        end\n",
        cblock_text(&b.ram, net.hidden(), opts.ram_base),
        render(&[harness, code, b.table.clone()])
    );
    let mut m = Chip::assemble("ann_check.asm", &text).map_err(sim_err)?;
    let (call, ret) = (
        m.label("ann_call").map_err(sim_err)?,
        m.label("ann_ret").map_err(sim_err)?,
    );
    let forward = m.label("ann_forward").map_err(sim_err)?;
    let mut cycles = [0u64; 32];
    for p in 0..32u8 {
        // Garbage in every ANN byte but the input, and in STATUS/W.
        for (i, a) in b.ram.values().enumerate() {
            m.poke(
                *a,
                0xA5u8
                    .wrapping_add((i as u8).wrapping_mul(37))
                    .wrapping_add(p),
            );
        }
        m.poke(b.ram["ann_in"], p | 0xE0);
        m.poke(sfr::STATUS, 0x18 | ((p & 3) << 5) | (p & 1));
        // The caller's `pagesel` (the routine's page in PCLATH<4:3>).
        m.poke(sfr::PCLATH, (forward >> 8) as u8);
        m.set_w(p.wrapping_mul(91));
        // From the first instruction through the `return`: the harness's
        // 2-cycle CALL is not the routine's.
        cycles[usize::from(p)] = m.run(call, ret, 100_000).map_err(sim_err)? - 2;
        let got = read_trace(&m, &b.ram, net.hidden(), p);
        let want = net.forward(p);
        if got != want {
            return Err(CodegenError::Check(format!(
                "input {p:05b}: firmware {got:?} != model {want:?}"
            )));
        }
        if m.peek(b.ram["ann_dec"]) != want.decision.code() {
            return Err(CodegenError::Check(format!("input {p:05b}: bad ann_dec")));
        }
        if m.peek(b.ram["ann_in"]) != p | 0xE0 {
            return Err(CodegenError::Check("ann_in was modified".into()));
        }
    }
    Ok(AnnCodeInfo {
        ram_bytes: b.ram.len(),
        ram: b.ram,
        code_words,
        table_words: 256,
        cycles,
        worst_cycles: *cycles.iter().max().expect("32 entries"),
        best_cycles: *cycles.iter().min().expect("32 entries"),
        stack_levels: m.max_depth(),
    })
}

fn contract_text(net: &FixedNet, opts: &CodegenOptions, info: &AnnCodeInfo) -> String {
    let hn = net.hidden();
    let mut s = String::new();
    let line = |s: &mut String, t: &str| {
        let _ = writeln!(s, "; {t}");
    };
    line(
        &mut s,
        "=====================================================================",
    );
    line(
        &mut s,
        &format!("ann.inc -- 5-{hn}-3 tanh network forward pass, generated by picsim"),
    );
    line(
        &mut s,
        "(firmware-asm/src/ann). Do not edit; regenerate from ann/weights.txt.",
    );
    line(&mut s, "");
    line(&mut s, "CONTRACT");
    line(
        &mut s,
        "  call ann_forward with the five sensor bits in ann_in:",
    );
    line(
        &mut s,
        "    bit4 = X1 (-90 deg), bit3 = X2 (-45), bit2 = X3 (0), bit1 = X4 (+45),",
    );
    line(
        &mut s,
        "    bit0 = X5 (+90); 1 = obstacle. Bits 7..5 are ignored; ann_in is not changed.",
    );
    line(
        &mut s,
        "  returns ann_dec = 0 straight 'S', 1 left 'L', 2 right 'R', 3 no movement 'X'.",
    );
    line(
        &mut s,
        "  Rule: output k is a candidate if ann_o<k> > 102 (i.e. > 0.8 in Q0.7);",
    );
    line(
        &mut s,
        "  the largest candidate wins, equal values: S before L before R; none -> 3.",
    );
    line(
        &mut s,
        "  Caller: PCLATH<4:3> must select ann_forward's page (pagesel) before the call.",
    );
    line(
        &mut s,
        "  On return: W, STATUS C/DC/Z and all ann_* bytes clobbered; RP1:RP0 select the",
    );
    line(
        &mut s,
        &format!(
            "  ANN RAM bank ({}); PCLATH = high(ann_forward). FSR, IRP, INDF untouched.",
            opts.ram_base >> 7
        ),
    );
    line(
        &mut s,
        &format!(
            "  Stack: {} levels including the caller's call. No interrupts are",
            info.stack_levels
        ),
    );
    line(
        &mut s,
        "  disabled; an ISR must save W/STATUS/PCLATH and must not use ann_* bytes.",
    );
    line(
        &mut s,
        "  Cycles (first instruction .. return, excluding the caller's 2-cycle call):",
    );
    line(
        &mut s,
        &format!(
            "    worst {}, best {} (emulated chip, all 32 inputs).",
            info.worst_cycles, info.best_cycles
        ),
    );
    line(&mut s, "");
    line(&mut s, "NUMBER FORMATS (two's complement)");
    line(
        &mut s,
        "  weights/biases Q3.4 (q/16); hidden acc 16-bit Q11.4; idx 8-bit Q3.4 saturated;",
    );
    line(
        &mut s,
        "  activations Q0.7 (a/128, -127..127); output acc 16-bit Q4.11 (acc/2048).",
    );
    line(
        &mut s,
        "  hidden j: acc = b_j + sum of w_ji over set inputs; idx = sat8(acc); h = TANH[idx]",
    );
    line(
        &mut s,
        "  output k: acc = 128*b_k + sum_j h_j*u_kj; idx = sat8(acc >> 7); o = TANH[idx]",
    );
    line(&mut s, "");
    line(
        &mut s,
        &format!(
            "RAM ({} bytes, cblock at 0x{:03X}); multi-byte values little-endian:",
            info.ram_bytes, opts.ram_base
        ),
    );
    line(
        &mut s,
        "  ann_in, ann_dec                 input bits, decision code",
    );
    line(
        &mut s,
        "  ann_h<j>_lo/_hi  ann_h<j>_idx   hidden accumulator (Q11.4), saturated index",
    );
    line(
        &mut s,
        "  ann_h<j>                        hidden activation (Q0.7)",
    );
    line(
        &mut s,
        "  ann_o<k>_lo/_hi  ann_o<k>_idx   output accumulator (Q4.11), saturated index",
    );
    line(
        &mut s,
        "  ann_o<k>                        output activation (Q0.7); k = 0 S, 1 L, 2 R",
    );
    line(
        &mut s,
        "  ann_mx ann_mb ann_ml ann_mh ann_tl ann_th ann_tmp ann_best   scratch",
    );
    line(&mut s, "");
    line(
        &mut s,
        &format!(
            "ROM: routines {} words ({}), table 256 words at 0x{:04X} (256-aligned).",
            info.code_words,
            match opts.code_org {
                Some(o) => format!("org 0x{o:04X}"),
                None => "at the including file's current location".into(),
            },
            opts.table_org
        ),
    );
    line(
        &mut s,
        "  The routines must not straddle a 2K page. This file sets org for the table,",
    );
    line(
        &mut s,
        "  so include it last (before `end`) or follow it with your own org.",
    );
    line(&mut s, "  No org 0, no __config, no end in this file.");
    line(
        &mut s,
        "=====================================================================",
    );
    s
}

fn cblock_text(ram: &BTreeMap<String, u16>, hidden: usize, base: u16) -> String {
    let mut s = format!("        cblock  0x{base:03X}\n");
    for n in ram_symbols(hidden) {
        let _ = writeln!(s, "        {n:<16}; 0x{:03X}", ram[&n]);
    }
    s.push_str("        endc\n");
    s
}

/// Generates the includable `ann.inc` text for `net`.
///
/// The text is gpasm-compatible PIC16F877A assembly with a `cblock` for
/// the RAM at `opts.ram_base`, the routines `ann_forward` (entry),
/// `ann_mul` and `ann_tanh` (internal), and the 256-word `retlw` table
/// `ann_tanh_tab` at `opts.table_org`. It contains no `org 0`, no
/// `__config`, no `end`, no `list`/`#include` of the processor header
/// (the including file provides `p16f877a.inc`). The full contract is
/// written at the top of the generated file (see also [`analyze`]).
///
/// Before returning, the generated instructions are run on the emulated
/// chip for all 32 inputs and compared byte for byte with
/// [`FixedNet::forward`]; any difference is a [`CodegenError::Check`].
pub fn generate_asm(net: &FixedNet, opts: &CodegenOptions) -> Result<String, CodegenError> {
    let info = analyze(net, opts)?;
    let b = build(net, opts)?;
    let mut s = contract_text(net, opts, &info);
    s.push('\n');
    s.push_str(&cblock_text(&b.ram, net.hidden(), opts.ram_base));
    s.push('\n');
    s.push_str(&render(&[b.code, b.table]));
    Ok(s)
}

/// The standalone test program and where it leaves its results.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TestProgram {
    /// Complete gpasm source (`list`, `#include <p16f877a.inc>`,
    /// `__config`, org 0 reset vector, ..., `end`).
    pub asm: String,
    /// Names of the bytes of one result record, in order:
    /// `ann_dec`, `ann_h0` .. `ann_h<H-1>`, `ann_o0`, `ann_o1`, `ann_o2`.
    pub record_fields: Vec<String>,
    /// Data address of the record of input pattern `p` (`record_base[p] +
    /// i` holds field `i`).
    pub record_base: [u16; 32],
    /// Data address of the loop counter, which is 32 when the program
    /// reaches `done`.
    pub counter_addr: u16,
    /// Cycles from reset until the first execution of `done`, as counted
    /// on the emulated chip.
    pub cycles_to_done: u64,
    /// Program address of the `done: goto done` loop.
    pub done_addr: u16,
    /// Program address of `ann_forward`.
    pub forward_addr: u16,
    /// Every occupied program address (sorted), excluding the
    /// configuration word.
    pub words: Vec<u16>,
}

impl TestProgram {
    /// The `(address, value)` pairs that must be in data memory when the
    /// program sits at `done`, according to the host model `net`.
    pub fn expected_ram(&self, net: &FixedNet) -> Vec<(u16, u8)> {
        let mut v = Vec::new();
        for p in 0..32u8 {
            let t = net.forward(p);
            let mut bytes = vec![t.decision.code()];
            bytes.extend(t.hidden_act.iter().map(|&a| a as u8));
            bytes.extend(t.out_act.iter().map(|&a| a as u8));
            for (i, by) in bytes.into_iter().enumerate() {
                v.push((self.record_base[usize::from(p)] + i as u16, by));
            }
        }
        v.push((self.counter_addr, 32));
        v
    }
}

fn put(v: &mut Vec<Item>, i: Ins) {
    v.push(Item::Ins(i, None));
}

/// Test-program loop counter (common RAM).
const TST_I: u16 = 0x70;
/// Test-program per-region count (common RAM).
const TST_N: u16 = 0x71;

/// Wraps [`generate_asm`]'s code into a standalone program: reset vector at
/// 0, a loop over all 32 input patterns that calls `ann_forward` and stores
/// for each pattern a record (`ann_dec`, hidden activations, output
/// activations) via FSR into banks 1–3 (0x0A0–0x0EF, 0x110–0x16F,
/// 0x190–0x1EF; see [`TestProgram::record_base`]), then `done: goto done`.
/// The ANN RAM must be in bank 0 below 0x70 (0x70/0x71 hold the
/// counters). The routines go right after the main loop unless
/// `opts.code_org` says otherwise.
///
/// The program is assembled and run on the emulated chip from reset to
/// `done` and its records are checked against [`FixedNet::forward`].
pub fn standalone_test_program(
    net: &FixedNet,
    opts: &CodegenOptions,
) -> Result<TestProgram, CodegenError> {
    use Ins::*;
    let hn = net.hidden();
    if opts.ram_base as usize + ram_size(hn) > TST_I as usize {
        return Err(CodegenError::Standalone(
            "ANN RAM must be in bank 0 below 0x070".into(),
        ));
    }
    let b = build(net, opts)?;
    let rec = 1 + hn + N_OUT;
    // (IRP, FSR start, capacity in bytes, data address of first byte)
    let regions: [(bool, u8, usize, u16); 3] = [
        (false, 0xA0, 80, 0x0A0),
        (true, 0x10, 96, 0x110),
        (true, 0x90, 96, 0x190),
    ];
    let mut record_base = [0u16; 32];
    let mut plan = Vec::new();
    let mut next = 0usize;
    for &(irp, fsr, cap, addr) in &regions {
        let n = (cap / rec).min(32 - next);
        for r in 0..n {
            record_base[next + r] = addr + (r * rec) as u16;
        }
        if n > 0 {
            plan.push((irp, fsr, n));
        }
        next += n;
    }
    if next < 32 {
        return Err(CodegenError::Standalone(format!(
            "32 records of {rec} bytes do not fit banks 1-3"
        )));
    }
    let st = status();
    let tst_i = Reg::new("tst_i", TST_I);
    let tst_n = Reg::new("tst_n", TST_N);
    let fsr = Reg::new("FSR", sfr::FSR);
    let indf = Reg::new("INDF", sfr::INDF);
    let mut fields = vec!["ann_dec".to_string()];
    fields.extend((0..hn).map(|j| format!("ann_h{j}")));
    fields.extend((0..N_OUT).map(|k| format!("ann_o{k}")));
    let mut main = vec![Item::Label("tst_main".into())];
    put(&mut main, Clrf(tst_i.clone()));
    for (ri, &(irp, f, n)) in plan.iter().enumerate() {
        let lbl = format!("tst_loop{ri}");
        put(
            &mut main,
            if irp {
                Bsf(st.clone(), bit::IRP)
            } else {
                Bcf(st.clone(), bit::IRP)
            },
        );
        put(&mut main, Movlw(Lit::V(f)));
        put(&mut main, Movwf(fsr.clone()));
        put(&mut main, Movlw(Lit::V(n as u8)));
        put(&mut main, Movwf(tst_n.clone()));
        main.push(Item::Label(lbl.clone()));
        put(&mut main, Bcf(st.clone(), bit::RP0));
        put(&mut main, Bcf(st.clone(), bit::RP1));
        put(&mut main, Movf(tst_i.clone(), Dst::W));
        put(&mut main, Movwf(Reg::new("ann_in", b.ram["ann_in"])));
        put(&mut main, Movlw(Lit::High("ann_forward".into())));
        put(&mut main, Movwf(pclath()));
        put(&mut main, Call("ann_forward".into()));
        put(&mut main, Clrf(pclath()));
        put(&mut main, Bcf(st.clone(), bit::RP0));
        put(&mut main, Bcf(st.clone(), bit::RP1));
        for name in &fields {
            put(&mut main, Movf(Reg::new(name, b.ram[name]), Dst::W));
            put(&mut main, Movwf(indf.clone()));
            put(&mut main, Incf(fsr.clone(), Dst::F));
        }
        put(&mut main, Incf(tst_i.clone(), Dst::F));
        put(&mut main, Decfsz(tst_n.clone(), Dst::F));
        put(&mut main, Goto(lbl));
    }
    main.push(Item::Label("done".into()));
    main.push(Item::Ins(Goto("done".into()), None));
    let reset = Section {
        org: Some(0),
        items: vec![
            Item::Label("reset".into()),
            Item::Ins(Clrf(pclath()), None),
            Item::Ins(Goto("tst_main".into()), None),
        ],
    };
    let isr = Section {
        org: Some(4),
        items: vec![
            Item::Comment("interrupts are never enabled".into()),
            Item::Ins(Retfie, None),
        ],
    };
    let main = Section {
        org: None,
        items: main,
    };
    let main_end = 5 + main.words() as u32;
    if main_end > 0x800 {
        return Err(CodegenError::Standalone("main loop leaves page 0".into()));
    }
    let code_start = opts.code_org.map_or(main_end, u32::from);
    let code_end = code_start + b.code.words() as u32;
    let t0 = u32::from(opts.table_org);
    if code_start / 0x800 != (code_end - 1) / 0x800
        || (code_start < t0 + 0x100 && t0 < code_end)
        || (t0 < main_end)
        || code_end > 0x2000
    {
        return Err(CodegenError::Standalone(format!(
            "routines at 0x{code_start:04X}..0x{code_end:04X} collide with the table at 0x{t0:04X}, \
             the main loop, or a page boundary"
        )));
    }
    let sections = [reset, isr, main, b.code.clone(), b.table.clone()];
    let info = analyze(net, opts)?;
    // The program without its opening comment (which gives the cycles the
    // run below measures): what is assembled and run.
    let mut body = String::new();
    body.push_str(HEADER);
    body.push_str("        __config _HS_OSC & _WDT_OFF & _PWRTE_ON & _BODEN_OFF & _LVP_OFF & _CPD_OFF & _WRT_OFF & _DEBUG_OFF & _CP_OFF\n\n");
    let _ = writeln!(body, "tst_i   equ     0x{TST_I:03X}");
    let _ = writeln!(body, "tst_n   equ     0x{TST_N:03X}\n");
    body.push_str(&contract_text(net, opts, &info));
    body.push('\n');
    body.push_str(&cblock_text(&b.ram, hn, opts.ram_base));
    body.push('\n');
    body.push_str(&render(&sections));
    body.push_str("\n        end\n");
    let mut m = Chip::assemble("ann_test.asm", &body).map_err(sim_err)?;
    let done = m.label("done").map_err(sim_err)?;
    let cycles_to_done = m.run(0, done, 1_000_000).map_err(sim_err)?;
    let prog = TestProgram {
        asm: String::new(),
        record_fields: fields,
        record_base,
        counter_addr: TST_I,
        cycles_to_done,
        done_addr: done,
        forward_addr: m.label("ann_forward").map_err(sim_err)?,
        words: m.words().into_iter().filter(|&a| a < 0x2000).collect(),
    };
    for (a, v) in prog.expected_ram(net) {
        if m.peek(a) != v {
            return Err(CodegenError::Check(format!(
                "standalone: RAM 0x{a:03X} = {} but the model says {v}",
                m.peek(a)
            )));
        }
    }
    let mut s = String::new();
    s.push_str("; Standalone exhaustive test of ann_forward, generated by picsim.\n");
    s.push_str(
        "; For each input p = 0..31 (in order) it calls ann_forward and stores the record\n",
    );
    let _ = writeln!(s, ";   {}", prog.record_fields.join(", "));
    s.push_str("; (one byte each) at the address below; then it loops at `done`.\n");
    let _ = writeln!(
        s,
        "; tst_i (0x{TST_I:03X}) = 32 at done. Cycles from reset to done: {cycles_to_done}.",
    );
    for (p, a) in record_base.iter().enumerate() {
        let _ = writeln!(s, ";   input {p:05b} -> 0x{a:03X}");
    }
    s.push('\n');
    s.push_str(&body);
    Ok(TestProgram { asm: s, ..prog })
}

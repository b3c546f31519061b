//! The generated PIC assembly: contract, host check, gpasm, emulator.

use picsim_emulator::isa::{encode, Insn};
use picsim_emulator::{loader, Mcu, McuOptions, StopReason};
use picsim_firmware_asm::ann::*;
use std::path::PathBuf;
use std::process::Command;

/// Worst-case cycles of `ann_forward` for the committed weights with the
/// default options (first instruction through `return`).
const WORST_CYCLES: u64 = 542;

fn fixed() -> FixedNet {
    let p = concat!(env!("CARGO_MANIFEST_DIR"), "/ann/weights.txt");
    quantize(&parse_weights(&std::fs::read_to_string(p).unwrap()).unwrap()).unwrap()
}

fn placements() -> Vec<CodegenOptions> {
    vec![
        CodegenOptions::default(),
        // Routines in page 2, table in page 3, RAM at the bottom of bank 0:
        // only correct if PCLATH is handled around the table jump.
        CodegenOptions {
            ram_base: 0x20,
            table_org: 0x1F00,
            code_org: Some(0x1000),
        },
        CodegenOptions {
            ram_base: 0x30,
            table_org: 0x0100,
            code_org: Some(0x0200),
        },
    ]
}

#[test]
fn analysis_numbers() {
    let q = fixed();
    let info = analyze(&q, &CodegenOptions::default()).unwrap();
    assert_eq!(info.worst_cycles, WORST_CYCLES);
    assert!(info.best_cycles <= info.worst_cycles && info.best_cycles > 400);
    assert_eq!(info.ram_bytes, ram_size(q.hidden()));
    assert_eq!(info.ram_bytes, 30);
    assert_eq!(info.table_words, 256);
    assert_eq!(info.stack_levels, 2);
    assert_eq!(info.ram["ann_in"], 0x40);
    assert_eq!(info.ram["ann_dec"], 0x41);
    assert_eq!(info.ram["ann_h0_lo"], 0x42);
    assert!(info.code_words < 400, "{}", info.code_words);
    // Placement does not change the cycle counts.
    for o in placements() {
        assert_eq!(analyze(&q, &o).unwrap().cycles, info.cycles);
    }
    // RAM in banks 1..3 works too (bank select on entry).
    for base in [0xA0, 0x110, 0x190] {
        let o = CodegenOptions {
            ram_base: base,
            ..CodegenOptions::default()
        };
        let i = analyze(&q, &o).unwrap();
        assert_eq!(i.ram["ann_in"], base);
    }
}

#[test]
fn include_file_contract() {
    let q = fixed();
    let a = generate_asm(&q, &CodegenOptions::default()).unwrap();
    let code: Vec<&str> = a
        .lines()
        .map(|l| l.split(';').next().unwrap().trim())
        .collect();
    for l in &code {
        let first = l.split_whitespace().next().unwrap_or("");
        assert!(
            !["__config", "end", "#include", "list", "processor"].contains(&first),
            "include file has {l:?}"
        );
        assert!(
            !(first == "org" && l.ends_with("0x0000")),
            "include file has org 0"
        );
    }
    assert_eq!(code.iter().filter(|l| l.starts_with("org")).count(), 1);
    assert!(a.contains("        cblock  0x040\n"));
    assert!(a.contains("\nann_forward:\n"));
    assert!(
        a.contains("        org     0x0700\nann_tanh_tab:")
            || a.contains("org     0x0700\n        ; TANH")
    );
    assert_eq!(a.matches("retlw").count(), 256);
    assert!(a.contains(&format!("worst {WORST_CYCLES}")));
    for n in ram_symbols(q.hidden()) {
        assert!(a.contains(&format!("\n        {n} ")), "cblock lacks {n}");
    }
    // Bank-1 RAM is written masked so gpasm does not warn.
    let b1 = generate_asm(
        &q,
        &CodegenOptions {
            ram_base: 0xA0,
            ..CodegenOptions::default()
        },
    )
    .unwrap();
    assert!(b1.contains("(ann_in & 0x7F)"));
    assert!(b1.contains("bsf     STATUS,RP0"));
}

#[test]
fn bad_options_are_rejected() {
    let q = fixed();
    let e = |o: CodegenOptions| generate_asm(&q, &o).unwrap_err();
    let d = CodegenOptions::default();
    assert!(matches!(
        e(CodegenOptions {
            table_org: 0x0710,
            ..d.clone()
        }),
        CodegenError::BadTableOrg(_)
    ));
    assert!(matches!(
        e(CodegenOptions {
            table_org: 0x2000,
            ..d.clone()
        }),
        CodegenError::BadTableOrg(_)
    ));
    assert!(matches!(
        e(CodegenOptions {
            ram_base: 0x10,
            ..d.clone()
        }),
        CodegenError::BadRam { .. }
    ));
    assert!(matches!(
        e(CodegenOptions {
            ram_base: 0x70,
            ..d.clone()
        }),
        CodegenError::BadRam { .. }
    ));
    assert!(matches!(
        e(CodegenOptions {
            ram_base: 0xE0,
            ..d.clone()
        }),
        CodegenError::BadRam { .. }
    ));
    assert!(matches!(
        e(CodegenOptions {
            code_org: Some(0x07F0),
            table_org: 0x0100,
            ..d.clone()
        }),
        CodegenError::Placement(_)
    ));
    assert!(matches!(
        e(CodegenOptions {
            code_org: Some(0x0650),
            ..d.clone()
        }),
        CodegenError::Placement(_)
    ));
    assert!(matches!(
        standalone_test_program(
            &q,
            &CodegenOptions {
                ram_base: 0xA0,
                ..d.clone()
            }
        ),
        Err(CodegenError::Standalone(_))
    ));
    assert!(matches!(
        standalone_test_program(
            &q,
            &CodegenOptions {
                table_org: 0x0000,
                ..d
            }
        ),
        Err(CodegenError::Standalone(_))
    ));
}

#[test]
fn standalone_records_on_the_emulated_chip() {
    let q = fixed();
    let t = standalone_test_program(&q, &CodegenOptions::default()).unwrap();
    assert_eq!(
        t.record_fields,
        ["ann_dec", "ann_h0", "ann_h1", "ann_o0", "ann_o1", "ann_o2"]
    );
    assert_eq!(t.record_base[0], 0x0A0);
    let mut bases = t.record_base.to_vec();
    bases.sort_unstable();
    bases.dedup();
    assert_eq!(bases.len(), 32);
    let exp = t.expected_ram(&q);
    assert_eq!(exp.len(), 32 * 6 + 1);
    for &(a, _) in &exp {
        assert!(
            (0xA0..0xF0).contains(&a)
                || (0x110..0x170).contains(&a)
                || (0x190..0x1F0).contains(&a)
                || a == 0x70
        );
    }
    // Loop overhead on top of 32 calls.
    assert!(
        t.cycles_to_done > 32 * 540 && t.cycles_to_done < 32 * 620,
        "{}",
        t.cycles_to_done
    );
    assert!(t.asm.contains("\ndone:\n        goto    done\n"));
    assert!(t.asm.contains("        org     0x0000\n"));
    assert!(t.asm.trim_end().ends_with("end"));
}

/// Assembles `text` with gpasm; `None` (with a note) when gpasm is not
/// installed.
fn gpasm(tag: &str, files: &[(&str, &str)]) -> Option<String> {
    let dir: PathBuf =
        std::env::temp_dir().join(format!("picsim-ann-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (n, t) in files {
        std::fs::write(dir.join(n), t).unwrap();
    }
    let out = match Command::new("gpasm")
        .current_dir(&dir)
        .args(["-p", "p16f877a", files[0].0, "-o", "out.hex"])
        .output()
    {
        Ok(o) => o,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            eprintln!("note: gpasm not installed, skipping the gpasm check");
            return None;
        }
        Err(e) => panic!("gpasm: {e}"),
    };
    let msgs = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "gpasm failed:\n{msgs}");
    for l in msgs.lines() {
        assert!(!l.contains("Error"), "gpasm: {l}");
        // 215 = "processor superseded by command line" (list p= and -p).
        assert!(!l.contains("Warning") || l.contains("[215]"), "gpasm: {l}");
    }
    let hex = std::fs::read_to_string(dir.join("out.hex")).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    Some(hex)
}

/// Every intermediate of one forward pass, read from emulator RAM.
fn trace_from_ram(m: &Mcu, info: &AnnCodeInfo, hidden: usize, p: u8) -> FixedTrace {
    let b = |n: &str| m.peek(info.ram[n]);
    let w = |n: &str| i16::from_le_bytes([b(&format!("{n}_lo")), b(&format!("{n}_hi"))]);
    FixedTrace {
        pattern: p,
        hidden_acc: (0..hidden).map(|j| w(&format!("ann_h{j}"))).collect(),
        hidden_idx: (0..hidden)
            .map(|j| b(&format!("ann_h{j}_idx")) as i8)
            .collect(),
        hidden_act: (0..hidden).map(|j| b(&format!("ann_h{j}")) as i8).collect(),
        out_acc: std::array::from_fn(|k| w(&format!("ann_o{k}"))),
        out_idx: std::array::from_fn(|k| b(&format!("ann_o{k}_idx")) as i8),
        out_act: std::array::from_fn(|k| b(&format!("ann_o{k}")) as i8),
        decision: Decision::from_code(b("ann_dec")).expect("ann_dec <= 3"),
    }
}

#[test]
fn include_file_assembles_in_a_wrapper_and_matches_host_byte_for_byte() {
    let q = fixed();
    let wrapper = "        list p=16f877a\n        #include <p16f877a.inc>\n        org 0\n        call ann_forward\nhere:   goto here\n        #include \"ann.inc\"\n        end\n";
    // RAM in each bank; the routines select the bank themselves.
    for base in [0x040u16, 0x0A0, 0x110, 0x190] {
        let o = CodegenOptions {
            ram_base: base,
            ..CodegenOptions::default()
        };
        let inc = generate_asm(&q, &o).unwrap();
        let info = analyze(&q, &o).unwrap();
        let Some(hex) = gpasm(
            &format!("inc{base:x}"),
            &[("w.asm", wrapper), ("ann.inc", &inc)],
        ) else {
            return;
        };
        let img = loader::load_hex("w.hex", &hex).unwrap();
        let tab = tanh_table();
        let m = Mcu::new(&img, McuOptions::default());
        for n in 0..256u16 {
            assert_eq!(
                m.program_word(0x700 + n),
                encode(Insn::Retlw {
                    k: tab[usize::from(n)] as u8
                })
            );
        }
        for p in 0..32u8 {
            let mut m = Mcu::new(&img, McuOptions::default());
            m.poke(info.ram["ann_in"], p | 0xE0);
            m.set_breakpoint(Some(1));
            assert_eq!(m.run_until(100_000), StopReason::Breakpoint(1));
            assert_eq!(
                trace_from_ram(&m, &info, q.hidden(), p),
                q.forward(p),
                "RAM 0x{base:03X}, input {p:05b}"
            );
            for (sym, v) in q.forward(p).ram_image() {
                assert_eq!(m.peek(info.ram[&sym]), v, "{sym}, input {p:05b}");
            }
            assert_eq!(m.peek(info.ram["ann_in"]), p | 0xE0);
            // call (2) + ann_forward through return.
            assert_eq!(m.cycle(), 2 + info.cycles[usize::from(p)]);
        }
    }
}

#[test]
fn standalone_program_on_gpasm_and_the_emulator() {
    let q = fixed();
    let per_call = analyze(&q, &CodegenOptions::default()).unwrap().cycles;
    for (i, o) in placements().into_iter().enumerate() {
        let t = standalone_test_program(&q, &o).unwrap();
        let Some(hex) = gpasm(&format!("sa{i}"), &[("t.asm", &t.asm)]) else {
            return;
        };
        let img = loader::load_hex("t.hex", &hex).unwrap();
        let mut m = Mcu::new(&img, McuOptions::default());
        // gpasm put every word where picsim's assembler did.
        for a in 0..0x2000u16 {
            let used = t.words.binary_search(&a).is_ok();
            if !used {
                assert_eq!(m.program_word(a), 0x3FFF, "gpasm word at 0x{a:04X}");
            }
        }
        // Exhaustive gpasm's image vs the model: all 32 records, and the
        // cycle count of picsim's image.
        m.set_breakpoint(Some(t.done_addr));
        assert_eq!(m.run_until(10_000_000), StopReason::Breakpoint(t.done_addr));
        assert_eq!(m.cycle(), t.cycles_to_done, "placement {i}");
        for (a, v) in t.expected_ram(&q) {
            assert_eq!(m.peek(a), v, "placement {i}: RAM 0x{a:03X}");
        }
        // Per-call cycles of gpasm's image inside the test loop equal the
        // generator's, measured on its own harness.
        let mut m = Mcu::new(&img, McuOptions::default());
        for (p, &want) in per_call.iter().enumerate() {
            m.set_breakpoint(Some(t.forward_addr));
            assert_eq!(
                m.run_until(10_000_000),
                StopReason::Breakpoint(t.forward_addr)
            );
            let c0 = m.cycle();
            let ret = m.stack_slots()[usize::from((m.stack_pointer() + 7) % 8)];
            m.set_breakpoint(Some(ret));
            assert_eq!(m.run_until(10_000_000), StopReason::Breakpoint(ret));
            assert_eq!(m.cycle() - c0, want, "placement {i}, input {p:05b}");
        }
    }
}

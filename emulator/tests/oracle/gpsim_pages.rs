//! The second differential against gpsim (issue #24 point 5), independent
//! of tools/difftest: programs generated directly as machine words over all
//! four pages (`gpsim_pages/gen.rs`), written as Intel HEX, run on gpsim
//! through shared/oracle/gpsim-trace and on picsim in-process, compared
//! record by record with the emulator's trace reader
//! (`picsim_emulator::trace`), every disagreement classified by a class
//! tied to DIVERGENCES.md (`gpsim_pages/compare.rs`).
//!
//! In the normal test run a sample of 100 programs (seeds 1..=100) runs;
//! the full campaign is
//!
//! ```text
//! PICSIM_PAGES_COUNT=2000 cargo test -p picsim-emulator --test oracle --release gpsim_pages:: -- --nocapture
//! ```
//!
//! with `PICSIM_PAGES_SEED` (first seed, default 1), `PICSIM_PAGES_JOBS`
//! (threads, default: the machine's cores), `PICSIM_PAGES_DIR` (where
//! unexplained programs are kept, default the temp directory) and
//! `PICSIM_PAGES_KEEP=1` (keep every program's files), `PICSIM_PAGES_REUSE=1`
//! (re-classify kept programs without running gpsim again) and
//! `PICSIM_PAGES_SHOW=CLASS` (print ten disagreements of a class, e.g.
//! `AckAfterEnable`, to audit it). Without gpsim,
//! python3 or the harness (`$GPSIM_TRACE`, else
//! `../../shared/oracle/gpsim-trace` from this crate) the gpsim tests print
//! a note and pass; the generator tests run everywhere.

// The helpers, in `gpsim_pages/`.
mod compare;
mod gen;
mod hexfile;
mod rng;
mod runner;

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;

use compare::Class;
use picsim_emulator::trace::{RecordKind, Trace};
use picsim_emulator::StopReason;

fn env_u64(name: &str, default: u64) -> u64 {
    match std::env::var(name) {
        Ok(v) => v
            .parse()
            .unwrap_or_else(|_| panic!("{name}={v} is not a number")),
        Err(_) => default,
    }
}

/// Generated programs keep the generator's contract on picsim: they reach
/// `done`, execute only generated words, keep the stack within 8 levels,
/// and together cover every page and each of the biases.
#[test]
fn generated_programs_keep_their_contract_on_picsim() {
    let mut pages = [0u64; 4];
    let mut cov: BTreeMap<&str, u64> = BTreeMap::new();
    let mut blocks: BTreeMap<&str, u32> = BTreeMap::new();
    let mut deepest = 0;
    let mut with_interrupts = 0;
    for seed in 1..=300 {
        let p = gen::generate(seed);
        with_interrupts += p.interrupts as u32;
        assert_eq!(
            gen::generate(seed).words,
            p.words,
            "seed {seed}: not deterministic"
        );
        for (k, v) in &p.blocks {
            *blocks.entry(k).or_insert(0) += v;
        }
        let r = runner::run_picsim(&p, 2_000_000);
        let ok = r.stop == StopReason::Breakpoint(p.done) && r.unprogrammed.is_none();
        if !ok {
            let dir = std::env::temp_dir().join(format!("picsim-gpsim-pages-seed{seed}"));
            std::fs::create_dir_all(&dir).expect("temp dir");
            std::fs::write(dir.join("p.lst"), p.listing()).expect("write");
            std::fs::write(dir.join("p.picsim.trace"), &r.text).expect("write");
            panic!(
                "seed {seed}: stop {:?} (done {:04X}), first unprogrammed fetch {:X?}; listing and trace in {}",
                r.stop,
                p.done,
                r.unprogrammed,
                dir.display()
            );
        }
        assert!(r.max_depth <= 8, "seed {seed}: stack depth {}", r.max_depth);
        assert_eq!(r.stack_overflows, 0, "seed {seed}");
        deepest = deepest.max(r.max_depth);
        let recs = &r.trace.records;
        for (k, x) in recs.iter().enumerate() {
            *cov.entry("records").or_insert(0) += 1;
            if x.kind == RecordKind::Insn {
                pages[(x.pc >> 11) as usize] += 1;
            }
            match x.kind {
                RecordKind::Interrupt => *cov.entry("interrupts").or_insert(0) += 1,
                RecordKind::Sleep => *cov.entry("sleep cycles").or_insert(0) += 1,
                _ => {}
            }
            let Some(op) = x.op else { continue };
            let insn = picsim_emulator::isa::decode(op);
            let prev = if k > 0 { &recs[k - 1] } else { x };
            let bank = (prev.status >> 5) & 3;
            let f = insn.file();
            let target = f.map(|f| {
                if f == 0 {
                    ((prev.status as u16 & 0x80) << 1) | prev.fsr as u16
                } else {
                    ((bank as u16) << 7) | f as u16
                }
            });
            let writes = insn.writes_file();
            let t7 = target.map(|t| t & 0x7F);
            if writes && t7 == Some(0x02) {
                *cov.entry("PCL writes").or_insert(0) += 1;
                if f == Some(0) {
                    *cov.entry("PCL writes through INDF").or_insert(0) += 1;
                }
            }
            if writes && t7 == Some(0x03) {
                *cov.entry("STATUS writes").or_insert(0) += 1;
            }
            if writes && t7 == Some(0x0A) {
                *cov.entry("PCLATH writes").or_insert(0) += 1;
            }
            if f == Some(0) {
                *cov.entry(
                    ["INDF bank 0", "INDF bank 1", "INDF bank 2", "INDF bank 3"]
                        [(target.unwrap() >> 7) as usize],
                )
                .or_insert(0) += 1;
            }
            if f.is_some_and(|f| f != 0 && f < 0x0C && f != 5) && bank != 0 {
                *cov.entry("SFR mirrors in banks 1-3").or_insert(0) += 1;
            }
            if f.is_some_and(|f| f >= 0x70) && bank != 0 {
                *cov.entry("common RAM from banks 1-3").or_insert(0) += 1;
            }
            if writes && matches!(target, Some(0x001 | 0x101)) {
                *cov.entry("TMR0 writes").or_insert(0) += 1;
            }
            if writes && matches!(target, Some(0x081 | 0x181)) {
                *cov.entry("OPTION_REG writes").or_insert(0) += 1;
            }
            if writes && t7 == Some(0x0B) {
                *cov.entry("INTCON writes").or_insert(0) += 1;
            }
            match insn {
                picsim_emulator::isa::Insn::Sleep => *cov.entry("SLEEP").or_insert(0) += 1,
                picsim_emulator::isa::Insn::Clrwdt => *cov.entry("CLRWDT").or_insert(0) += 1,
                picsim_emulator::isa::Insn::Retlw { .. } => *cov.entry("RETLW").or_insert(0) += 1,
                _ => {}
            }
            if k > 0 && (prev.pc >> 11) != (x.pc >> 11) && prev.pc + 1 == x.pc {
                *cov.entry("straight across a page boundary").or_insert(0) += 1;
            }
        }
    }
    eprintln!("pages {pages:?}, deepest stack {deepest}\ncoverage {cov:#?}\nblocks {blocks:?}");
    assert!(pages.iter().all(|&n| n > 1000), "pages {pages:?}");
    assert!(
        (120..=240).contains(&with_interrupts),
        "{with_interrupts} of 300 with interrupts"
    );
    assert!(deepest >= 7, "deepest stack {deepest}");
    for (what, at_least) in [
        ("PCL writes", 500),
        ("PCL writes through INDF", 50),
        ("STATUS writes", 1000),
        ("PCLATH writes", 1000),
        ("INDF bank 0", 200),
        ("INDF bank 1", 200),
        ("INDF bank 2", 200),
        ("INDF bank 3", 200),
        ("SFR mirrors in banks 1-3", 500),
        ("common RAM from banks 1-3", 100),
        ("TMR0 writes", 300),
        ("OPTION_REG writes", 100),
        ("INTCON writes", 200),
        ("interrupts", 200),
        ("SLEEP", 50),
        ("sleep cycles", 5000),
        ("CLRWDT", 50),
        ("RETLW", 300),
        ("straight across a page boundary", 10),
    ] {
        let n = cov.get(what).copied().unwrap_or(0);
        assert!(n >= at_least, "{what}: {n} < {at_least}");
    }
}

/// The generator's unimplemented-address list agrees with the chip's map.
#[test]
fn the_generator_knows_the_unimplemented_addresses() {
    for a in gen::UNIMPLEMENTED {
        assert!(picsim_emulator::Mcu::is_unimplemented(a), "{a:03X}");
    }
}

/// The typed reader reads gpsim-trace's own files: the oracle's expected
/// traces parse, with the record counts their headers state.
#[test]
fn the_reader_reads_gpsim_traces() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/oracle/expected");
    let Ok(entries) = std::fs::read_dir(&dir) else {
        eprintln!("skipped: {} not found", dir.display());
        return;
    };
    let mut n = 0;
    for e in entries {
        let path = e.expect("directory entry").path();
        if path.extension().is_none_or(|x| x != "trace") {
            continue;
        }
        let text = std::fs::read_to_string(&path).expect("readable");
        let t = Trace::parse(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let stated: usize = t
            .header
            .iter()
            .find_map(|h| {
                h.split("; records ")
                    .nth(1)?
                    .split(':')
                    .next()?
                    .parse()
                    .ok()
            })
            .expect("a `records N:` header line");
        assert_eq!(t.records.len(), stated, "{}", path.display());
        n += 1;
    }
    assert!(n >= 6, "only {n} expected traces");
}

/// The comparison can fail: a picsim trace with one W changed is an
/// unclassified disagreement at that record, and an equal trace has none.
#[test]
fn a_wrong_picsim_record_is_unclassified() {
    let p = gen::generate(42);
    let ours = runner::run_picsim(&p, 2_000_000);
    let same = compare::compare(&p, &ours, &ours.trace);
    assert!(same.disagreements.is_empty(), "{:?}", same.disagreements);
    assert!(same.complete);
    assert_eq!(same.records_equal, ours.trace.records.len());
    assert!(same.dump_equal > 500);
    let mut theirs = ours.trace.clone();
    let k = theirs.records.len() / 2;
    theirs.records[k].w ^= 0x10;
    let o = compare::compare(&p, &ours, &theirs);
    assert_eq!(o.disagreements.len(), 1);
    assert_eq!(o.disagreements[0].index, k);
    assert_eq!(o.disagreements[0].class, Class::Unclassified);
    assert!(!o.explained());
    let mut theirs = ours.trace.clone();
    theirs.dump.data[0x20] = Some(Some(ours.trace.dump.byte(0x20).unwrap() ^ 1));
    let o = compare::compare(&p, &ours, &theirs);
    assert_eq!(o.disagreements[0].class, Class::Unclassified);
}

#[test]
fn picsim_agrees_with_gpsim_on_generated_programs() {
    let tool = match runner::find_gpsim_trace() {
        Ok(t) => t,
        Err(why) => {
            eprintln!("skipped: {why}");
            return;
        }
    };
    let first = env_u64("PICSIM_PAGES_SEED", 1);
    let count = env_u64("PICSIM_PAGES_COUNT", 100) as usize;
    let jobs = env_u64(
        "PICSIM_PAGES_JOBS",
        std::thread::available_parallelism().map_or(2, |n| n.get()) as u64,
    ) as usize;
    let keep = std::env::var_os("PICSIM_PAGES_KEEP").is_some();
    let dir = std::env::var_os("PICSIM_PAGES_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            std::env::temp_dir().join(format!("picsim-gpsim-pages-{}", std::process::id()))
        });
    let t0 = Instant::now();
    let results = runner::run_many(first, count, jobs, &tool, &dir, keep, &|r, done| {
        if done % 50 == 0 || r.error.is_some() || r.outcome.as_ref().is_some_and(|o| !o.explained())
        {
            eprintln!("[{done}/{count}] seed {} {:.0?}", r.seed, t0.elapsed());
        }
    });
    // Per class: disagreements, programs with one, programs whose record
    // walk it ended.
    let mut per_class: BTreeMap<Class, (usize, usize, usize)> =
        Class::ALL.iter().map(|&c| (c, (0, 0, 0))).collect();
    let (mut records, mut dump, mut agreed, mut complete, mut ints, mut sleeps) =
        (0, 0, 0, 0, 0, 0);
    let mut problems = Vec::new();
    let mut no_dump = Vec::new();
    // PICSIM_PAGES_SHOW=AckAfterEnable (a class's name): print up to 10 of
    // its disagreements, to audit a class.
    let show = std::env::var("PICSIM_PAGES_SHOW").ok();
    let mut shown = 0;
    for r in &results {
        if r.no_dump {
            no_dump.push(r.seed);
        }
        if let Some(e) = &r.error {
            problems.push(format!(
                "seed {}: harness error: {e} (kept in {:?})",
                r.seed, r.kept
            ));
            continue;
        }
        let o = r.outcome.as_ref().expect("outcome or error");
        records += o.records_equal;
        dump += o.dump_equal;
        ints += o.interrupts;
        sleeps += o.sleep_cycles;
        complete += o.complete as usize;
        agreed += o.disagreements.is_empty() as usize;
        let mut seen = Vec::new();
        for dis in &o.disagreements {
            if show.as_deref() == Some(format!("{:?}", dis.class).as_str()) && shown < 10 {
                shown += 1;
                eprintln!("seed {}: {dis}", r.seed);
            }
            let e = per_class.get_mut(&dis.class).expect("class");
            e.0 += 1;
            if !seen.contains(&dis.class) {
                seen.push(dis.class);
                e.1 += 1;
            }
            if dis.class == Class::Unclassified {
                problems.push(format!(
                    "seed {}: UNCLASSIFIED {dis}\n  (program, listing and both traces in {:?})",
                    r.seed, r.kept
                ));
            }
        }
        if let Some(c) = o.ended_by() {
            per_class.get_mut(&c).expect("class").2 += 1;
        }
    }
    eprintln!(
        "gpsim_pages: seeds {first}..{}, {} programs in {:.1?} ({jobs} jobs): {records} records and {dump} dump entries compared equal \
         ({ints} interrupt acknowledges, {sleeps} sleep cycles); {complete} walked to the end, {agreed} with no disagreement",
        first + count as u64 - 1,
        results.len(),
        t0.elapsed()
    );
    eprintln!(
        "  {:<52} {:>6} {:>8} {:>6}",
        "class", "times", "programs", "ended"
    );
    for (c, (n, programs, ended)) in &per_class {
        eprintln!("  {:<52} {n:>6} {programs:>8} {ended:>6}", c.name());
    }
    eprintln!("  gpsim dump unreadable (records only): {no_dump:?}");
    eprintln!("  unclassified = {}", per_class[&Class::Unclassified].0);
    for p in problems.iter().take(10) {
        eprintln!("{p}");
    }
    assert_eq!(results.len(), count);
    assert!(
        problems.is_empty(),
        "{} unexplained programs (first above)",
        problems.len()
    );
    assert!(records > count * 100, "only {records} records compared");
    if count >= 50 {
        // A sample this size exercises the handler and SLEEP, and most
        // programs are compared to their end.
        assert!(
            ints > 0 && sleeps > 0,
            "{ints} acknowledges, {sleeps} sleep cycles"
        );
        assert!(
            complete * 2 > count,
            "only {complete} of {count} walked to the end"
        );
    }
}

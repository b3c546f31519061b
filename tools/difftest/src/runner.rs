//! One differential run: generate, assemble with gpasm, run on gpsim (through
//! shared/oracle/gpsim-trace) and on picsim, compare. Shared by the
//! `difftest` binary and `tests/api/differential.rs`.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use super::compare::{self, Class};
use super::gen;

/// Where the gpsim harness is: `$GPSIM_TRACE`, else `shared/oracle/gpsim-trace`
/// beside the repository, else `/work/shared/oracle/gpsim-trace`.
pub fn find_gpsim_trace(repo: &Path) -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("GPSIM_TRACE") {
        return Some(PathBuf::from(p));
    }
    [
        repo.join("../shared/oracle/gpsim-trace"),
        PathBuf::from("/work/shared/oracle/gpsim-trace"),
    ]
    .into_iter()
    .find(|p| p.exists())
}

/// Whether `prog` runs (is on PATH).
pub fn on_path(prog: &str) -> bool {
    std::env::var_os("PATH")
        .is_some_and(|paths| std::env::split_paths(&paths).any(|d| d.join(prog).is_file()))
}

/// The result of one program.
#[derive(Debug, Clone)]
pub struct ProgramResult {
    /// The seed.
    pub seed: u64,
    /// Records compared (equal before the first disagreement).
    pub records: usize,
    /// Dump entries compared.
    pub dump: usize,
    /// The first disagreement.
    pub disagreement: Option<(usize, Class, String)>,
    /// A harness failure (gpasm or gpsim-trace failed).
    pub error: Option<String>,
    /// gpsim-trace could not parse gpsim's dump; only records compared.
    pub dump_unavailable: bool,
}

/// Run the program of `seed` in `dir` (created, removed afterwards unless
/// `keep`).
pub fn run_one(seed: u64, gpsim_trace: &Path, dir: &Path, keep: bool) -> ProgramResult {
    let mut res = ProgramResult {
        seed,
        records: 0,
        dump: 0,
        disagreement: None,
        error: None,
        dump_unavailable: false,
    };
    let p = gen::generate(seed);
    let work = dir.join(format!("s{seed}"));
    let r = (|| -> Result<(), String> {
        std::fs::create_dir_all(&work).map_err(|e| e.to_string())?;
        let asm = work.join("p.asm");
        std::fs::write(&asm, &p.source).map_err(|e| e.to_string())?;
        let out = Command::new("gpasm")
            .current_dir(&work)
            .args(["-p", "p16f877a", "-o", "p.hex", "p.asm"])
            .output()
            .map_err(|e| format!("gpasm: {e}"))?;
        if !out.status.success() {
            return Err(format!(
                "gpasm failed: {}",
                String::from_utf8_lossy(&out.stdout)
                    .lines()
                    .take(3)
                    .collect::<Vec<_>>()
                    .join(" | ")
            ));
        }
        let hex = std::fs::read_to_string(work.join("p.hex")).map_err(|e| e.to_string())?;
        let lst = std::fs::read_to_string(work.join("p.lst")).map_err(|e| e.to_string())?;
        let done = compare::label_address(&lst, "done").ok_or("no `done` in the listing")?;
        let image = picsim_emulator::loader::load_hex("p.hex", &hex).map_err(|e| e.to_string())?;
        let gpsim = |dump: bool| {
            let mut c = Command::new(gpsim_trace);
            c.current_dir(&work)
                .arg("--cycles")
                .arg(p.cycles.to_string())
                .arg("--stop-at")
                .arg(format!("0x{done:04X}"));
            if dump {
                c.arg("--dump");
            }
            c.args(["p.hex", "-o", "g.trace"])
                .output()
                .map_err(|e| format!("gpsim-trace: {e}"))
        };
        let mut out = gpsim(true)?;
        if !out.status.success()
            && String::from_utf8_lossy(&out.stderr).contains("could not parse gpsim dump")
        {
            // gpsim-trace cannot always parse gpsim's `dump` output; compare
            // the records alone.
            res.dump_unavailable = true;
            out = gpsim(false)?;
        }
        if !out.status.success() {
            return Err(format!(
                "gpsim-trace exit {:?}: {}",
                out.status.code(),
                String::from_utf8_lossy(&out.stderr)
                    .lines()
                    .take(3)
                    .collect::<Vec<_>>()
                    .join(" | ")
            ));
        }
        let theirs = std::fs::read_to_string(work.join("g.trace")).map_err(|e| e.to_string())?;
        let ours = compare::run_picsim(&image, p.cycles, Some(done));
        if keep {
            std::fs::write(work.join("p.picsim.trace"), &ours).map_err(|e| e.to_string())?;
        }
        let ours = compare::parse(&ours).map_err(|e| format!("picsim trace: {e}"))?;
        let theirs = compare::parse(&theirs).map_err(|e| format!("gpsim trace: {e}"))?;
        let o = compare::compare(&image, &ours, &theirs);
        res.records = o.records_equal;
        res.dump = o.dump_compared;
        res.disagreement = o.disagreement;
        Ok(())
    })();
    if let Err(e) = r {
        res.error = Some(e);
    }
    let interesting = res.error.is_some()
        || res
            .disagreement
            .as_ref()
            .is_some_and(|d| d.1 == Class::Unclassified);
    if !(keep || interesting) {
        let _ = std::fs::remove_dir_all(&work);
    }
    res
}

/// Totals of a run.
#[derive(Debug, Default, Clone)]
pub struct Summary {
    /// Programs run.
    pub programs: usize,
    /// Records compared in all.
    pub records: usize,
    /// Dump entries compared in all.
    pub dump: usize,
    /// Programs that agreed completely.
    pub agreed: usize,
    /// First disagreements per class (in `Class::ALL` order).
    pub by_class: Vec<(Class, usize)>,
    /// Harness failures.
    pub errors: Vec<(u64, String)>,
    /// Programs whose gpsim dump could not be parsed (records only).
    pub no_dump: Vec<u64>,
    /// Unclassified disagreements (seed, description).
    pub unclassified: Vec<(u64, String)>,
}

impl std::fmt::Display for Summary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "programs {}, records compared {}, dump entries compared {}, agreed completely {}",
            self.programs, self.records, self.dump, self.agreed
        )?;
        for (c, n) in &self.by_class {
            writeln!(f, "  first disagreement: {:<45} {n}", c.name())?;
        }
        writeln!(
            f,
            "  gpsim dump not parseable (records only): {} {:?}",
            self.no_dump.len(),
            self.no_dump
        )?;
        writeln!(f, "  harness errors: {}", self.errors.len())?;
        for (s, e) in self.errors.iter().take(10) {
            writeln!(f, "    seed {s}: {e}")?;
        }
        for (s, d) in self.unclassified.iter().take(20) {
            writeln!(f, "  UNCLASSIFIED seed {s}: {d}")?;
        }
        Ok(())
    }
}

/// Run seeds `first..first+count` on `jobs` threads; `progress` is called
/// after each program.
pub fn run_many(
    first: u64,
    count: usize,
    jobs: usize,
    gpsim_trace: &Path,
    dir: &Path,
    keep: bool,
    progress: &(dyn Fn(&ProgramResult, usize) + Sync),
) -> Summary {
    let next = AtomicUsize::new(0);
    let results = Mutex::new(Vec::with_capacity(count));
    std::thread::scope(|s| {
        for _ in 0..jobs.max(1) {
            s.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::SeqCst);
                if k >= count {
                    break;
                }
                let r = run_one(first + k as u64, gpsim_trace, dir, keep);
                let mut all = results.lock().unwrap();
                all.push(r.clone());
                progress(&r, all.len());
            });
        }
    });
    let mut results = results.into_inner().unwrap();
    results.sort_by_key(|r| r.seed);
    let mut s = Summary {
        programs: results.len(),
        by_class: Class::ALL.iter().map(|&c| (c, 0)).collect(),
        ..Summary::default()
    };
    for r in &results {
        s.records += r.records;
        s.dump += r.dump;
        if r.dump_unavailable {
            s.no_dump.push(r.seed);
        }
        if let Some(e) = &r.error {
            s.errors.push((r.seed, e.clone()));
            continue;
        }
        match &r.disagreement {
            None => s.agreed += 1,
            Some((_, c, d)) => {
                s.by_class.iter_mut().find(|x| x.0 == *c).unwrap().1 += 1;
                if *c == Class::Unclassified {
                    s.unclassified.push((r.seed, d.clone()));
                }
            }
        }
    }
    s
}

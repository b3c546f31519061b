//! Running one generated program on picsim (in-process, with the
//! emulator's own tracer and dump) and on gpsim (through
//! shared/oracle/gpsim-trace), and a campaign of many on a few threads.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use picsim_emulator::image::Image;
use picsim_emulator::sfr::addr;
use picsim_emulator::trace::{write_dump, InsnTracer, Trace};
use picsim_emulator::{Mcu, McuOptions, Observer, Step, StopReason};

use super::compare::{self, Outcome};
use super::gen::{self, Program};
use super::hexfile;

/// picsim's state after a step, as far as the classification needs it
/// (read with `peek`, no side effects).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Snap {
    pub intcon: u8,
    pub pir1: u8,
    pub pie1: u8,
    pub option: u8,
    pub tmr0: u8,
}

impl Snap {
    fn of(mcu: &Mcu) -> Snap {
        Snap {
            intcon: mcu.peek(addr::INTCON),
            pir1: mcu.peek(addr::PIR1),
            pie1: mcu.peek(addr::PIE1),
            option: mcu.peek(addr::OPTION_REG),
            tmr0: mcu.peek(addr::TMR0),
        }
    }

    /// An interrupt condition (a flag with its enable, PEIE for the
    /// peripheral ones), whatever GIE is.
    pub fn irq_condition(self) -> bool {
        let ic = self.intcon;
        (ic & 0x20 != 0 && ic & 0x04 != 0)
            || (ic & 0x10 != 0 && ic & 0x02 != 0)
            || (ic & 0x08 != 0 && ic & 0x01 != 0)
            || (ic & 0x40 != 0 && self.pie1 & self.pir1 != 0)
    }
}

/// The tracer plus a [`Snap`] after every step.
struct Probe {
    tracer: InsnTracer<Vec<u8>>,
    snaps: Vec<Snap>,
    max_depth: u8,
    unprogrammed: Option<(u64, u16)>,
    words: Vec<bool>,
}

impl Observer for Probe {
    fn step(&mut self, mcu: &Mcu, step: Step) {
        Observer::step(&mut self.tracer, mcu, step);
        self.snaps.push(Snap::of(mcu));
        self.max_depth = self.max_depth.max(mcu.stack_depth());
        if let Step::Insn { cycle, pc, .. } = step {
            if !self.words[pc as usize] && self.unprogrammed.is_none() {
                self.unprogrammed = Some((cycle, pc));
            }
        }
    }
}

/// picsim's run of a program.
#[derive(Debug)]
pub struct PicsimRun {
    /// The trace and dump as picsim writes them, read back.
    pub trace: Trace,
    /// The trace text.
    pub text: String,
    /// The state after each record.
    pub snaps: Vec<Snap>,
    /// Why the run stopped.
    pub stop: StopReason,
    /// The deepest stack seen.
    pub max_depth: u8,
    /// The first instruction fetched from a word the generator did not write.
    pub unprogrammed: Option<(u64, u16)>,
    /// Stack overflow warnings.
    pub stack_overflows: u64,
}

/// The image of a program.
pub fn image(p: &Program) -> Image {
    let mut img = Image::default();
    img.program.clone_from(&p.words);
    img.config = Some(p.config);
    img
}

/// Run `p` on picsim until it reaches `done` (a breakpoint) or `limit`.
pub fn run_picsim(p: &Program, limit: u64) -> PicsimRun {
    let mut mcu = Mcu::new(&image(p), McuOptions::default());
    mcu.set_breakpoint(Some(p.done));
    let mut probe = Probe {
        tracer: InsnTracer::new(Vec::new(), Vec::new()),
        snaps: Vec::new(),
        max_depth: 0,
        unprogrammed: None,
        words: p.words.iter().map(|w| w.is_some()).collect(),
    };
    let stop = loop {
        match mcu.run_until_with(limit, &mut probe) {
            StopReason::PinChange => continue,
            s => break s,
        }
    };
    write_dump(&mcu, probe.tracer.writer()).expect("write to memory");
    let text = String::from_utf8(probe.tracer.finish().expect("write to memory")).expect("ASCII");
    let trace = Trace::parse(&text).unwrap_or_else(|e| panic!("picsim's own trace: {e}"));
    PicsimRun {
        trace,
        text,
        snaps: probe.snaps,
        stop,
        max_depth: probe.max_depth,
        unprogrammed: probe.unprogrammed,
        stack_overflows: mcu.stack_overflows(),
    }
}

/// The gpsim harness, or why the differential cannot run here.
pub fn find_gpsim_trace() -> Result<PathBuf, String> {
    let on_path = |prog: &str| {
        std::env::var_os("PATH")
            .is_some_and(|ps| std::env::split_paths(&ps).any(|d| d.join(prog).is_file()))
    };
    for prog in ["gpsim", "python3"] {
        if !on_path(prog) {
            return Err(format!("{prog} is not on PATH"));
        }
    }
    let p = match std::env::var_os("GPSIM_TRACE") {
        Some(p) => PathBuf::from(p),
        None => Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/oracle/gpsim-trace"),
    };
    if p.is_file() {
        Ok(p)
    } else {
        Err(format!("{} not found (set GPSIM_TRACE)", p.display()))
    }
}

/// Run the HEX file `hex` on gpsim: `gpsim-trace --cycles N --stop-at
/// DONE --dump`. When gpsim-trace cannot parse gpsim's own dump the run is
/// repeated without it (records only; `Ok((trace, false))`).
pub fn run_gpsim(tool: &Path, hex: &Path, cycles: u64, done: u16) -> Result<(Trace, bool), String> {
    let dir = hex.parent().expect("hex in a directory");
    let out = dir.join("g.trace");
    let run = |dump: bool| {
        let mut c = Command::new(tool);
        c.arg("--cycles")
            .arg(cycles.to_string())
            .arg("--stop-at")
            .arg(format!("0x{done:04X}"));
        if dump {
            c.arg("--dump");
        }
        c.arg(hex).arg("-o").arg(&out);
        c.output().map_err(|e| format!("{}: {e}", tool.display()))
    };
    let mut o = run(true)?;
    let mut dump = true;
    if !o.status.success()
        && String::from_utf8_lossy(&o.stderr).contains("could not parse gpsim dump")
    {
        dump = false;
        o = run(false)?;
    }
    if !o.status.success() {
        return Err(format!(
            "gpsim-trace exit {:?}: {}",
            o.status.code(),
            String::from_utf8_lossy(&o.stderr).trim()
        ));
    }
    let text = std::fs::read_to_string(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    let trace = Trace::parse(&text).map_err(|e| format!("{}: {e}", out.display()))?;
    Ok((trace, dump))
}

/// The result of one program.
#[derive(Debug)]
pub struct ProgramResult {
    pub seed: u64,
    pub outcome: Option<Outcome>,
    /// A harness failure (the program is kept for inspection).
    pub error: Option<String>,
    /// gpsim's dump could not be read; records compared alone.
    pub no_dump: bool,
    /// Where the program's files are kept (unclassified or failed ones).
    pub kept: Option<PathBuf>,
}

/// gpsim's trace kept from an earlier run of the same image and cycle
/// limit in `work` (with `PICSIM_PAGES_REUSE` set: re-classifying kept
/// programs without running gpsim again).
fn reuse(work: &Path, hex: &str, cycles: u64) -> Option<(Trace, bool)> {
    std::env::var_os("PICSIM_PAGES_REUSE")?;
    if std::fs::read_to_string(work.join("p.hex")).ok()? != hex {
        return None;
    }
    let t = Trace::parse(&std::fs::read_to_string(work.join("g.trace")).ok()?).ok()?;
    let limit = format!("cycle limit {cycles},");
    t.header.iter().any(|h| h.contains(&limit)).then(|| {
        let dump = !t.dump.values.is_empty();
        (t, dump)
    })
}

/// Generate, run and compare the program of `seed`; files go to
/// `dir/sSEED` and stay there when the result is not fully explained or
/// `keep` is set.
pub fn run_one(seed: u64, tool: &Path, dir: &Path, keep: bool) -> ProgramResult {
    let p = gen::generate(seed);
    let work = dir.join(format!("s{seed}"));
    let mut res = ProgramResult {
        seed,
        outcome: None,
        error: None,
        no_dump: false,
        kept: None,
    };
    let r = (|| -> Result<Outcome, String> {
        let ours = run_picsim(&p, 2_000_000);
        if ours.stop != StopReason::Breakpoint(p.done) {
            return Err(format!(
                "picsim did not reach done ({:?}); generator or picsim bug",
                ours.stop
            ));
        }
        let end = ours.trace.dump.value("CYCLES").flatten().expect("V CYCLES");
        let cycles = end + end / 4 + 300;
        std::fs::create_dir_all(&work).map_err(|e| format!("{}: {e}", work.display()))?;
        let hex = work.join("p.hex");
        let text = hexfile::write(&p.words, p.config);
        let (theirs, dump) = match reuse(&work, &text, cycles) {
            Some(t) => t,
            None => {
                std::fs::write(&hex, &text).map_err(|e| e.to_string())?;
                run_gpsim(tool, &hex, cycles, p.done)?
            }
        };
        // gpsim gets the file, picsim ran the words: they must be the same
        // image.
        let loaded =
            picsim_emulator::loader::load_hex("p.hex", &text).map_err(|e| e.to_string())?;
        if loaded.program != p.words || loaded.config != Some(p.config) {
            return Err("the HEX file does not hold the generated image".into());
        }
        res.no_dump = !dump;
        let o = compare::compare(&p, &ours, &theirs);
        if keep || !o.explained() {
            std::fs::write(work.join("p.lst"), p.listing()).map_err(|e| e.to_string())?;
            std::fs::write(work.join("p.picsim.trace"), &ours.text).map_err(|e| e.to_string())?;
        }
        Ok(o)
    })();
    match r {
        Ok(o) => {
            let explained = o.explained();
            res.outcome = Some(o);
            if keep || !explained {
                res.kept = Some(work.clone());
            }
        }
        Err(e) => {
            let _ = std::fs::create_dir_all(&work);
            let _ = std::fs::write(work.join("p.lst"), p.listing());
            res.error = Some(e);
            res.kept = Some(work.clone());
        }
    }
    if res.kept.is_none() {
        let _ = std::fs::remove_dir_all(&work);
    }
    res
}

/// Run seeds `first..first + count` on `jobs` threads, results in seed
/// order; `progress` sees each result as it comes.
pub fn run_many(
    first: u64,
    count: usize,
    jobs: usize,
    tool: &Path,
    dir: &Path,
    keep: bool,
    progress: &(dyn Fn(&ProgramResult, usize) + Sync),
) -> Vec<ProgramResult> {
    let next = AtomicUsize::new(0);
    let results = Mutex::new(Vec::with_capacity(count));
    std::thread::scope(|s| {
        for _ in 0..jobs.max(1) {
            s.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::SeqCst);
                if k >= count {
                    break;
                }
                let r = run_one(first + k as u64, tool, dir, keep);
                let mut all = results.lock().expect("no panics while locked");
                progress(&r, all.len() + 1);
                all.push(r);
            });
        }
    });
    let mut v = results.into_inner().expect("no panics while locked");
    v.sort_by_key(|r| r.seed);
    v
}

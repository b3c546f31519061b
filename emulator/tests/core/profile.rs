//! The hot loop's coverage and profile counters (`profile.rs`): exact
//! counts and cycles per word, skips, calls, and the same figures whether
//! the counted loop runs fused (no observer) or singly (an observer).

use picsim_emulator::image::Image;
use picsim_emulator::profile::{Entry, Site};
use picsim_emulator::{Mcu, McuOptions, Observer, Step};

/// movlw 3 / movwf 0x20 / call sub / decfsz 0x20,f / goto 2 / goto $ ;
/// sub (0x10): btfss 0x20,0 / nop / return.
fn program() -> Image {
    let mut img = Image::default();
    let words: &[(usize, u16)] = &[
        (0x000, 0x3003),
        (0x001, 0x00A0),
        (0x002, 0x2010),
        (0x003, 0x0BA0),
        (0x004, 0x2802),
        (0x005, 0x2805),
        (0x010, 0x1C20),
        (0x011, 0x0000),
        (0x012, 0x0008),
    ];
    for &(a, w) in words {
        img.program[a] = Some(w);
    }
    img
}

struct Every(u64);
impl Observer for Every {
    fn step(&mut self, _: &Mcu, _: Step) {
        self.0 += 1;
    }
}

fn run(observed: bool) -> Mcu {
    let mut mcu = Mcu::new(&program(), McuOptions::default());
    mcu.enable_profile();
    if observed {
        let mut o = Every(0);
        mcu.run_until_with(200, &mut o);
        assert!(o.0 > 0);
    } else {
        mcu.run_until(200);
    }
    mcu
}

#[test]
fn counts_cycles_skips_and_calls() {
    for observed in [false, true] {
        let mcu = run(observed);
        let p = mcu.profile().unwrap();
        let flat = p.flat();
        let c = |a: usize| (flat[a].count, flat[a].cycles);
        assert_eq!(c(0x002), (3, 6), "call");
        assert_eq!(c(0x010), (3, 5), "btfss skipped twice");
        assert_eq!(c(0x011), (1, 1), "nop once");
        assert_eq!(c(0x012), (3, 6), "return");
        assert_eq!(c(0x003), (3, 4), "decfsz skipped once ({observed})");
        assert_eq!(c(0x004), (2, 4), "goto of the counted loop ({observed})");
        assert_eq!(c(0x006), (0, 0));
        // The words run add up to the cycles run (no interrupt, no sleep).
        let total: u64 = flat.iter().map(|w| w.cycles).sum();
        assert_eq!(total, mcu.cycle());
        assert_eq!(p.insns(), flat.iter().map(|w| w.count).sum::<u64>());
        // Contexts: the reset root and the routine at 0x10.
        assert_eq!(p.contexts(), &[Entry::Reset, Entry::Call(0x10)]);
        let sub = p.context_index(Entry::Call(0x10)).unwrap();
        let s = p.stats(sub);
        assert_eq!(
            (s.calls, s.worst_own, s.best_own, s.total_own),
            (3, 4, 4, 12)
        );
        assert_eq!(p.plane(sub).unwrap()[0x010].count, 3);
        assert_eq!(p.plane(0).unwrap()[0x010].count, 0);
        // The CALL and the words after the return are the caller's; the
        // RETURN is the routine's.
        assert_eq!(p.plane(0).unwrap()[0x002].count, 3);
        assert_eq!(p.plane(sub).unwrap()[0x002].count, 0);
        assert_eq!(p.plane(sub).unwrap()[0x012].count, 3);
        assert_eq!(p.plane(0).unwrap()[0x012].count, 0);
        assert_eq!(p.plane(0).unwrap()[0x003].count, 3);
        let edges = p.edges_at(mcu.cycle());
        let e = edges[&Site {
            caller: Some(0),
            site: 2,
            callee: sub,
        }];
        assert_eq!((e.calls, e.cycles, e.insns), (3, 12, 7));
        assert_eq!(p.max_depth(), 1);
    }
}

#[test]
fn spans_measure_from_one_address_to_another() {
    let mut mcu = Mcu::new(&program(), McuOptions::default());
    mcu.enable_profile();
    // From the CALL to the DECFSZ after it: CALL 2 + sub 4 cycles.
    mcu.profile_mut().unwrap().add_span(0x002, 0x003);
    mcu.run_until(200);
    let s = mcu.profile().unwrap().spans()[0];
    assert_eq!((s.count, s.worst_wall, s.total_wall), (3, 6, 18));
}

#[test]
fn an_unprofiled_run_counts_nothing() {
    let mut mcu = Mcu::new(&program(), McuOptions::default());
    mcu.run_until(200);
    assert!(mcu.profile().is_none());
}

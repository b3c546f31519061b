//! The scenario parser and checker (`src/scenario.rs`, included by path):
//! a `Scenario` or a `BoardError` naming the file; never a panic. Every
//! step's text, as reports print it, is an inline table TOML reads back.
#![no_main]
use libfuzzer_sys::fuzz_target;

#[allow(dead_code)]
#[path = "../../src/scenario.rs"]
mod scenario;

use picsim_emulator::image::Image;
use picsim_peripherals::BoardSpec;

const BOARD: &str = "[[device]]\ntype = \"uart\"\nname = \"term\"\nrx = \"RC6\"\ntx = \"RC7\"\n[[device]]\ntype = \"button\"\nname = \"btn\"\npin = \"RB0\"\n[[device]]\ntype = \"analog\"\nname = \"pot\"\npin = \"RA0\"\n[[device]]\ntype = \"lcd_hd44780\"\nname = \"lcd\"\nrs = \"RE0\"\ne = \"RE1\"\nd4 = \"RD4\"\nd5 = \"RD5\"\nd6 = \"RD6\"\nd7 = \"RD7\"\n";

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match scenario::parse("f.scenario", text) {
        Err(e) => assert!(e.to_string().starts_with("f.scenario:"), "{e}"),
        Ok(sc) => {
            for s in &sc.steps {
                let again = format!("x = {}\n", s.text);
                assert!(
                    picsim_peripherals::toml_file::parse("t", &again).is_ok(),
                    "{}",
                    s.text
                );
            }
            let board = || BoardSpec::parse("f.board", BOARD).expect("the board parses");
            let image = Image::default();
            if let Err(e) = scenario::resolve(&sc, &board(), "f.board", board(), &image) {
                assert!(e.to_string().starts_with("f.scenario:"), "{e}");
            }
        }
    }
});

//! The board-file parsers (the robot's `Board` and any board's
//! `BoardSpec`): a value or a `BoardError` naming the file; never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Err(e) = picsim_peripherals::Board::parse("f.board", text) {
            assert!(e.to_string().starts_with("f.board"), "{e}");
        }
        if let Err(e) = picsim_peripherals::BoardSpec::parse("f.board", text) {
            assert!(e.to_string().starts_with("f.board"), "{e}");
        }
    }
});

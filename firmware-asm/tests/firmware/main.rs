//! The integration tests of the ANN and the robot firmware
//! (`picsim-firmware-asm`'s `ann` and `firmware`), one binary (one link)
//! with a module per subject:
//!
//! - `ann_train`, `ann_fixed`, `ann_codegen`: training and the committed
//!   weights, the fixed-point model, the generated PIC assembly;
//! - `build`, `budget`, `run`: building the firmware, its measured budget
//!   figures, the firmware on the emulator with the robot board.
//!
//! Run one module with `cargo test -p picsim-firmware-asm --test firmware run::`.

mod ann_codegen;
mod ann_fixed;
mod ann_train;
mod budget;
mod build;
mod run;

use std::sync::OnceLock;

use picsim_firmware_asm::firmware::{build_default, Built};

/// The committed firmware, built once for the whole binary.
pub fn built() -> &'static Built {
    static B: OnceLock<Built> = OnceLock::new();
    B.get_or_init(|| build_default().expect("committed firmware builds"))
}

//! The PIC16F877A: instruction set, core, data memory map, on-chip
//! peripherals and image loaders (HEX, ELF, COD).
//!
//! This crate has no command line, no printing and no file-system policy; it
//! is driven by the `picsim` CLI and by the board in `picsim-peripherals`.
//!
//! # Example
//!
//! A four-word program (Intel HEX) on the chip for ten instruction cycles:
//! `movlw 0x2A`, `movwf 0x20`, `incf 0x20,f` take one cycle each, then
//! `goto $` two cycles each from cycle 3; the one that starts at cycle 9
//! ends at cycle 11, one past the limit.
//!
//! ```rust
//! use picsim_emulator::loader::load_hex;
//! use picsim_emulator::{Mcu, McuOptions, StopReason};
//!
//! // Words 0x302A 0x00A0 0x0AA0 0x2803 at address 0, then the end record.
//! let hex = ":080000002A30A000A00A032829\n:00000001FF\n";
//! let image = load_hex("p.hex", hex)?;
//! let mut mcu = Mcu::new(&image, McuOptions::default());
//! assert_eq!(mcu.run_until(10), StopReason::CycleLimit);
//! assert_eq!(mcu.w(), 0x2A);
//! assert_eq!(mcu.peek(0x20), 0x2B);
//! assert_eq!(mcu.pc(), 3);
//! assert_eq!(mcu.cycle(), 11);
//! # Ok::<(), picsim_emulator::loader::LoadError>(())
//! ```

pub mod cod;
pub mod config;
mod debug;
mod exec;
pub mod image;
pub mod isa;
mod jit;
pub mod loader;
pub mod log;
pub mod mcu;
mod ops;
pub mod part;
mod periph;
pub mod pins;
pub mod profile;
pub mod rng;
pub mod sfr;
pub mod trace;

pub use debug::{Predecoded, WatchHit, WatchKind, WatchMark};
pub use jit::Engine;
pub use mcu::{Mcu, McuOptions, NoObserver, Observer, ResetKind, Step, StopReason, Warning};
pub use part::Part;

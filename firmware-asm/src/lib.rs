//! The gpasm-compatible assembler, the ANN trainer and fixed-point code
//! generator, and the robot firmware sources.
//!
//! # Example
//!
//! Assemble a counting loop and run it on the chip: after `movlw` and
//! `movwf` (cycles 0 and 1), each pass of the loop is `incf` (one cycle)
//! and `goto` (two), so by cycle 32 the loop has counted ten times.
//!
//! ```rust
//! use picsim_emulator::{Mcu, McuOptions};
//! use picsim_firmware_asm::asm::{assemble_str, AsmOptions};
//!
//! let src = "    list p=16f877a
//!     org 0
//!     movlw 0x2A
//!     movwf 0x20
//! loop:
//!     incf 0x20, f
//!     goto loop
//!     end
//! ";
//! let asm = assemble_str("count.asm", src, &AsmOptions::default())?;
//! assert_eq!(asm.image.word(0), 0x302A); // movlw 0x2A
//! assert_eq!(asm.image.word(3), 0x2802); // goto loop
//! assert_eq!(asm.image.words_used(), 4);
//! let mut mcu = Mcu::new(&asm.image, McuOptions::default());
//! mcu.run_until(32);
//! assert_eq!(mcu.peek(0x20), 0x2A + 10);
//! assert_eq!((mcu.pc(), mcu.cycle()), (2, 32));
//! # Ok::<(), picsim_firmware_asm::asm::AsmError>(())
//! ```
pub mod ann;

pub mod asm;
pub mod cod;
pub mod disasm;
pub mod firmware;
pub mod header;
pub mod link;
pub mod variant;

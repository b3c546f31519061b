//! The integration tests of the core (DS39582 §15, DS33023 §29), one binary
//! (one link) with a module per subject and the shared harness in `util`:
//!
//! - `insns`: each instruction's result, destination, flags, PC and cycles;
//! - `words`: every one of the 16,384 program words;
//! - `props`, `model`: properties against arithmetic models; random programs
//!   against the one reference model of the core (`model::Model`: banks,
//!   indirect addressing), bank 0 with every ALU instruction in `props`,
//!   banks and INDF in `model`;
//! - `fast_path`: the hot loop's cached state, observed and not;
//! - `engine`: the translator against the interpreter on random programs;
//! - `reset`: the SFR reset values; `hazards`: firmware hazard warnings;
//! - `profile`: the hot loop's coverage and profile counters.
//!
//! Run one module with `cargo test -p picsim-emulator --test core insns::`.

mod engine;
mod fast_path;
mod hazards;
mod insns;
mod model;
mod profile;
mod props;
mod reset;
mod util;
mod words;

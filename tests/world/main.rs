//! The long robot runs through the `picsim` binary: every built-in maze
//! with the built-in firmware (`robot`), sweeps over mazes and seeds
//! (`sweep`) and the research flow over generated mazes (`research`).
//! Apart from the other binaries so that `cargo test --test cli` and
//! `--test api` stay quick.

mod research;
mod robot;
mod sweep;

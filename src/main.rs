//! The `picsim` binary: everything is in the library ([`picsim::cli`]
//! parses the arguments and runs the subcommand).

fn main() -> std::process::ExitCode {
    picsim::cli::main()
}

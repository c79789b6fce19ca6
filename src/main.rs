//! The `vibrocontact` binary: a command line over the physics library.

mod cli;
mod tui;

fn main() -> std::process::ExitCode {
    cli::main()
}

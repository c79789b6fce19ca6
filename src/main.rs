//! The `vibrocontact` binary: a command line over the physics library.

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}

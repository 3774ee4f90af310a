//! The `softrod` command-line program: the commands are in `src/cli/`, one file each.

mod cli;

fn main() -> std::process::ExitCode {
    cli::run()
}

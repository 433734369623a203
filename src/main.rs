//! The `squeal` command: a thin layer over the library (see `squeal --help`).

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}

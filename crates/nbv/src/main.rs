//! The `nbv` command: rank, select and benchmark candidate views of a scene
//! file, and generate benchmark scenes. Run `nbv --help` for usage.

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}

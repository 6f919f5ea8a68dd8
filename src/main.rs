//! `confine`: simulate a scene of particles confined by impenetrable walls and record it for the
//! Rerun viewer.

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}

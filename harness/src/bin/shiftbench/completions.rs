//! `shiftbench completions SHELL`: a completion script for the shell, on standard output.

use std::process::ExitCode;

use clap::CommandFactory;
use clap_complete::Shell;

/// Print a shell completion script (bash, zsh, fish, elvish, powershell) on standard output;
/// e.g. `shiftbench completions bash > /etc/bash_completion.d/shiftbench`.
#[derive(clap::Args)]
pub struct Args {
    /// The shell.
    shell: Shell,
}

pub fn main(a: Args) -> ExitCode {
    let mut cmd = crate::Cli::command();
    clap_complete::generate(a.shell, &mut cmd, "shiftbench", &mut std::io::stdout());
    ExitCode::SUCCESS
}

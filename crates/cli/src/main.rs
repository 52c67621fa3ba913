//! The `meshwalk` command. Argument parsing, messages and exit codes live here; every
//! algorithm lives in the library crates.

mod build;
mod compare;
mod convert;
mod demo;
mod info;
mod load_args;
mod serve;
mod simplify;

use std::io::Write;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Put heavy 3D scenes — a campus, a building, a city block — into a phone's hands.
#[derive(Parser)]
#[command(name = "meshwalk", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Describe a model: objects, triangles, vertices, bounds, materials, topology.
    Info(info::InfoArgs),
    /// Convert a model to another format (chosen by the output's extension).
    Convert(convert::ConvertArgs),
    /// Simplify every object of a model (QEM half-edge collapse, feature edges kept).
    Simplify(simplify::SimplifyArgs),
    /// Measure how far one model's surface lies from another's (symmetric Hausdorff and
    /// mean distance, as fractions of the first model's bounding-box diagonal) and, when
    /// both have UVs, how far the texture slides.
    Compare(compare::CompareArgs),
    /// Serve a site folder over HTTP, on this machine or (with --host 0.0.0.0) the LAN.
    Serve(serve::ServeArgs),
    /// Build a static walkthrough site from models: LODs, octree, collision, viewer.
    Build(build::BuildArgs),
    /// Build the generated demo campus into a site and serve it.
    Demo(demo::DemoArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Info(args) => info::run(&args),
        Command::Convert(args) => convert::run(&args),
        Command::Serve(args) => serve::run(&args),
        Command::Build(args) => build::run(&args),
        Command::Demo(args) => demo::run(&args),
        Command::Simplify(args) => simplify::run(&args),
        Command::Compare(args) => compare::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) if is_broken_pipe(&error) => ExitCode::SUCCESS,
        Err(error) => {
            let _ = writeln!(std::io::stderr(), "error: {}", one_line(&error));
            ExitCode::FAILURE
        }
    }
}

/// The error and its causes, joined by ": ", leaving out a cause that the message
/// already says (an error whose text quotes its source, as most of ours do).
pub(crate) fn one_line(error: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in error.chain() {
        let text = cause.to_string();
        if !line.contains(&text) {
            if !line.is_empty() {
                line.push_str(": ");
            }
            line.push_str(&text);
        }
    }
    line
}

/// `meshwalk info big.obj | head` closing the pipe early is not a failure.
fn is_broken_pipe(error: &anyhow::Error) -> bool {
    error
        .downcast_ref::<std::io::Error>()
        .is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
}

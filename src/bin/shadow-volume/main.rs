//! The `shadow-volume` command-line tool.
//!
//! ```text
//! shadow-volume inspect MESH [--weld exact|DISTANCE] [--json]
//! shadow-volume volume [MESH] [--light X,Y,Z,W] [--precision fast|f64|exact]
//!     [--scheme auto|closed|robust] [--caps auto|none|both] [--out FILE.obj] [--json]
//!     [--repair [--weld DISTANCE]]
//! shadow-volume verify VOLUME.obj [--json]
//! shadow-volume validate [MESH ...] [--light X,Y,Z,W]... [--camera EYE:TARGET:FOVY]
//!     [--size WxH] [--method auto|zpass|zfail] [--precision fast|f64|exact]
//!     [--scheme auto|closed|robust] [--soft N [--soft-radius R]] [--out DIR] [--json]
//!     [--repair [--weld DISTANCE]]
//! shadow-volume repair MESH --out FIXED.obj [--weld DISTANCE] [--json]
//! shadow-volume generate DIR
//! ```
//!
//! Errors are one line on stderr and a non-zero exit code (1 for a bad
//! input file, 2 for a bad command line).
//!
//! This file holds the dispatch; each command lives in its own module, and
//! `args` holds what several of them share.

use std::process::ExitCode;

use lexopt::prelude::*;

mod args;
mod generate;
mod inspect;
mod repair;
mod validate;
mod verify;
mod volume;

const USAGE: &str = "usage:
  shadow-volume inspect MESH [--weld exact|DISTANCE] [--json]
  shadow-volume volume [MESH] [--light X,Y,Z,W] [--precision fast|f64|exact]
      [--scheme auto|closed|robust] [--caps auto|none|both] [--out FILE.obj] [--json]
      [--repair [--weld DISTANCE]]
  shadow-volume verify VOLUME.obj [--json]
  shadow-volume validate [MESH ...] [--light X,Y,Z,W]... [--camera EYE:TARGET:FOVY]
      [--size WxH] [--method auto|zpass|zfail] [--precision fast|f64|exact]
      [--scheme auto|closed|robust] [--soft N [--soft-radius R]] [--out DIR] [--json]
      [--repair [--weld DISTANCE]]
  shadow-volume repair MESH --out FIXED.obj [--weld DISTANCE] [--json]
  shadow-volume generate DIR";

/// A failure with its exit code.
pub(crate) struct Failure {
    code: u8,
    message: String,
}

impl Failure {
    /// A bad command line: exit code 2, with a pointer to the usage text.
    pub(crate) fn usage(message: impl std::fmt::Display) -> Self {
        Self {
            code: 2,
            message: format!("{message} (see 'shadow-volume help')"),
        }
    }
    /// A bad input file (or one that cannot be written): exit code 1.
    pub(crate) fn input(message: impl std::fmt::Display) -> Self {
        Self {
            code: 1,
            message: message.to_string(),
        }
    }
}

impl From<lexopt::Error> for Failure {
    fn from(e: lexopt::Error) -> Self {
        Self::usage(e)
    }
}

fn main() -> ExitCode {
    // A panic is a bug; still, the user gets one line, not a backtrace.
    std::panic::set_hook(Box::new(|info| {
        eprintln!("shadow-volume: internal error: {info}");
    }));
    match std::panic::catch_unwind(run) {
        Ok(Ok(())) => ExitCode::SUCCESS,
        Ok(Err(f)) => {
            eprintln!("shadow-volume: {}", f.message);
            ExitCode::from(f.code)
        }
        Err(_) => ExitCode::from(101),
    }
}

fn run() -> Result<(), Failure> {
    let mut parser = lexopt::Parser::from_env();
    let command = match parser.next()? {
        Some(Value(cmd)) => cmd.string()?,
        Some(Long("help") | Short('h')) | None => {
            println!("{USAGE}");
            return Ok(());
        }
        Some(other) => return Err(other.unexpected().into()),
    };
    match command.as_str() {
        "inspect" => inspect::inspect(&mut parser),
        "volume" => volume::volume(&mut parser),
        "verify" => verify::verify(&mut parser),
        "validate" => validate::validate(&mut parser),
        "repair" => repair::repair(&mut parser),
        "generate" => generate::generate(&mut parser),
        "help" => {
            println!("{USAGE}");
            Ok(())
        }
        other => Err(Failure::usage(format!("unknown command '{other}'"))),
    }
}

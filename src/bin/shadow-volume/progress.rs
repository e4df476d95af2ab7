//! Progress of long work on stderr: a bar redrawn in place on a terminal,
//! plain lines now and then when stderr is piped, nothing when quiet.

use std::io::Write;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use shadow_volume::validate::{Progress, Stage};

/// Where progress goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    Bar,
    Lines,
    Quiet,
}

/// Reports [`Progress`] from any thread.
pub(crate) struct Reporter {
    mode: Mode,
    /// What is being done ("validating", "soft shadows").
    label: String,
    /// The last stage and percentage shown, and when a line was last
    /// written (plain lines are at most one a second, plus each stage's
    /// end).
    last: Mutex<(Option<Stage>, usize, Instant)>,
}

const WIDTH: usize = 30;

impl Reporter {
    pub(crate) fn new(label: &str, quiet: bool) -> Self {
        let mode = if quiet {
            Mode::Quiet
        } else if std::io::IsTerminal::is_terminal(&std::io::stderr()) {
            Mode::Bar
        } else {
            Mode::Lines
        };
        Self {
            mode,
            label: label.into(),
            last: Mutex::new((None, usize::MAX, Instant::now())),
        }
    }

    /// A line of its own (kept on a terminal, printed when piped).
    pub(crate) fn note(&self, text: &str) {
        match self.mode {
            Mode::Quiet => {}
            Mode::Bar => eprintln!("\r\x1b[2K{text}"),
            Mode::Lines => eprintln!("{text}"),
        }
    }

    pub(crate) fn report(&self, p: Progress) {
        if self.mode == Mode::Quiet || p.total == 0 {
            return;
        }
        let percent = (100 * p.done.min(p.total)) / p.total;
        let Ok(mut last) = self.last.lock() else {
            return;
        };
        let same_stage = last.0 == Some(p.stage);
        if same_stage && last.1 == percent {
            return;
        }
        match self.mode {
            Mode::Bar => {
                let filled = WIDTH * percent / 100;
                eprint!(
                    "\r\x1b[2K{} {:<10} [{}{}] {:>3}%",
                    self.label,
                    p.stage.name(),
                    "#".repeat(filled),
                    "-".repeat(WIDTH - filled),
                    percent
                );
                let _ = std::io::stderr().flush();
            }
            Mode::Lines => {
                let due = last.2.elapsed() >= Duration::from_secs(1);
                if !(due || percent == 100 || !same_stage) {
                    return;
                }
                eprintln!(
                    "{}: {} {}/{} ({percent}%)",
                    self.label,
                    p.stage.name(),
                    p.done,
                    p.total
                );
                last.2 = Instant::now();
            }
            Mode::Quiet => {}
        }
        last.0 = Some(p.stage);
        last.1 = percent;
    }

    /// Ends the bar's line.
    pub(crate) fn finish(&self) {
        if self.mode == Mode::Bar {
            eprint!("\r\x1b[2K");
            let _ = std::io::stderr().flush();
        }
    }
}

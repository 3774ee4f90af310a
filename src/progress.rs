//! Progress of long commands (`softrod train`, `reproduce_thesis`): an indicatif bar with an ETA
//! on a terminal, plain lines (at most one every 30 s, and the last) when stderr is a file or a
//! pipe, so logs stay readable.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// A progress report of `total` units of work.
pub struct Bar {
    bar: Option<indicatif::ProgressBar>,
    label: String,
    total: u64,
    start: Instant,
    last_line: Option<Instant>,
    every: Duration,
}

impl Bar {
    /// A bar named `label` for `total` units (`unit` names them in the plain lines).
    pub fn new(label: &str, total: u64) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let b = indicatif::ProgressBar::new(total.max(1));
            let style = indicatif::ProgressStyle::with_template("{prefix} [{bar:30}] {percent:>3}% | {msg} | {elapsed} elapsed, ETA {eta}")
                .expect("a valid template")
                .progress_chars("#>.");
            b.set_style(style);
            b.set_prefix(label.to_string());
            b
        });
        Self { bar, label: label.to_string(), total: total.max(1), start: Instant::now(), last_line: None, every: Duration::from_secs(30) }
    }

    /// Sets the work done and the message shown beside the bar.
    pub fn set(&mut self, done: u64, message: &str) {
        match &self.bar {
            Some(b) => {
                b.set_position(done.min(self.total));
                b.set_message(message.to_string());
            }
            None => {
                let due = self.last_line.is_none_or(|t| t.elapsed() >= self.every) || done >= self.total;
                if due {
                    self.last_line = Some(Instant::now());
                    eprintln!("{}", self.plain_line(done, message));
                }
            }
        }
    }

    /// The line written when stderr is not a terminal.
    fn plain_line(&self, done: u64, message: &str) -> String {
        let frac = (done as f64 / self.total as f64).min(1.0);
        let el = self.start.elapsed().as_secs_f64();
        let eta = if frac > 0.0 { el * (1.0 - frac) / frac } else { f64::NAN };
        let eta = if eta.is_finite() { format!("{}m{:02}s", (eta / 60.0) as u64, eta as u64 % 60) } else { "?".into() };
        format!("{} {:3.0}% ({done}/{}) | {message} | {:.0} s elapsed, ETA {eta}", self.label, frac * 100.0, self.total, el)
    }

    /// Ends the bar (leaves its last state on the terminal).
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_lines_give_the_fraction_and_an_eta() {
        let b = Bar { bar: None, label: "[train]".into(), total: 200, start: Instant::now() - Duration::from_secs(10), last_line: None, every: Duration::from_secs(30) };
        let line = b.plain_line(50, "ep 7");
        assert!(line.starts_with("[train]  25% (50/200) | ep 7 | 10 s elapsed, ETA 0m30s"), "{line}");
        assert!(b.plain_line(0, "start").ends_with("ETA ?"));
    }
}

//! Progress bars on stderr (indicatif): one for the steps of a run, which appears only once the
//! run has taken more than a second, and one for the points of a sweep, with ETA.

use indicatif::{ProgressBar, ProgressStyle};
use std::time::{Duration, Instant};

/// Steps of one run.
pub struct StepProgress {
    total: u64,
    quiet: bool,
    start: Instant,
    bar: Option<ProgressBar>,
}

impl StepProgress {
    /// For a run of `total` steps; nothing is shown if `quiet`.
    pub fn new(total: u64, quiet: bool) -> Self {
        Self {
            total,
            quiet,
            start: Instant::now(),
            bar: None,
        }
    }

    /// `done` steps are done.
    pub fn update(&mut self, done: u64) {
        if self.quiet {
            return;
        }
        if self.bar.is_none() && self.start.elapsed() > Duration::from_secs(1) {
            let bar = ProgressBar::new(self.total);
            bar.set_style(
                ProgressStyle::with_template("{bar:40} {percent:>3}% steps {pos}/{len} eta {eta}")
                    .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            self.bar = Some(bar);
        }
        if let Some(b) = &self.bar {
            b.set_position(done);
        }
    }

    /// Removes the bar.
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// Points of a sweep (or any count of jobs), with elapsed time and ETA.
pub fn job_bar(total: usize, what: &str, quiet: bool) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(total as u64);
    bar.set_style(
        ProgressStyle::with_template(&format!(
            "{what:<14} {{bar:36}} {{pos:>3}}/{{len}} points  {{elapsed_precise}} elapsed, eta {{eta}}"
        ))
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.enable_steady_tick(Duration::from_millis(500));
    bar
}

/// Samples of a study, with elapsed time and ETA.
pub fn sample_bar(total: u64, quiet: bool) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(total);
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40} {pos}/{len} samples  {elapsed_precise} elapsed, eta {eta}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

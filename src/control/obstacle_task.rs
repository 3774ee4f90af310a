//! The obstacle task's table (docs/contact.md): over a set of episodes, the final tip error,
//! success within 1 mm, contact-free success (within 1 mm and no vulnerable obstacle touched),
//! time in contact and peak contact force. One summary for every controller, so a PPO policy,
//! a feedback controller and the optimum search are counted the same way.

use super::stats::quantile;
use super::NEAR;
use crate::episode::Episode;

/// What the table needs of one episode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskEpisode {
    /// Tip error after the last control step (m).
    pub final_error: f64,
    pub blew_up: bool,
    /// Simulation steps with some obstacle touched.
    pub contact_steps: u64,
    /// Largest contact force on any obstacle (N).
    pub peak_force: f64,
    /// A vulnerable obstacle was touched.
    pub vulnerable: bool,
}

impl From<&Episode> for TaskEpisode {
    fn from(o: &Episode) -> Self {
        Self {
            final_error: o.final_error(),
            blew_up: o.terminated,
            contact_steps: o.contact_steps(),
            peak_force: o.peak_contact_force(),
            vulnerable: o.vulnerable_contact(),
        }
    }
}

/// The table's row over a set of episodes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskSummary {
    pub episodes: usize,
    /// Final tip error, median and p90 (m).
    pub median_error: f64,
    pub p90_error: f64,
    /// Fraction within [`NEAR`] (1 mm) at the end, not blown up.
    pub success: f64,
    /// Fraction within 1 mm that never touched a vulnerable obstacle.
    pub clean_success: f64,
    /// Episodes that touched a vulnerable obstacle.
    pub vulnerable_episodes: usize,
    /// Time in contact per episode (s), median and max.
    pub contact_time_median: f64,
    pub contact_time_max: f64,
    /// Peak contact force per episode (N), median and max.
    pub peak_force_median: f64,
    pub peak_force_max: f64,
}

impl TaskSummary {
    /// The summary of `episodes`, simulated with time step `dt` (s). None for no episodes.
    pub fn of(episodes: &[TaskEpisode], dt: f64) -> Option<Self> {
        if episodes.is_empty() {
            return None;
        }
        let n = episodes.len() as f64;
        let ok = |e: &TaskEpisode| e.final_error <= NEAR && !e.blew_up;
        let errors: Vec<f64> = episodes.iter().map(|e| e.final_error).collect();
        let contact: Vec<f64> = episodes.iter().map(|e| e.contact_steps as f64 * dt).collect();
        let peak: Vec<f64> = episodes.iter().map(|e| e.peak_force).collect();
        let max = |v: &[f64]| v.iter().cloned().fold(0.0, f64::max);
        Some(Self {
            episodes: episodes.len(),
            median_error: quantile(&errors, 0.5)?,
            p90_error: quantile(&errors, 0.9)?,
            success: episodes.iter().filter(|e| ok(e)).count() as f64 / n,
            clean_success: episodes.iter().filter(|e| ok(e) && !e.vulnerable).count() as f64 / n,
            vulnerable_episodes: episodes.iter().filter(|e| e.vulnerable).count(),
            contact_time_median: quantile(&contact, 0.5)?,
            contact_time_max: max(&contact),
            peak_force_median: quantile(&peak, 0.5)?,
            peak_force_max: max(&peak),
        })
    }

    /// One line for a terminal.
    pub fn line(&self) -> String {
        format!(
            "obstacles, {} episodes: final tip error median {:.2} mm, p90 {:.2} mm; success within 1 mm {:.1} %, contact-free success (no vulnerable touch) {:.1} %, \
             {} episodes touched a vulnerable obstacle; time in contact median {:.3} s, max {:.3} s; peak contact force median {:.4} N, max {:.4} N",
            self.episodes,
            1e3 * self.median_error,
            1e3 * self.p90_error,
            100.0 * self.success,
            100.0 * self.clean_success,
            self.vulnerable_episodes,
            self.contact_time_median,
            self.contact_time_max,
            self.peak_force_median,
            self.peak_force_max
        )
    }

    /// The cells after the name of a Markdown row: error median / p90, success, contact-free
    /// success, vulnerable episodes, contact time median, peak force median / max.
    pub fn markdown_cells(&self) -> String {
        format!(
            "{:.1} / {:.1} mm | {:.0} % | {:.0} % | {} of {} | {:.2} s | {:.3} / {:.3} N",
            1e3 * self.median_error,
            1e3 * self.p90_error,
            100.0 * self.success,
            100.0 * self.clean_success,
            self.vulnerable_episodes,
            self.episodes,
            self.contact_time_median,
            self.peak_force_median,
            self.peak_force_max
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ep(final_error: f64, contact_steps: u64, peak_force: f64, vulnerable: bool) -> TaskEpisode {
        TaskEpisode { final_error, blew_up: false, contact_steps, peak_force, vulnerable }
    }

    #[test]
    fn success_counts_the_1_mm_ball_and_clean_success_excludes_vulnerable_touches() {
        let eps = [ep(0.5e-3, 0, 0.0, false), ep(0.9e-3, 10, 0.2, true), ep(2e-3, 20, 0.1, false), TaskEpisode { blew_up: true, ..ep(0.1e-3, 0, 0.0, false) }];
        let s = TaskSummary::of(&eps, 1e-3).unwrap();
        assert_eq!(s.success, 0.5);
        assert_eq!(s.clean_success, 0.25);
        assert_eq!(s.vulnerable_episodes, 1);
        assert_eq!(s.contact_time_max, 0.02);
        assert_eq!(s.peak_force_max, 0.2);
        assert!(TaskSummary::of(&[], 1e-3).is_none());
    }
}

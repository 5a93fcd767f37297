//! `bench run`: an experiment end to end against the learner's kernels.
//! A run's wall time per stage (summary.json `timings`) beside the time the
//! kernels alone would take for its tuples at their measured peak: the
//! figure that says how much of a run is outside the learner.

use crate::experiment::stages::{Stage, Timings};
use crate::experiment::summary::Summary;

/// One run of `bench run`: its stages and the kernel-only figure.
#[derive(Clone, Debug)]
pub struct RunBench {
    /// The run's name.
    pub name: String,
    /// Its wall time per stage.
    pub timings: Timings,
    /// Cell × window-cell pairs its learners accumulated (maps and
    /// inverses).
    pub pairs: f64,
    /// The kernel's peak, pairs/s on one core.
    pub peak_per_core: f64,
    /// Worker threads.
    pub threads: usize,
}

impl RunBench {
    /// The run of `sum` with its `timings`; the peak of the learner it
    /// used (f32 or 8-bit) on `threads` threads.
    pub fn new(sum: &Summary, timings: Timings, threads: usize) -> Self {
        let [r, c] = sum.search_radius_cells;
        let window = ((2 * r + 1) * (2 * c + 1)) as f64;
        let cells = (sum.domain.rows * sum.domain.cols) as f64;
        let peak_per_core = if sum.learner_images == "u8" {
            crate::estimator_u8::kernel_peak_pairs_per_s()
        } else {
            crate::estimator::kernel_peak_pairs_per_s()
        };
        RunBench {
            name: sum.experiment.clone(),
            timings,
            // every tuple feeds the map and, reversed, the inverse
            pairs: 2.0 * sum.tuples as f64 * cells * window,
            peak_per_core,
            threads: threads.max(1),
        }
    }

    /// Seconds the kernels alone would take at their peak on every thread.
    pub fn kernel_only_s(&self) -> f64 {
        self.pairs / (self.peak_per_core * self.threads as f64)
    }

    /// The learner's own time: its updates and its finish.
    pub fn learner_s(&self) -> f64 {
        self.timings.seconds(Stage::Learning) + self.timings.seconds(Stage::Finishing)
    }

    /// The report: the stage table, then one line of figures.
    pub fn report(&self) -> String {
        let k = self.kernel_only_s();
        let share = |s: f64| if s > 0.0 { 100.0 * k / s } else { 0.0 };
        format!(
            "## {}\n\n{}\nrun={} end_to_end_s={:.3} kernel_only_s={:.3} end_to_end_over_kernel={:.1} learner_s={:.3} learner_share_of_peak_pct={:.1} pairs={:.3e} kernel_peak_per_core={:.3e} threads={}\n",
            self.name,
            self.timings.table(),
            self.name,
            self.timings.total_s,
            k,
            if k > 0.0 {
                self.timings.total_s / k
            } else {
                0.0
            },
            self.learner_s(),
            share(self.learner_s()),
            self.pairs,
            self.peak_per_core,
            self.threads,
        )
    }
}

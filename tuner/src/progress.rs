//! The progress bars: the gradient method's (iteration, current settling time and peak
//! torques) and a global search's (simulations against the budget, best settling time).
//!
//! It draws on stderr and only on a terminal (indicatif's default), so piped output, `--json`
//! and CI logs stay clean.

use std::time::Duration;

use indicatif::{ProgressBar, ProgressStyle};

use crate::global::{self, GlobalMethod, Stage};
use crate::optimizer::Iteration;

/// A bar for one optimisation study, or nothing when quiet.
pub struct Progress {
    bar: Option<ProgressBar>,
    limits: [f64; 2],
}

impl Progress {
    /// `label` prefixes the bar (the scenario name).
    pub fn new(label: &str, max_iterations: usize, limits: [f64; 2], quiet: bool) -> Self {
        let bar = (!quiet).then(|| {
            let bar = ProgressBar::new(max_iterations as u64);
            bar.set_style(
                ProgressStyle::with_template(
                    "{prefix:>9} [{bar:24}] {pos:>3}/{len} it  {msg}  ({elapsed})",
                )
                .expect("the template is valid")
                .progress_chars("=> "),
            );
            bar.set_prefix(label.to_owned());
            bar.enable_steady_tick(Duration::from_millis(200));
            bar
        });
        Self { bar, limits }
    }

    /// Shows one iteration record.
    pub fn update(&self, it: &Iteration) {
        if let Some(bar) = &self.bar {
            bar.set_position(it.iteration as u64);
            bar.set_message(format!(
                "phase {}  t_s {:.3} s  tau1 {:.3}/{}  tau2 {:.3}/{} N·m  {} runs",
                it.phase,
                it.settling_time,
                it.r1 * self.limits[0],
                self.limits[0],
                it.r2 * self.limits[1],
                self.limits[1],
                it.evaluations
            ));
        }
    }

    /// Removes the bar.
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

/// A bar for one global search: simulations against the budget, and the best so far.
pub struct SearchProgress {
    bar: Option<ProgressBar>,
    method: GlobalMethod,
}

impl SearchProgress {
    /// `label` prefixes the bar (the scenario name).
    pub fn new(label: &str, method: GlobalMethod, budget: usize, quiet: bool) -> Self {
        let bar = (!quiet).then(|| {
            let bar = ProgressBar::new(budget as u64);
            bar.set_style(
                ProgressStyle::with_template(
                    "{prefix:>9} [{bar:24}] {pos:>5}/{len} sims  {msg}  ({elapsed})",
                )
                .expect("the template is valid")
                .progress_chars("=> "),
            );
            bar.set_prefix(label.to_owned());
            bar.enable_steady_tick(Duration::from_millis(200));
            bar
        });
        Self { bar, method }
    }

    /// Shows one progress record.
    pub fn update(&self, p: &global::Progress) {
        if let Some(bar) = &self.bar {
            let what = match (p.stage, self.method) {
                (Stage::Reference, _) => format!("gradient from the start, it {}", p.step),
                (Stage::Polish, _) => format!("polish, it {}", p.step),
                (Stage::Explore, GlobalMethod::Cmaes) => {
                    format!("CMA-ES run {}, gen {}", p.run, p.step)
                }
                (Stage::Explore, GlobalMethod::Multistart) => {
                    format!("start {}, it {}", p.run, p.step)
                }
            };
            let best = if p.best_settling_time.is_finite() {
                format!("best t_s {:.3} s", p.best_settling_time)
            } else {
                "nothing feasible yet".to_owned()
            };
            if p.stage != Stage::Reference {
                bar.set_position(p.evaluations as u64);
            }
            bar.set_message(format!("{what}  {best}"));
        }
    }

    /// Removes the bar.
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

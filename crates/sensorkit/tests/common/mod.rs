//! The statistics shared by the seeded Monte Carlo tests: one family-wise false-alarm rate,
//! split over the looks of a test by Bonferroni, so that a correct estimator fails a test for
//! about one seed in a thousand, while an estimator with a wrong noise model still fails it.
#![allow(dead_code)] // each test binary uses part of it

use sensorkit::filters::consistency::{anees, time_averaged_nis, BandCheck};
use sensorkit::uncertainty::chi2::chi2_cdf;
use sensorkit::uncertainty::chi2_quantile;

/// The family-wise false-alarm probability of every statistical test: at most one seed in a
/// thousand fails a correct estimator.
pub const FAMILY_ALPHA: f64 = 1e-3;

/// The ANEES of `dof` states at each look (`looks[k]` holds the NEES of every run at look k),
/// each against its exact two-sided χ²(dof · runs) band at probability `1 − alpha / looks`
/// (Bonferroni over the looks: all looks of a consistent filter are inside with probability
/// at least `1 − alpha`, whatever their correlation).
pub fn anees_looks(looks: &[Vec<f64>], dof: usize, alpha: f64) -> Vec<BandCheck> {
    let p = 1.0 - alpha / looks.len() as f64;
    looks.iter().map(|look| anees(look, dof, p).expect("finite NEES of at least one run")).collect()
}

/// Prints the looks as `step: ANEES in [lo, hi]`, marking the ones outside.
pub fn print_looks(name: &str, steps: &[usize], looks: &[BandCheck]) {
    for (step, b) in steps.iter().zip(looks) {
        let mark = if b.inside { "" } else { "  OUT" };
        println!("  {name} step {step:4}: ANEES {:.3} in [{:.3}, {:.3}]{mark}", b.value, b.lower, b.upper);
    }
}

/// The two-sided standard normal quantile: `|Z| > z` with probability `alpha`.
pub fn normal_two_sided(alpha: f64) -> f64 {
    chi2_quantile(1.0 - alpha, 1.0).expect("alpha in (0, 1)").sqrt()
}

/// The NEES at a few looks and the NIS of each run of one filter over Monte Carlo runs.
///
/// The NIS statistic: a run's NIS values sum to `χ²(Σ m)` for a consistent filter (the
/// innovations are white), so its probability `u = Pr{χ²(Σ m) ≤ Σ NIS}` is uniform on (0, 1),
/// and the mean of `u` over N runs is `0.5 ± 1/√(12 N)`, normal to a fraction of a percent
/// in the tails for N ≥ 100. It is the per-run time-averaged NIS test, but instead of counting
/// the runs inside a 95 % band it keeps where each run falls: a 2 % shift of the NIS (the
/// localization tests' Q × 0.8) moves the mean of u by ≈ 0.2–0.3, 7–10 standard errors at 100 runs.
#[derive(Debug, Clone, Default)]
pub struct FilterRuns {
    /// `looks[k]`: the NEES (3 dof) of every run at look k.
    pub looks: Vec<Vec<f64>>,
    /// The step of each look, for printing.
    pub steps: Vec<usize>,
    /// Per run: `Pr{χ²(Σ m) ≤ Σ NIS}`.
    pub nis_u: Vec<f64>,
    /// Runs whose time-averaged NIS is inside its two-sided 95 % band (printed only).
    pub nis_inside: usize,
}

impl FilterRuns {
    /// Empty, with looks at `steps`.
    pub fn new(steps: Vec<usize>) -> Self {
        FilterRuns { looks: vec![Vec::new(); steps.len()], steps, ..Default::default() }
    }

    /// Adds one run: its NEES at the looks and its NIS samples `(nis, m)`.
    pub fn add_run(&mut self, nees_at_looks: &[f64], nis: &[(f64, usize)]) {
        assert_eq!(nees_at_looks.len(), self.looks.len());
        for (look, &v) in self.looks.iter_mut().zip(nees_at_looks) {
            look.push(v);
        }
        self.nis_inside += time_averaged_nis(nis, 0.95).expect("finite NIS").inside as usize;
        let (sum, dof) = nis.iter().fold((0.0, 0.0), |(s, d), &(v, m)| (s + v, d + m as f64));
        self.nis_u.push(chi2_cdf(sum, dof).expect("a run with measurements"));
    }

    /// The family test at [`FAMILY_ALPHA`] = α: every look's ANEES inside its exact band at
    /// `1 − 0.9 α / looks`, and the mean of the runs' NIS probabilities `u` within
    /// `0.5 ± z/√(12 N)`, `z` the two-sided normal quantile at `0.1 α` (3.89). True when the
    /// filter looks consistent. Prints every number.
    ///
    /// Why the small share for `u`: it is the sharp statistic (a bias of the NIS of 0.1 % moves
    /// it by one standard error at 800 runs), and the EKF's and UKF's linearizations do bias it a
    /// little: over 20 seeds of `localization_is_consistent_in_monte_carlo` its z averages 0.71.
    /// With that shift a 3.89 bound is crossed for about 0.07 % of seeds, a 3.48 bound (α/2) for
    /// 0.3 %.
    pub fn consistent(&self, name: &str) -> bool {
        let bands = anees_looks(&self.looks, 3, 0.9 * FAMILY_ALPHA);
        print_looks(name, &self.steps, &bands);
        let n = self.nis_u.len() as f64;
        let mean_u = self.nis_u.iter().sum::<f64>() / n;
        let z = (mean_u - 0.5) * (12.0 * n).sqrt();
        let z_max = normal_two_sided(0.1 * FAMILY_ALPHA);
        println!(
            "  {name}: NIS probability mean {mean_u:.4} over {n} runs, z = {z:.2} (|z| ≤ {z_max:.2}); \
             time-averaged NIS inside its 95% band in {:.1}% of runs",
            100.0 * self.nis_inside as f64 / n
        );
        bands.iter().all(|b| b.inside) && z.abs() <= z_max
    }
}

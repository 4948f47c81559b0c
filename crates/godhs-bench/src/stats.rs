//! Means with 95% bootstrap confidence intervals over episodes.
//!
//! The interval is the percentile bootstrap: `B` (default [`RESAMPLES`]) resamples of the
//! episodes with replacement, drawn with a ChaCha8 generator seeded from the caller's seed, and
//! the 2.5th and 97.5th percentiles of their means. Seeded, so the same episodes give the same
//! interval.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// Resamples drawn for an interval.
pub const RESAMPLES: usize = 2000;

/// A mean and its 95% interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Estimate {
    /// The sample mean.
    pub mean: f64,
    /// Lower end of the 95% interval.
    pub lo: f64,
    /// Upper end of the 95% interval.
    pub hi: f64,
}

impl Estimate {
    /// Scaled (for percentages).
    pub fn scaled(self, k: f64) -> Self {
        Self { mean: self.mean * k, lo: self.lo * k, hi: self.hi * k }
    }
}

/// The mean of `xs` with its percentile-bootstrap 95% interval (all zeros when empty).
pub fn bootstrap(xs: &[f64], seed: u64) -> Estimate {
    if xs.is_empty() {
        return Estimate { mean: 0.0, lo: 0.0, hi: 0.0 };
    }
    let n = xs.len();
    let mean = xs.iter().sum::<f64>() / n as f64;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut means: Vec<f64> = (0..RESAMPLES)
        .map(|_| (0..n).map(|_| xs[rng.random_range(0..n)]).sum::<f64>() / n as f64)
        .collect();
    means.sort_by(f64::total_cmp);
    let at = |q: f64| means[((q * (RESAMPLES - 1) as f64).round() as usize).min(RESAMPLES - 1)];
    Estimate { mean, lo: at(0.025), hi: at(0.975) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_constant_sample_has_a_point_interval() {
        let e = bootstrap(&[0.4; 30], 1);
        assert!((e.mean - 0.4).abs() < 1e-12 && (e.lo - 0.4).abs() < 1e-12);
        assert!((e.hi - 0.4).abs() < 1e-12);
    }

    #[test]
    fn the_interval_holds_the_mean_and_narrows_with_more_episodes() {
        let small: Vec<f64> = (0..20).map(|k| (k % 2) as f64).collect();
        let large: Vec<f64> = (0..2000).map(|k| (k % 2) as f64).collect();
        let (s, l) = (bootstrap(&small, 3), bootstrap(&large, 3));
        assert!(s.lo <= s.mean && s.mean <= s.hi);
        assert!(l.lo <= l.mean && l.mean <= l.hi);
        assert!(l.hi - l.lo < (s.hi - s.lo) / 4.0);
        // A fair coin: the 95% interval of 2000 flips is about 0.5 +- 0.022.
        assert!(l.lo > 0.47 && l.hi < 0.53, "{l:?}");
    }

    #[test]
    fn seeded_intervals_repeat() {
        let xs: Vec<f64> = (0..50).map(|k| (k * 7 % 11) as f64).collect();
        assert_eq!(bootstrap(&xs, 9), bootstrap(&xs, 9));
    }
}

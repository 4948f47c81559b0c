//! Means with 95% bootstrap confidence intervals over episodes.
//!
//! The interval is the percentile bootstrap: `B` (default [`RESAMPLES`]) resamples drawn with a
//! ChaCha8 generator seeded from the caller's seed, and the 2.5th and 97.5th percentiles of their
//! means. Seeded, so the same episodes give the same interval.
//!
//! The benchmark's episodes are not independent: a house gives several episodes, which share its
//! layout, its map and its reasoner answers. [`clustered`] resamples houses, not episodes (the
//! cluster bootstrap): with houses `C_1 .. C_H`, each holding its episodes' values, a resample
//! draws `H` houses `h_1 .. h_H` uniformly with replacement and keeps every episode of each, and
//! its statistic is the ratio mean `sum_j sum(C_{h_j}) / sum_j |C_{h_j}|`, the mean over the
//! resample's episodes. When episodes of a house are correlated this interval is wider than the
//! one that resamples episodes ([`bootstrap`]), which is then too narrow; with one episode per
//! house the two are the same procedure.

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

/// The mean of `xs` with its percentile-bootstrap 95% interval, episodes resampled one by one
/// (all zeros when empty): [`clustered`] with one episode per cluster, the same procedure.
pub fn bootstrap(xs: &[f64], seed: u64) -> Estimate {
    clustered(&xs.iter().map(|x| vec![*x]).collect::<Vec<_>>(), seed)
}

/// The mean of `(house, value)` pairs with the house-clustered interval ([`clustered`]): the
/// values grouped by house.
pub fn clustered_by_house(values: impl IntoIterator<Item = (usize, f64)>, seed: u64) -> Estimate {
    let mut houses: std::collections::BTreeMap<usize, Vec<f64>> = Default::default();
    for (house, v) in values {
        houses.entry(house).or_default().push(v);
    }
    clustered(&houses.into_values().collect::<Vec<_>>(), seed)
}

/// The mean over all episodes of `clusters` (one `Vec` per house, its episodes' values) with the
/// house-clustered percentile-bootstrap 95% interval (module docs); all zeros when there are no
/// episodes. Empty houses are ignored.
pub fn clustered(clusters: &[Vec<f64>], seed: u64) -> Estimate {
    let houses: Vec<(f64, usize)> = clusters
        .iter()
        .filter(|c| !c.is_empty())
        .map(|c| (c.iter().sum::<f64>(), c.len()))
        .collect();
    let n: usize = houses.iter().map(|h| h.1).sum();
    if n == 0 {
        return Estimate { mean: 0.0, lo: 0.0, hi: 0.0 };
    }
    let mean = houses.iter().map(|h| h.0).sum::<f64>() / n as f64;
    let h = houses.len();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut means: Vec<f64> = (0..RESAMPLES)
        .map(|_| {
            let (mut sum, mut count) = (0.0, 0usize);
            for _ in 0..h {
                let (s, c) = houses[rng.random_range(0..h)];
                sum += s;
                count += c;
            }
            sum / count as f64
        })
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
        let houses: Vec<Vec<f64>> = xs.chunks(5).map(<[f64]>::to_vec).collect();
        assert_eq!(clustered(&houses, 9), clustered(&houses, 9));
    }

    /// 60 houses of 5 episodes whose values share the house's effect (a coin per house) plus a
    /// little episode noise: episodes within a house are strongly correlated.
    fn correlated_houses() -> Vec<Vec<f64>> {
        let mut rng = ChaCha8Rng::seed_from_u64(17);
        (0..60)
            .map(|_| {
                let house = f64::from(u8::from(rng.random_bool(0.5)));
                (0..5).map(|_| house + 0.1 * rng.random::<f64>()).collect()
            })
            .collect()
    }

    #[test]
    fn correlated_episodes_get_a_wider_clustered_interval_than_the_naive_one() {
        let houses = correlated_houses();
        let flat: Vec<f64> = houses.iter().flatten().copied().collect();
        let (naive, clust) = (bootstrap(&flat, 5), clustered(&houses, 5));
        assert!((naive.mean - clust.mean).abs() < 1e-12, "same point estimate");
        let (wn, wc) = (naive.hi - naive.lo, clust.hi - clust.lo);
        // Five perfectly correlated episodes carry one house's information: the width grows by
        // about sqrt(5) = 2.24; ask for clearly wider.
        assert!(wc > 1.6 * wn, "clustered {clust:?} against naive {naive:?}");
        assert!(clust.lo <= clust.mean && clust.mean <= clust.hi);
    }

    #[test]
    fn independent_episodes_get_about_the_same_interval_either_way() {
        let mut rng = ChaCha8Rng::seed_from_u64(23);
        let houses: Vec<Vec<f64>> = (0..60)
            .map(|_| (0..5).map(|_| f64::from(u8::from(rng.random_bool(0.5)))).collect())
            .collect();
        let flat: Vec<f64> = houses.iter().flatten().copied().collect();
        let (naive, clust) = (bootstrap(&flat, 5), clustered(&houses, 5));
        let ratio = (clust.hi - clust.lo) / (naive.hi - naive.lo);
        assert!((0.75..1.33).contains(&ratio), "{ratio}: {clust:?} against {naive:?}");
    }

    #[test]
    fn one_episode_per_house_and_empty_input() {
        assert_eq!(clustered(&[], 1), Estimate { mean: 0.0, lo: 0.0, hi: 0.0 });
        assert_eq!(clustered(&[vec![], vec![]], 1), Estimate { mean: 0.0, lo: 0.0, hi: 0.0 });
        let e = clustered(&[vec![2.0], vec![], vec![4.0]], 1);
        assert!((e.mean - 3.0).abs() < 1e-12 && e.lo >= 2.0 && e.hi <= 4.0);
    }
}

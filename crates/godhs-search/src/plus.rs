//! GODHS+ (`--strategy godhs-plus`): cost-aware search with a belief over where the target is.
//!
//! # The model
//!
//! The search units are the (carrier, feature) regions of the carriers the robot has seen. The
//! target lies in unit `i` with prior probability `p_i` (the units' probabilities need not sum
//! to one: the rest is "in none of them"). A look at `i` costs `c_i` seconds and, when the target
//! is there, misses it with probability `a_i`. Looking at the units in the order `o` costs, in
//! expectation,
//!
//! ```text
//! E[C](o) = sum_k  c(o_{k-1}, o_k) * (1 - sum_{j<k} q_{o_j}),    q_i = p_i (1 - a_i),
//! ```
//!
//! where the factor is the probability that the search is still going when `o_k` begins (each
//! unit is looked at once). With costs that do not depend on the order, sorting by the index
//! `q_i / c_i`, largest first, minimises `E[C]` (Smith's rule; Blackwell's rule for search with
//! misses, applied to the current posterior after each look). After a look at `j` that did not
//! see the target, Bayes' rule gives `p_j <- p_j a_j / (1 - q_j)` and `p_i <- p_i / (1 - q_j)`
//! for the others ([`update_after_miss`]).
//!
//! # Where the numbers come from
//!
//! - *Probabilities* from the reasoner. InferRoom types the rooms; SortRooms ranks them, one
//!   house-wide SortCarriers ranks every carrier, and one SortCarriers per room (with the room's
//!   inferred type) ranks the room's carriers. A carrier's prior mixes the two views:
//!   `p(c) = (1 - w) P_house(c) + w P_room(r(c)) P_in(c | r(c))`, `w` = [`ROOM_SHARE`] (chosen
//!   on the train houses; its doc names the figures). `P_in` is the per-room answer's
//!   probability where it gave them, else the carrier's house-wide share renormalised over its
//!   room (for reasoners without probabilities, and one-carrier rooms).
//!   ReasonFeatures splits a carrier's mass over its features, asked when the carrier first
//!   comes up (until then the split is [`FEATURE_PRIOR`]); features it leaves out keep
//!   [`LEFT_OUT_SHARE`] of the mass between them ([`LEFT_OUT_SHARE_UNITS`] with the units
//!   objective). Reasoners that give probabilities (the embedded
//!   one) are used as they are; for answers without them (chat backends), rank `k` of `n` gets
//!   weight `1 / (k + 1)`, normalised ([`rank_weights`]).
//! - *Costs* from the map and the time model: driving from where the robot is to the carrier's
//!   approach pose (navigation distance, [`godhs_robot::RobotSpec::drive_time_s`]), a focused scan
//!   if the carrier was not scanned yet, the expected views of the feature ([`VIEWS`]) times the
//!   arm move and capture, and opening and closing for an inside.
//! - *Misses*: a unit's mass is split into the share its views reach (at first `1 -`
//!   [`crate::SearchConfig::miss_probability`], 0.95, chosen on the train houses for a perfect
//!   detector, which misses only an item the planned views leave out) and the rest. Where the
//!   views reach, a look misses with the detector model's probability
//!   ([`godhs_robot::RobotSpec::detector`]), with the share of a target expected hidden from a
//!   view of the feature kind ([`HIDDEN_SHARE`]): [`prior_view_miss`] before the unit is
//!   planned, the views actually taken after ([`update_after_look`]). A unit whose looks were
//!   poor keeps mass where its views reach and is looked at again when its index says so, up to
//!   [`crate::MAX_LOOKS`] looks; with a perfect detector a look empties what its views reach, and
//!   every unit is looked at once. A look that reported the target once without confirming it
//!   is evidence for the unit, weighed against the chance of a false report the detector model
//!   allows at most ([`update_after_report`], [`false_report_chance`]).
//! - *Objective* ([`crate::SearchConfig::objective`]): with `time` the costs are seconds as
//!   below; with `units` a look costs what it adds to the OSR (eq. 8): the unit's weight
//!   `w3 / |U|`, plus `w2 / |C|` when its carrier was not searched yet and `w1 / |R|` when its
//!   room was not, over the units, carriers and rooms the robot knows of (a look again is
//!   charged a unit's weight), and seconds break ties ([`UNITS_TIME_TIE`]).
//!
//! # The choice
//!
//! Each step takes the [`EXACT_CANDIDATES`] units of largest index and orders them exactly
//! ([`best_order`], dynamic programming over subsets) with order-dependent costs: the first leg
//! from the robot by navigation distance, the legs between carriers by straight-line distance
//! times [`DETOUR`]; the first unit of the best order is looked at. Then the posterior is
//! updated and the choice made again, so the search leaves a room as soon as another unit is
//! worth more per second.
//!
//! # Departures from the theory
//!
//! - With a perfect detector a unit is looked at once: a second look from the same planned views
//!   would see the same; the posterior still records the miss.
//! - A unit that cannot be planned, or whose carrier the drive cannot reach, is dropped without
//!   an update (it says nothing about the target). Where the sensed map has no path to a
//!   carrier's approach pose (its inflation can close a doorway the base fits through), the
//!   cost takes the straight line times [`DETOUR`] and the drive decides. A carrier with no
//!   approach pose is dropped the same way.
//! - Carriers first seen during inspection views are left to the exhaustive pass that follows.
//! - Costs are estimates made before planning; the real plan may take more or fewer views.

/// Feature split of a carrier before ReasonFeatures is asked: the reasoner's one feature prior.
pub use godhs_reason::FEATURE_PRIOR;

/// Weight of the room view in a carrier's prior (the rest is the house-wide SortCarriers). Tuned
/// on ProcTHOR train by godhs-plus's OSR: 40 houses chose it (OSR 31.7% at 0.5, 31.1% at 0.8,
/// 31.2% at 1), 100 re-checked it (`docs/experiments/search.md`). Re-checked for
/// `--objective units` on the 100 train houses, no noise (git ec30999): OSR 21.49% at 0.6,
/// 20.90% at 0.8, 21.01% at 0.9, 21.23% at 1.
pub const ROOM_SHARE: f64 = 0.8;

/// Share of a carrier's mass left to the features ReasonFeatures did not choose, with the time
/// objective. Set when godhs-plus was written (121eaba); checked on ProcTHOR train (100 houses,
/// 5 targets each, godhs-plus, git a9ce54d) against 0.01: without noise success 97.0% against
/// 96.6%, OSR 23.97% against 23.79%, search time 305 s against 275 s; under `realistic` success
/// 95.4% against 94.6%, OSR 27.20% against 27.12%. Kept for the success.
pub const LEFT_OUT_SHARE: f64 = 0.1;

/// [`LEFT_OUT_SHARE`] with the units objective, where a look at another feature of a carrier
/// already searched costs a third of a new carrier's first: chosen on ProcTHOR train (100
/// houses, 5 targets each, godhs-plus `--objective units`, no noise, git a9ce54d) by the OSR:
/// 21.50% at 0.1, 20.90% at 0.01 (GODHS 20.91%); before a9ce54d, 0.03 and 0.01 gave the same
/// (21.66%) and 0.3 was worse (25.2% over the first 115 episodes).
pub const LEFT_OUT_SHARE_UNITS: f64 = 0.01;

/// The left-out share for `objective`: [`LEFT_OUT_SHARE`] or [`LEFT_OUT_SHARE_UNITS`].
pub fn left_out_share(objective: crate::Objective) -> f64 {
    match objective {
        crate::Objective::Time => LEFT_OUT_SHARE,
        crate::Objective::Units => LEFT_OUT_SHARE_UNITS,
    }
}

/// Expected views per feature: top, inside, bottom, sides.
pub const VIEWS: [(godhs_scene::Feature, f64); 4] = [
    (godhs_scene::Feature::Top, 2.0),
    (godhs_scene::Feature::Inside, 3.0),
    (godhs_scene::Feature::Bottom, 2.0),
    (godhs_scene::Feature::Sides, 4.0),
];

/// Arm time per view, seconds, for the cost estimate (the flat's searches average about 3 s of
/// arm motion per view).
pub const ARM_PER_VIEW_S: f64 = 3.0;

/// Units ordered exactly at each step.
pub const EXACT_CANDIDATES: usize = 7;

/// Straight-line distance between carriers times this is the travel estimate between them.
pub const DETOUR: f64 = 1.3;

/// Costs below this are treated as this (seconds), so that the index stays finite.
pub const MIN_COST_S: f64 = 1e-6;

/// The index of a unit: detection probability per second.
pub fn index(p: f64, miss: f64, cost_s: f64) -> f64 {
    p * (1.0 - miss) / cost_s.max(MIN_COST_S)
}

/// Bayes' rule after a look at `j` that did not see the target.
pub fn update_after_miss(p: &mut [f64], miss: &[f64], j: usize) {
    condition_on_miss(p, j, miss[j]);
}

/// Conditions the belief on a look at `j` that missed with probability `a` when the target was
/// there: `p_j <- p_j a / (1 - q)`, the others `/ (1 - q)`, `q = p_j (1 - a)`. Whether it could.
fn condition_on_miss(p: &mut [f64], j: usize, a: f64) -> bool {
    let z = 1.0 - p[j] * (1.0 - a);
    if z <= 0.0 {
        // The target was certainly there and certainly seen: a miss is impossible. Keep the
        // belief as it is rather than divide by zero.
        return false;
    }
    for (i, x) in p.iter_mut().enumerate() {
        if i == j {
            *x = *x * a / z;
        } else {
            *x /= z;
        }
    }
    true
}

/// Bayes' rule after a look at `j` that did not see the target, for a unit whose mass lies a
/// share `covered[j]` where the look's views reach and the rest where they do not, the views
/// missing a target where they reach with probability `view_miss` (the detector model's). The
/// look missed with probability `a = 1 - covered (1 - view_miss)`; the unit's mass becomes
/// `p_j a / (1 - q)`, its covered share `covered view_miss / a`, the others' `p_i / (1 - q)`. With
/// `view_miss` 0 this is [`update_after_miss`] with `miss = 1 - covered`.
pub fn update_after_look(p: &mut [f64], covered: &mut [f64], j: usize, view_miss: f64) {
    let (c, m) = (covered[j].clamp(0.0, 1.0), view_miss.clamp(0.0, 1.0));
    let a = 1.0 - c * (1.0 - m);
    if !condition_on_miss(p, j, a) {
        return;
    }
    covered[j] = if a > 0.0 { c * m / a } else { 0.0 };
}

/// Bayes' rule after a look at `j` that reported the target once and did not see it again (an
/// unconfirmed sighting), with the same split as [`update_after_look`]. The report is likely
/// where the views reach and the target stands, `1 - view_miss (1 - false_report)` (seen, or
/// missed and reported falsely); anywhere else it is a false report, `false_report`
/// ([`false_report_chance`]). The unit's reached mass is weighed by the first, the rest of the
/// belief by the second, and all renormalised: the unit gains mass and is looked at again
/// sooner. A report counts for at least as much as no report (`false_report` is held at or
/// below the first); a look with nothing reached, or a belief with no mass, is left as it was.
pub fn update_after_report(
    p: &mut [f64],
    covered: &mut [f64],
    j: usize,
    view_miss: f64,
    false_report: f64,
) {
    // A NaN says nothing: a view that misses everything, a report that comes anyway.
    let unit = |x: f64| if x.is_nan() { 1.0 } else { x.clamp(0.0, 1.0) };
    let (c, m, f) = (covered[j].clamp(0.0, 1.0), unit(view_miss), unit(false_report));
    let here = 1.0 - m * (1.0 - f);
    let elsewhere = f.min(here);
    let reached = p[j] * c * here;
    let z = reached + (1.0 - p[j] * c) * elsewhere;
    if c <= 0.0 || !z.is_finite() || z <= 0.0 {
        return;
    }
    for (i, x) in p.iter_mut().enumerate() {
        if i == j {
            *x = (reached + *x * (1.0 - c) * elsewhere) / z;
        } else {
            *x *= elsewhere / z;
        }
    }
    covered[j] = if p[j] > 0.0 { (reached / z / p[j]).clamp(0.0, 1.0) } else { 0.0 };
}

/// The chance that a look of `views` views reports the target though it is not where the views
/// reach, at most: every false detection the detector model expects in those views
/// (`false_per_view` each) taken to carry the target's label, plus one confusion of a similar
/// item for it (`confusion_probability`). An upper bound, so that a report is never taken for
/// more than it is worth: the detector draws a false detection's label from those plausible for
/// the carrier, which the searcher does not know. Within [`MIN_FALSE_REPORT`] and 1.
pub fn false_report_chance(detector: &godhs_robot::DetectorModel, views: usize) -> f64 {
    let f = detector.false_per_view * views as f64 + detector.confusion_probability;
    if f.is_nan() {
        1.0
    } else {
        f.clamp(MIN_FALSE_REPORT, 1.0)
    }
}

/// The least [`false_report_chance`]: a report is never taken as certain (with a detector model
/// that declares no false detections, a report weighs at most 100 to 1). Set by reasoning, not
/// tuned; with the `realistic` and `harsh` presets the chance is above it in every look.
pub const MIN_FALSE_REPORT: f64 = 0.01;

/// The detector's miss probability of a look at a feature before its views are planned: at
/// [`TYPICAL_VIEW_M`], at 45 degrees to a top, at 80 degrees for the rest (views into a cabinet
/// or under a table look along the surface), with the feature kind's [`hidden_share`]. Replaced
/// by the planned views' own figure once the unit was looked at. Distances and angles are
/// estimates, not tuned.
pub fn prior_view_miss(
    detector: &godhs_robot::DetectorModel,
    feature: godhs_scene::Feature,
) -> f64 {
    let incidence = match feature {
        godhs_scene::Feature::Top => 45f64.to_radians(),
        _ => 80f64.to_radians(),
    };
    detector.miss(TYPICAL_VIEW_M, incidence, hidden_share(feature))
}

/// The share of a target the searcher expects hidden from a view (behind another item, at the
/// frame's edge), by feature kind: it cannot see how hidden a target it has not found would be,
/// so it takes a mean. Chosen on the ProcTHOR **train** houses from the Oracle's first looks
/// under `realistic` (`scripts/look-calibration` on `godhs bench search --strategies oracle
/// --noise none,realistic`, git b260595): a top's first look failed 35.2% of 372 times, so a look
/// sees nothing 19.5% of the time, where a typical view without hiding misses 8.4%: hidden share
/// 0.20; an inside's failed 40.7% of 91 (a look 23.0%, a typical view 23.7% already): 0. Bottoms
/// and sides had 0 and 4 such looks; they take the top's figure (surfaces seen from outside).
pub const HIDDEN_SHARE: [(godhs_scene::Feature, f64); 4] = [
    (godhs_scene::Feature::Top, 0.2),
    (godhs_scene::Feature::Inside, 0.0),
    (godhs_scene::Feature::Bottom, 0.2),
    (godhs_scene::Feature::Sides, 0.2),
];

/// [`HIDDEN_SHARE`] of `feature`.
pub fn hidden_share(feature: godhs_scene::Feature) -> f64 {
    HIDDEN_SHARE.iter().find(|(f, _)| *f == feature).map_or(0.0, |(_, h)| *h)
}

/// Camera-to-feature distance of a typical view, metres (for [`prior_view_miss`]).
pub const TYPICAL_VIEW_M: f64 = 0.6;

/// With `--objective units`, the weight of one second of estimated time against one unit of
/// OSR cost: a tie-breaker only (looks that add the same to the OSR go nearest first).
pub const UNITS_TIME_TIE: f64 = 1e-6;

/// Weights from a rank order: rank `k` (0-based) of `n` gets `1 / (k + 1)`, normalised.
pub fn rank_weights(n: usize) -> Vec<f64> {
    let raw: Vec<f64> = (0..n).map(|k| 1.0 / (k as f64 + 1.0)).collect();
    let s: f64 = raw.iter().sum();
    raw.into_iter().map(|w| w / s.max(f64::MIN_POSITIVE)).collect()
}

/// Expected cost of looking at `order` (indices into `p`, `miss`), with `cost(prev, next)`
/// the cost of the look at `next` after `prev` (`None`: the first look, from the robot).
pub fn expected_cost(
    order: &[usize],
    p: &[f64],
    miss: &[f64],
    cost: &dyn Fn(Option<usize>, usize) -> f64,
) -> f64 {
    let mut going = 1.0;
    let mut total = 0.0;
    let mut prev = None;
    for &k in order {
        total += cost(prev, k) * going;
        going -= p[k] * (1.0 - miss[k]);
        prev = Some(k);
    }
    total
}

/// The order of `cands` (indices into `p`, `miss`) with the least [`expected_cost`], by dynamic
/// programming over subsets (exact; `cands.len()` at most 16). Ties go to the earlier candidate.
pub fn best_order(
    cands: &[usize],
    p: &[f64],
    miss: &[f64],
    cost: &dyn Fn(Option<usize>, usize) -> f64,
) -> Vec<usize> {
    let n = cands.len().min(16);
    if n == 0 {
        return Vec::new();
    }
    let full = (1usize << n) - 1;
    let q: Vec<f64> = cands[..n].iter().map(|&k| p[k] * (1.0 - miss[k])).collect();
    // best[s][l]: least cost of looking at set s, ending at l (l in s); from[s][l]: previous.
    let mut best = vec![vec![f64::INFINITY; n]; full + 1];
    let mut from = vec![vec![usize::MAX; n]; full + 1];
    for l in 0..n {
        best[1 << l][l] = cost(None, cands[l]);
    }
    for s in 1..=full {
        let found: f64 = (0..n).filter(|i| s & (1 << i) != 0).map(|i| q[i]).sum();
        let going = 1.0 - found;
        for l in 0..n {
            if s & (1 << l) == 0 || !best[s][l].is_finite() {
                continue;
            }
            for m in 0..n {
                if s & (1 << m) != 0 {
                    continue;
                }
                let t = s | (1 << m);
                let v = best[s][l] + cost(Some(cands[l]), cands[m]) * going;
                if v < best[t][m] - 1e-12 {
                    best[t][m] = v;
                    from[t][m] = l;
                }
            }
        }
    }
    let mut l = (0..n).fold(0, |b, k| if best[full][k] < best[full][b] - 1e-12 { k } else { b });
    let mut s = full;
    let mut rev = Vec::with_capacity(n);
    loop {
        rev.push(cands[l]);
        let prev = from[s][l];
        s &= !(1 << l);
        if prev == usize::MAX {
            break;
        }
        l = prev;
    }
    rev.reverse();
    rev
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn permutations(n: usize) -> Vec<Vec<usize>> {
        if n == 0 {
            return vec![Vec::new()];
        }
        let mut out = Vec::new();
        for p in permutations(n - 1) {
            for k in 0..=p.len() {
                let mut q = p.clone();
                q.insert(k, n - 1);
                out.push(q);
            }
        }
        out
    }

    fn brute_min(p: &[f64], a: &[f64], cost: &dyn Fn(Option<usize>, usize) -> f64) -> f64 {
        permutations(p.len())
            .iter()
            .map(|o| expected_cost(o, p, a, cost))
            .fold(f64::INFINITY, f64::min)
    }

    fn instance(rng: &mut ChaCha8Rng, n: usize) -> (Vec<f64>, Vec<f64>) {
        let mut p: Vec<f64> = (0..n).map(|_| rng.random_range(0.01..1.0)).collect();
        let total: f64 = p.iter().sum::<f64>() / rng.random_range(0.7..1.0);
        p.iter_mut().for_each(|x| *x /= total);
        let a: Vec<f64> = (0..n).map(|_| rng.random_range(0.0..0.5)).collect();
        (p, a)
    }

    #[test]
    fn with_fixed_costs_the_index_order_is_optimal() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for _ in 0..200 {
            let n = rng.random_range(1..=6);
            let (p, a) = instance(&mut rng, n);
            let c: Vec<f64> = (0..n).map(|_| rng.random_range(0.5..20.0)).collect();
            let cost = |_: Option<usize>, k: usize| c[k];
            let mut order: Vec<usize> = (0..n).collect();
            order.sort_by(|&x, &y| index(p[y], a[y], c[y]).total_cmp(&index(p[x], a[x], c[x])));
            let by_index = expected_cost(&order, &p, &a, &cost);
            let optimum = brute_min(&p, &a, &cost);
            assert!((by_index - optimum).abs() < 1e-9, "{by_index} vs {optimum}");
        }
    }

    #[test]
    fn the_exact_order_equals_exhaustive_search_with_travel_between_looks() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        for _ in 0..100 {
            let n = rng.random_range(1..=7);
            let (p, a) = instance(&mut rng, n);
            let pos: Vec<(f64, f64)> = (0..n)
                .map(|_| (rng.random_range(0.0..10.0), rng.random_range(0.0..10.0)))
                .collect();
            let look: Vec<f64> = (0..n).map(|_| rng.random_range(1.0..8.0)).collect();
            let cost = |prev: Option<usize>, k: usize| {
                let from = prev.map_or((0.0, 0.0), |j| pos[j]);
                ((from.0 - pos[k].0).powi(2) + (from.1 - pos[k].1).powi(2)).sqrt() + look[k]
            };
            let cands: Vec<usize> = (0..n).collect();
            let order = best_order(&cands, &p, &a, &cost);
            let mut sorted = order.clone();
            sorted.sort_unstable();
            assert_eq!(sorted, cands, "a permutation");
            let got = expected_cost(&order, &p, &a, &cost);
            let optimum = brute_min(&p, &a, &cost);
            assert!((got - optimum).abs() < 1e-9, "{got} vs {optimum}");
        }
    }

    #[test]
    fn with_equal_costs_it_orders_by_probability_like_godhs() {
        let p = [0.1, 0.4, 0.05, 0.3, 0.15];
        let a = [0.2; 5];
        for c in [0.0, 1.0] {
            let cost = |_: Option<usize>, _: usize| c;
            let order = best_order(&[0, 1, 2, 3, 4], &p, &a, &cost);
            if c > 0.0 {
                assert_eq!(order, [1, 3, 4, 0, 2]);
            }
            let mut by_index: Vec<usize> = (0..5).collect();
            by_index.sort_by(|&x, &y| index(p[y], a[y], c).total_cmp(&index(p[x], a[x], c)));
            assert_eq!(by_index, [1, 3, 4, 0, 2]);
        }
    }

    #[test]
    fn the_posterior_update_is_bayes_rule() {
        // Brute force: the joint over "where the target is" (n units or nowhere) and "the look at
        // j saw it", conditioned on not seeing it.
        let p = [0.3, 0.25, 0.2, 0.1];
        let a = [0.1, 0.3, 0.5, 0.0];
        for j in 0..4 {
            let nowhere = 1.0 - p.iter().sum::<f64>();
            let mut joint: Vec<f64> =
                p.iter().enumerate().map(|(i, &x)| if i == j { x * a[j] } else { x }).collect();
            let z = joint.iter().sum::<f64>() + nowhere;
            joint.iter_mut().for_each(|x| *x /= z);
            let mut got = p.to_vec();
            update_after_miss(&mut got, &a, j);
            for (g, w) in got.iter().zip(&joint) {
                assert!((g - w).abs() < 1e-12, "{got:?} vs {joint:?}");
            }
        }
    }

    #[test]
    fn the_two_part_update_is_bayes_rule_over_where_the_views_reach() {
        // Brute force over (unit, reached or not): a look at j sees a target where its views
        // reach with probability 1 - m, never elsewhere. Two looks in a row, then the posterior
        // share of j's mass where the views reach is compared too.
        let p = [0.4, 0.3, 0.2];
        let (c0, m) = (0.9, 0.3);
        let j = 0;
        // States: unit 0 reached, unit 0 not reached, unit 1, unit 2, nowhere.
        let mut joint = [p[0] * c0, p[0] * (1.0 - c0), p[1], p[2], 0.1];
        let mut got = p.to_vec();
        let mut covered = vec![c0, 1.0, 1.0];
        for _ in 0..2 {
            joint[0] *= m;
            let z: f64 = joint.iter().sum();
            joint.iter_mut().for_each(|x| *x /= z);
            update_after_look(&mut got, &mut covered, j, m);
            assert!((got[0] - (joint[0] + joint[1])).abs() < 1e-12, "{got:?} {joint:?}");
            assert!((got[1] - joint[2]).abs() < 1e-12 && (got[2] - joint[3]).abs() < 1e-12);
            assert!((covered[0] - joint[0] / (joint[0] + joint[1])).abs() < 1e-12);
        }
        // A perfect detector: the one-part update with miss 1 - covered.
        let (mut a, mut b) = (p.to_vec(), p.to_vec());
        update_after_look(&mut a, &mut [1.0, 0.95, 1.0], 1, 0.0);
        update_after_miss(&mut b, &[0.05, 0.05, 0.05], 1);
        assert!(a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-12), "{a:?} vs {b:?}");
    }

    #[test]
    fn a_report_is_bayes_rule_with_the_false_report_chance() {
        // Brute force over the same states: a report comes with probability 1 - m (1 - f)
        // where the views reach the target, f anywhere else. A report, then a miss.
        let p = [0.2, 0.3, 0.4];
        let (c0, m, f) = (0.8, 0.4, 0.15);
        let mut joint = [p[0] * c0, p[0] * (1.0 - c0), p[1], p[2], 0.1];
        let like = [1.0 - m * (1.0 - f), f, f, f, f];
        joint.iter_mut().zip(like).for_each(|(x, l)| *x *= l);
        let z: f64 = joint.iter().sum();
        joint.iter_mut().for_each(|x| *x /= z);
        let mut got = p.to_vec();
        let mut covered = vec![c0, 1.0, 1.0];
        update_after_report(&mut got, &mut covered, 0, m, f);
        assert!((got[0] - (joint[0] + joint[1])).abs() < 1e-12, "{got:?} {joint:?}");
        assert!((got[1] - joint[2]).abs() < 1e-12 && (got[2] - joint[3]).abs() < 1e-12);
        assert!((covered[0] - joint[0] / (joint[0] + joint[1])).abs() < 1e-12);
        assert!(got[0] > 2.0 * p[0], "a report should weigh: {got:?}");
        joint[0] *= m;
        let z: f64 = joint.iter().sum();
        joint.iter_mut().for_each(|x| *x /= z);
        update_after_look(&mut got, &mut covered, 0, m);
        assert!((got[0] - (joint[0] + joint[1])).abs() < 1e-12, "{got:?} {joint:?}");
    }

    #[test]
    fn a_report_certain_to_come_anyway_leaves_the_belief() {
        for f in [1.0, 3.0] {
            let mut got = vec![0.2, 0.3, 0.4];
            let mut covered = vec![0.8, 1.0, 1.0];
            update_after_report(&mut got, &mut covered, 0, 0.4, f);
            let same = got.iter().zip([0.2, 0.3, 0.4]).all(|(g, w)| (g - w).abs() < 1e-12);
            assert!(same && (covered[0] - 0.8).abs() < 1e-12, "f {f}: {got:?} {covered:?}");
        }
        // Nothing reached, or numbers that say nothing: nothing learnt, no panic.
        let mut got = vec![0.2, 0.3];
        update_after_report(&mut got, &mut [0.0, 1.0], 0, 0.4, 0.1);
        assert_eq!(got, vec![0.2, 0.3]);
        for (m, f) in [(f64::NAN, 0.1), (0.4, f64::NAN), (f64::NAN, f64::NAN)] {
            let mut got = vec![0.2, 0.3];
            update_after_report(&mut got, &mut [0.8, 1.0], 0, m, f);
            assert!(
                (got[0] - 0.2).abs() < 1e-12 && (got[1] - 0.3).abs() < 1e-12,
                "{m} {f}: {got:?}"
            );
        }
        let mut got = vec![0.2, 0.3];
        update_after_report(&mut got, &mut [f64::NAN, 1.0], 0, 0.4, 0.1);
        assert!(got.iter().all(|x| x.is_finite()), "{got:?}");
    }

    #[test]
    fn the_false_report_chance_counts_every_false_detection_and_a_confusion() {
        let realistic = godhs_robot::DetectorModel::preset("realistic").unwrap();
        let f = false_report_chance(&realistic, 2);
        let want = 2.0 * realistic.false_per_view + realistic.confusion_probability;
        assert!((f - want).abs() < 1e-12, "{f}");
        assert!(false_report_chance(&realistic, 4) > f);
        assert_eq!(false_report_chance(&realistic, 1000), 1.0);
        let perfect = godhs_robot::DetectorModel::preset("none").unwrap();
        assert_eq!(false_report_chance(&perfect, 5), MIN_FALSE_REPORT);
        let broken = godhs_robot::DetectorModel { false_per_view: f64::NAN, ..realistic };
        assert_eq!(false_report_chance(&broken, 2), 1.0);
    }

    #[test]
    fn a_certain_find_that_missed_leaves_the_belief_finite() {
        let mut p = vec![1.0, 0.0];
        update_after_miss(&mut p, &[0.0, 0.0], 0);
        assert!(p.iter().all(|x| x.is_finite()));
    }

    #[test]
    fn rank_weights_fall_with_rank_and_sum_to_one() {
        let w = rank_weights(4);
        assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!(w.windows(2).all(|x| x[0] > x[1]));
        assert!(rank_weights(0).is_empty());
    }
}

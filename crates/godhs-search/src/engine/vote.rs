//! Which label a spot shows: a pair of reports of the target confirms a find only where the views'
//! reports at that spot are likelier if the target is there than if another object there was
//! taken for it.
//!
//! A detector that confuses labels (`DetectorModel::confusion_probability`) reports a real object
//! under another label now and then, from wherever it sees it; two such reports of one object lie
//! within the confirmation radius of each other (they are the same object, with position noise),
//! so the second would confirm the first, and the search would end on the wrong object. The other
//! views that saw the object reported it under its own label far more often. So every item report
//! of the search's views (of any unit: a view of one unit often frames the next) is kept at its
//! position with the detector model's miss probability of the view that made it, and each label
//! `L` reported near a spot where the target `T` was is weighed as the object the `T` reports
//! were taken from, by the detector model:
//!
//! - a view that reported `T` and not `L` is, if `T` is there, a view that saw `T` and missed `L`
//!   (probability about `(1 - c) m`, with `m` the view's miss and `c` the confusion
//!   probability); if only `L` is there, a view that took `L` for `T` (`c q`, `q` the share of
//!   `T` among the labels the detector takes `L` for);
//! - a view that reported `L` and not `T` is, if `T` is there, one that missed `T` (`m`); if only
//!   `L`, one that saw `L` as itself (about 1, relative to the first case).
//!
//! The find is confirmed where the sum of the logarithms of those ratios is above 0 for every
//! such `L`; a single report of the target whose sum is below 0 for some `L` is taken for a
//! confusion and not kept for the unit's next look. `q` comes from the detector model's
//! confusion table, the labels the simulator's detector confuses among (WordNet's siblings,
//! [`godhs_reason::similar_labels`]): one over their number where they include `T`; no vote where
//! they do not (the detector does not take `L` for `T`); and for a label outside the table, which
//! the detector may take for any other label, one over the number of other labels the search has
//! seen reported. A label some view reported together with `T` near the spot is another object
//! beside it (a view reports an object once; the radius, four standard deviations of the position
//! noise, cannot tell objects 0.2 m apart under `harsh`), and it does not vote. Labels are compared
//! in the reasoner's canonical form ([`crate::labels::canonical`]), so "pepper shaker" and
//! "PepperShaker" are one label.

use std::collections::BTreeSet;

use godhs_reason::Target;

use super::dist3;

/// One item report: canonical label, position, the view's number, and the detector model's miss
/// probability of that view for an item at the position.
#[derive(Debug, Clone)]
struct Report {
    label: String,
    position: [f64; 3],
    view: usize,
    miss: f64,
}

/// The item reports of a search's views.
#[derive(Debug, Clone, Default)]
pub(super) struct Votes {
    reports: Vec<Report>,
    views: usize,
    labels: BTreeSet<String>,
}

/// The detector model's confusions: how often it confuses a label, and the labels it takes a
/// label for (empty: any other).
pub(super) struct Confusion<'a> {
    pub(super) probability: f64,
    pub(super) similar: &'a dyn Fn(&str) -> Vec<String>,
}

/// A view's miss probability kept away from 0 and 1, so that its logarithms are finite.
fn clamp_miss(m: f64) -> f64 {
    if m.is_finite() {
        m.clamp(1e-6, 1.0 - 1e-6)
    } else {
        0.5
    }
}

impl Votes {
    /// Starts the reports of a new view.
    pub(super) fn next_view(&mut self) {
        self.views += 1;
    }

    /// Records one item report of the current view, made with miss probability `miss`.
    pub(super) fn push(&mut self, label: &str, position: [f64; 3], miss: f64) {
        let label = crate::labels::canonical(label);
        self.labels.insert(label.clone());
        self.reports.push(Report { label, position, view: self.views, miss: clamp_miss(miss) });
    }

    /// Whether the reports within `radius` of `spot` favour `goal` being there over each label
    /// the detector could have taken for it (module docs): the log ratio above 0 for every such
    /// label (`strict`), or not below 0 (`!strict`).
    pub(super) fn leads(
        &self,
        goal: &Target,
        spot: [f64; 3],
        radius: f64,
        strict: bool,
        confusion: &Confusion<'_>,
    ) -> bool {
        let c = confusion.probability;
        if c.is_nan() || c <= 0.0 {
            return true;
        }
        let c = c.min(1.0 - 1e-6);
        // Each view's first report near the spot, per label (views are numbered in order).
        let mut own: Vec<(usize, f64)> = Vec::new();
        let mut others: Vec<(&str, Vec<(usize, f64)>)> = Vec::new();
        for r in &self.reports {
            if dist3(r.position, spot) > radius {
                continue;
            }
            let views = if goal.matches(&r.label) {
                &mut own
            } else if let Some(k) = others.iter().position(|e| e.0 == r.label) {
                &mut others[k].1
            } else {
                others.push((&r.label, Vec::new()));
                &mut others.last_mut().expect("just pushed").1
            };
            if views.last().map(|v| v.0) != Some(r.view) {
                views.push((r.view, r.miss));
            }
        }
        let beside = |v: &[(usize, f64)]| v.iter().any(|x| own.iter().any(|o| o.0 == x.0));
        for (label, views) in others.iter().filter(|(_, v)| !beside(v)) {
            let similar = (confusion.similar)(label);
            let q = if similar.is_empty() {
                1.0 / self.labels.len().saturating_sub(1).max(1) as f64
            } else {
                let n = similar.iter().filter(|l| goal.matches(l)).count();
                if n == 0 {
                    continue;
                }
                n as f64 / similar.len() as f64
            };
            let for_goal: f64 = own.iter().map(|(_, m)| ((1.0 - c) * m / (c * q)).ln()).sum();
            let against: f64 = views.iter().map(|(_, m)| m.ln()).sum();
            let llr = for_goal + against;
            if llr < 0.0 || (strict && llr == 0.0) {
                return false;
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn goal(label: &str) -> Target {
        Target::exact(label)
    }

    /// A confusion table: salt and pepper shakers; mugs and cups; plates and bowls.
    fn similar(label: &str) -> Vec<String> {
        let sets: [&[&str]; 3] =
            [&["salt shaker", "pepper shaker"], &["mug", "cup"], &["plate", "bowl"]];
        let same = |l: &str| crate::labels::canonical(l) == crate::labels::canonical(label);
        sets.iter()
            .find(|s| s.iter().any(|l| same(l)))
            .map(|s| s.iter().filter(|l| !same(l)).map(|l| l.to_string()).collect())
            .unwrap_or_default()
    }

    /// `realistic`'s confusion probability with the table above.
    const TABLE: Confusion<'static> = Confusion { probability: 0.05, similar: &similar };

    impl Votes {
        fn leads_t(&self, goal: &Target, spot: [f64; 3], strict: bool) -> bool {
            self.leads(goal, spot, 0.1, strict, &TABLE)
        }
    }

    /// Votes of one report per view, in order, each view missing with probability 0.25.
    fn views(reports: &[(&str, [f64; 3])]) -> Votes {
        let mut v = Votes::default();
        for (label, p) in reports {
            v.next_view();
            v.push(label, *p, 0.25);
        }
        v
    }

    #[test]
    fn a_confused_pair_is_outvoted_by_the_objects_own_label() {
        // Two reports of a salt shaker where three views saw a pepper shaker: with c = 0.05 and
        // a miss of 0.25, 2 ln(0.95 x 0.25 / 0.05) + 3 ln(0.25) < 0.
        let mut v = views(&[
            ("PepperShaker", [1.0, 2.0, 0.9]),
            ("salt shaker", [1.01, 2.0, 0.9]),
            ("PepperShaker", [1.02, 2.0, 0.9]),
            ("SaltShaker", [1.0, 2.01, 0.9]),
            ("PepperShaker", [1.0, 1.99, 0.9]),
        ]);
        let spot = [1.0, 2.0, 0.9];
        assert!(!v.leads_t(&goal("salt shaker"), spot, true));
        assert!(!v.leads_t(&goal("salt shaker"), spot, false));
        // The object itself leads at its spot, and a target elsewhere is not outvoted by it.
        assert!(v.leads_t(&goal("pepper shaker"), spot, true));
        v.next_view();
        v.push("SaltShaker", [3.0, 2.0, 0.9], 0.25);
        v.next_view();
        v.push("SaltShaker", [3.02, 2.0, 0.9], 0.25);
        assert!(v.leads_t(&goal("salt shaker"), [3.01, 2.0, 0.9], true));
        // A detector that never confuses labels: every pair confirms.
        let never = Confusion { probability: 0.0, similar: &similar };
        assert!(v.leads(&goal("salt shaker"), spot, 0.1, true, &never));
    }

    #[test]
    fn poor_views_say_less_against_the_target() {
        // The same counts from views that miss half the time: the pepper shaker's three views
        // without a salt shaker are what such views give if both stand there.
        let mut v = Votes::default();
        for label in ["PepperShaker", "SaltShaker", "PepperShaker", "SaltShaker", "PepperShaker"] {
            v.next_view();
            v.push(label, [1.0, 2.0, 0.9], 0.5);
        }
        assert!(v.leads_t(&goal("salt shaker"), [1.0, 2.0, 0.9], true));
    }

    #[test]
    fn only_labels_the_detector_confuses_with_the_target_vote() {
        // A plate 0.05 m from a mug and seen more often: not a label the detector takes for a
        // mug, so no vote; a cup is, until a view reports both (two objects, side by side).
        let mut v = views(&[
            ("Plate", [0.05, 0.0, 0.8]),
            ("Plate", [0.05, 0.0, 0.8]),
            ("Plate", [0.05, 0.0, 0.8]),
            ("Mug", [0.0, 0.0, 0.8]),
            ("Mug", [0.01, 0.0, 0.8]),
        ]);
        let mug = goal("mug");
        assert!(v.leads_t(&mug, [0.0, 0.0, 0.8], true));
        for _ in 0..3 {
            v.next_view();
            v.push("Cup", [0.04, 0.0, 0.8], 0.25);
        }
        assert!(!v.leads_t(&mug, [0.0, 0.0, 0.8], true));
        v.next_view();
        v.push("Cup", [0.04, 0.0, 0.8], 0.25);
        v.push("Mug", [0.0, 0.01, 0.8], 0.25);
        assert!(v.leads_t(&mug, [0.0, 0.0, 0.8], true));
        // With the real table: a lemon is taken for an orange or a tangerine (WordNet's
        // siblings), so q = 1/2, and four views of a lemon outweigh two of an orange.
        let v = views(&[
            ("Lemon", [0.0, 0.0, 0.5]),
            ("Lemon", [0.0, 0.0, 0.5]),
            ("ObjaOrange", [0.0, 0.0, 0.5]),
            ("Lemon", [0.0, 0.0, 0.5]),
            ("Orange", [0.0, 0.0, 0.5]),
            ("Lemon", [0.0, 0.0, 0.5]),
        ]);
        let real = |l: &str| godhs_reason::similar_labels(l);
        let c = Confusion { probability: 0.05, similar: &real };
        assert!(!v.leads(&goal("orange"), [0.0, 0.0, 0.5], 0.1, true, &c));
    }

    #[test]
    fn a_label_outside_the_table_counts_against_every_label_seen() {
        // A fossil (no siblings) may be taken for any of the labels seen: with two others seen,
        // q = 1/2; with many seen, a confusion into the target is rarer and the target leads.
        let mut v = views(&[
            ("ObjaFossil", [0.0, 0.0, 0.5]),
            ("ObjaFossil", [0.0, 0.0, 0.5]),
            ("ObjaFossil", [0.0, 0.0, 0.5]),
            ("ObjaFossil", [0.0, 0.0, 0.5]),
            ("Mug", [0.0, 0.0, 0.5]),
            ("Mug", [0.0, 0.0, 0.5]),
        ]);
        v.next_view();
        v.push("Plate", [5.0, 0.0, 0.5], 0.25);
        let none = |_: &str| Vec::new();
        let c = Confusion { probability: 0.05, similar: &none };
        assert!(!v.leads(&goal("mug"), [0.0, 0.0, 0.5], 0.1, true, &c));
        for k in 0..40 {
            v.next_view();
            v.push(&format!("thing{k}"), [9.0, 0.0, 0.5], 0.25);
        }
        assert!(v.leads(&goal("mug"), [0.0, 0.0, 0.5], 0.1, true, &c));
    }

    #[test]
    fn one_report_is_kept_until_outvoted_and_far_or_repeated_reports_do_not_vote() {
        // One salt shaker against one pepper shaker: ln(4.75) + ln(0.25) > 0, kept; against
        // two, not.
        let mut v = views(&[("SaltShaker", [0.0, 0.0, 0.5]), ("PepperShaker", [0.05, 0.0, 0.5])]);
        let g = goal("salt shaker");
        assert!(v.leads_t(&g, [0.0, 0.0, 0.5], false));
        v.next_view();
        v.push("PepperShaker", [0.04, 0.0, 0.5], 0.25);
        assert!(!v.leads_t(&g, [0.0, 0.0, 0.5], false));
        // Reports beyond the radius do not vote.
        assert!(v.leads_t(&g, [-0.08, 0.0, 0.5], true));
        // Nor does a second report of one label in one view count twice.
        let mut v = views(&[("SaltShaker", [0.0, 0.0, 0.5])]);
        v.next_view();
        v.push("PepperShaker", [0.02, 0.0, 0.5], 0.25);
        v.push("PepperShaker", [0.03, 0.0, 0.5], 0.25);
        assert!(v.leads_t(&g, [0.0, 0.0, 0.5], false));
    }
}

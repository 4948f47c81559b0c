//! **oracle**: reads the referee's ground truth and looks first at the carrier feature holding the
//! nearest instance of the target (then the next instances). The only strategy that reads the
//! referee.

use godhs_scene::Feature;

use super::strategy::SearchStrategy;
use super::Engine;

/// The strategy (see the module docs).
pub(super) struct Oracle;

impl SearchStrategy for Oracle {
    fn search(&self, e: &mut Engine<'_>) {
        e.oracle();
    }
}

impl Engine<'_> {
    pub(super) fn oracle(&mut self) {
        let referee = self.referee;
        let items: Vec<(String, Feature)> = referee
            .scene
            .ground_truth()
            .items
            .iter()
            .filter(|i| self.goals[self.goal].matches(&i.label))
            .filter_map(|i| Some((referee.track_of(i.carrier.as_str())?, i.feature)))
            .collect();
        let field = self.field_here();
        let mut v: Vec<(f64, String, Feature)> =
            items.into_iter().map(|(c, f)| (self.carrier_distance(&field, &c), c, f)).collect();
        v.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for (_, c, f) in v {
            if self.look(&c, f) {
                return;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::double::{search_with, units, Faults, Prefer};
    use crate::Strategy;

    #[test]
    fn the_oracle_looks_first_where_the_referee_says_the_target_is() {
        for (target, unit) in [("orange", ("cabinet", "inside")), ("cup", ("table", "top"))] {
            let r = search_with(Faults::default(), Strategy::Oracle, target, &Prefer(vec![]), 0);
            assert_eq!(units(&r), vec![(unit.0.to_owned(), unit.1.to_owned())], "{target}");
            assert!(r.metrics.success && r.metrics.reasoner_calls == 0);
        }
    }
}

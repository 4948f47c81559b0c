//! **random**: a seeded uniformly random order of rooms, of carriers in each room and of features
//! of each carrier.

use rand::seq::SliceRandom;

use super::strategy::SearchStrategy;
use super::Engine;

/// The strategy (see the module docs).
pub(super) struct Random;

impl SearchStrategy for Random {
    fn search(&self, e: &mut Engine<'_>) {
        e.random();
    }
}

impl Engine<'_> {
    pub(super) fn random(&mut self) {
        let mut rooms: Vec<usize> = (0..self.seg.rooms.len()).collect();
        rooms.shuffle(&mut self.rng);
        for room in rooms {
            if self.done() {
                return;
            }
            self.enter_room(room);
            let mut carriers = self.carriers_in(room);
            carriers.shuffle(&mut self.rng);
            for t in carriers {
                let mut feats = self.features_of(&t);
                feats.shuffle(&mut self.rng);
                if self.look_all(&t, &feats) {
                    return;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::double::{carrier_order, search_with, units, Faults, Prefer};
    use crate::Strategy;

    fn random(seed: u64) -> crate::SearchReport {
        search_with(Faults::default(), Strategy::Random, "orange", &Prefer(vec!["cabinet"]), seed)
    }

    #[test]
    fn random_is_the_same_for_a_seed_and_differs_between_seeds() {
        assert_eq!(units(&random(3)), units(&random(3)));
        let runs: Vec<_> = (0..8).map(random).collect();
        assert!(runs.iter().all(|r| r.metrics.success && r.metrics.reasoner_calls == 0));
        let carrier_orders: std::collections::BTreeSet<Vec<String>> =
            runs.iter().map(carrier_order).collect();
        assert!(carrier_orders.len() >= 2, "{carrier_orders:?}");
        // The cabinet's features come in more than one order too.
        let cabinet: std::collections::BTreeSet<Vec<String>> = runs
            .iter()
            .map(|r| units(r).into_iter().filter(|(c, _)| c == "cabinet").map(|(_, f)| f).collect())
            .collect();
        assert!(cabinet.len() >= 2, "{cabinet:?}");
    }
}

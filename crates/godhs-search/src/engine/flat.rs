//! **flat**: one SortCarriers call over every carrier of the house, then ReasonFeatures per
//! carrier, in that order.

use super::strategy::SearchStrategy;
use super::Engine;

/// The strategy (see the module docs).
pub(super) struct Flat;

impl SearchStrategy for Flat {
    fn search(&self, e: &mut Engine<'_>) {
        e.flat();
    }
}

impl Engine<'_> {
    pub(super) fn flat(&mut self) {
        let tracks: Vec<String> = self.known.iter().map(|k| k.track.clone()).collect();
        let order = self.sort_carriers(godhs_reason::HOUSE, &tracks, false);
        for t in order {
            let feats = self.reasoned_features(&t);
            if self.look_all(&t, &feats) {
                return;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::double::{carrier_order, decisions, search_with, Faults, Prefer};
    use crate::Strategy;

    #[test]
    fn flat_ranks_every_carrier_of_the_house_once_and_follows_the_ranking() {
        for prefer in [vec!["counter", "table", "cabinet"], vec!["table", "cabinet", "counter"]] {
            let r = search_with(Faults::default(), Strategy::Flat, "orange", &Prefer(prefer), 0);
            let sorts = decisions(&r, "sort_carriers");
            assert_eq!(sorts.len(), 1);
            let mut all = sorts[0].candidates.clone();
            all.sort();
            assert_eq!(all, ["cabinet", "counter", "table"]);
            // No rooms: neither InferRoom, SortRooms nor ClassifyCarrier is asked.
            for q in ["infer_room", "sort_rooms", "classify_carrier"] {
                assert!(decisions(&r, q).is_empty(), "{q}");
            }
            // In the answer's order, up to the cabinet, which holds the orange.
            let order = carrier_order(&r);
            assert_eq!(order, sorts[0].answer[..order.len()]);
            assert_eq!(order.last().map(String::as_str), Some("cabinet"));
            assert!(r.metrics.success);
        }
    }
}

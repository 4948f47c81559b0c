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
        let order = self.sort_carriers(godhs_reason::embedded::HOUSE, &tracks, false);
        for t in order {
            let feats = self.reasoned_features(&t);
            if self.look_all(&t, &feats) {
                return;
            }
        }
    }
}

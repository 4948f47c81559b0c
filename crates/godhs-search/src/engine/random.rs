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

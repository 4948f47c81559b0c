//! **coverage**: rooms nearest first (navigation distance to the room's entry, from wherever the
//! robot is), in each room the carriers nearest first, every feature of every carrier.

use super::strategy::SearchStrategy;
use super::Engine;

/// The strategy (see the module docs).
pub(super) struct Coverage;

impl SearchStrategy for Coverage {
    fn search(&self, e: &mut Engine<'_>) {
        e.coverage();
    }
}

impl Engine<'_> {
    pub(super) fn coverage(&mut self) {
        let mut rooms: Vec<usize> = (0..self.seg.rooms.len()).collect();
        while !rooms.is_empty() && !self.done() {
            let field = self.field_here();
            let (k, _) = rooms
                .iter()
                .enumerate()
                .map(|(k, r)| (k, self.room_distance(&field, *r)))
                .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
                .expect("non-empty");
            let room = rooms.remove(k);
            self.enter_room(room);
            let mut left = self.carriers_in(room);
            while !left.is_empty() && !self.done() {
                let next = self.nearest_first(&left).remove(0);
                left.retain(|t| *t != next);
                let feats = self.features_of(&next);
                if self.look_all(&next, &feats) {
                    return;
                }
                for t in self.carriers_in(room) {
                    if !left.contains(&t) && !self.searched_units.iter().any(|(c, _)| *c == t) {
                        left.push(t);
                    }
                }
            }
        }
    }
}

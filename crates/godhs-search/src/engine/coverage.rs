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

#[cfg(test)]
mod tests {
    use godhs_plan::SensedWorld;

    use super::super::double::{
        carrier_order, goals, search_with, searched, units, Double, Faults, Prefer,
    };
    use crate::trace::Event;
    use crate::Strategy;

    fn coverage(target: &str, prefer: Vec<&'static str>) -> crate::SearchReport {
        search_with(Faults::default(), Strategy::Coverage, target, &Prefer(prefer), 0)
    }

    #[test]
    fn coverage_never_asks_the_reasoner_and_its_order_does_not_follow_it() {
        let a = coverage("cup", vec!["cabinet", "inside"]);
        let b = coverage("cup", vec!["counter", "table", "top"]);
        assert_eq!(a.metrics.reasoner_calls, 0);
        assert!(!a.trace.iter().any(|e| matches!(e, Event::Decision { .. })));
        assert_eq!(units(&a), units(&b));
        assert!(a.metrics.success);
    }

    #[test]
    fn coverage_looks_at_every_feature_of_a_carrier_before_the_next_nearest_first() {
        let r = coverage("cup", vec![]);
        let order = carrier_order(&r);
        // Every feature, carrier by carrier: the units come in blocks, one per carrier.
        let u = units(&r);
        let blocks: Vec<&String> = u.iter().map(|(c, _)| c).fold(Vec::new(), |mut v, c| {
            if v.last() != Some(&c) {
                v.push(c);
            }
            v
        });
        assert_eq!(blocks, order.iter().collect::<Vec<_>>());
        let double = Double::new(Faults::default());
        for (k, c) in order.iter().enumerate() {
            let n = u.iter().filter(|(cc, _)| cc == c).count();
            let offered = double.carriers.iter().find(|s| &s.track == c).unwrap().features.len();
            // All of a carrier's features, but for the last one, where the cup was found.
            assert!(n == offered || (k + 1 == order.len() && n <= offered), "{c}: {u:?}");
        }
        // The first carrier is the nearest one, by path on the sensed floor, to the room's
        // entry, where the robot went first.
        let (_, robot) = searched(Faults::default(), Strategy::Coverage, "cup", &Prefer(vec![]), 0);
        let entry = goals(&robot)[0];
        let world = SensedWorld::of(&double);
        let field = godhs_robot::field_from(&world.geometry, &world.navigable, entry);
        let g = world.geometry;
        let distance = |track: &str| {
            let m = world.carrier_model(track).unwrap();
            let p = world.approach_pose(&m).unwrap();
            field[g.index(g.cell_of(p.position())).unwrap()]
        };
        let nearest = ["cabinet", "table", "counter"]
            .into_iter()
            .min_by(|a, b| distance(a).total_cmp(&distance(b)))
            .unwrap();
        assert_eq!(order[0], nearest, "entry {entry:?}");
    }
}

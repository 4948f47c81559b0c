//! **godhs** (Algorithm 1): InferRoom for every segmented room from the carriers seen in it;
//! SortRooms; for each room: enter it, ClassifyCarrier on the carriers seen there, focus-scan
//! each chosen carrier (each time the nearest not yet scanned), SortCarriers; for each carrier:
//! ReasonFeatures among the features its structure offers; look at each chosen feature in order.
//! The dynamic updates, the leftover rule and the second pass are described in [`super`].

use std::collections::{BTreeMap, BTreeSet};

use super::strategy::SearchStrategy;
use super::Engine;

/// The strategy (see the module docs).
pub(super) struct Godhs;

impl SearchStrategy for Godhs {
    fn search(&self, e: &mut Engine<'_>) {
        e.godhs();
    }
}

impl Engine<'_> {
    pub(super) fn godhs(&mut self) {
        self.infer_rooms();
        self.godhs_rooms();
    }

    fn godhs_rooms(&mut self) {
        let all_rooms: Vec<String> = (0..self.seg.rooms.len()).map(|r| r.to_string()).collect();
        let mut remaining = self.sort_rooms(&all_rooms, false);
        // The prior of each room (SortRooms over all of them), for the leftover rule.
        let p_room: BTreeMap<usize, f64> = remaining
            .iter()
            .zip(self.answer_probs(&remaining))
            .filter_map(|(k, p)| k.parse::<usize>().ok().map(|r| (r, p)))
            .collect();
        let mut visited: Vec<usize> = Vec::new();
        while let Some(room_key) = (!remaining.is_empty()).then(|| remaining.remove(0)) {
            if self.done() {
                return;
            }
            let Ok(room) = room_key.parse::<usize>() else { continue };
            visited.push(room);
            if self.search_room(room) {
                return;
            }
            if self.cfg.dynamic && self.cfg.leftovers {
                let next = remaining.first().and_then(|k| k.parse::<usize>().ok());
                if self.search_leftovers(room, next, &p_room) {
                    return;
                }
            }
            if self.cfg.dynamic && remaining.len() >= 2 {
                remaining = self.sort_rooms(&remaining, true);
            }
        }
        if self.cfg.dynamic {
            self.second_pass(&visited);
        }
    }

    /// Dynamic update at the end of the rooms (Sec. III-A): the carriers ClassifyCarrier left
    /// out and the features ReasonFeatures left out, room by room in the order the rooms were
    /// searched, ranked again by SortCarriers and ReasonFeatures (counted as re-evaluations),
    /// before the exhaustive pass.
    fn second_pass(&mut self, rooms: &[usize]) {
        for &room in rooms {
            if self.done() {
                return;
            }
            let left: Vec<String> = self
                .carriers_in(room)
                .into_iter()
                .filter(|t| {
                    self.features_of(t)
                        .iter()
                        .any(|f| !self.searched_units.contains(&(t.clone(), *f)))
                })
                .collect();
            if left.is_empty() {
                continue;
            }
            let room_type = self.room_types.get(room).cloned().unwrap_or_default();
            self.enter_room(room);
            let order = self.sort_carriers(&room_type, &left, true);
            for track in order {
                let mut feats = self.reasoned_features(&track);
                for f in self.features_of(&track) {
                    if !feats.contains(&f) {
                        feats.push(f);
                    }
                }
                if self.look_all(&track, &feats) {
                    return;
                }
            }
        }
    }

    /// Searches one room the GODHS way; whether to stop.
    fn search_room(&mut self, room: usize) -> bool {
        self.enter_room(room);
        let room_type = self.room_types.get(room).cloned().unwrap_or_default();
        let mut considered: BTreeSet<String> = BTreeSet::new();
        let mut queue: Vec<String> = self.classify(room, &room_type, &mut considered);
        self.scan_nearest_first(&queue);
        queue = self.sort_carriers(&room_type, &queue, false);
        while !queue.is_empty() {
            let track = queue.remove(0);
            let feats = self.reasoned_features(&track);
            if self.look_all(&track, &feats) {
                return true;
            }
            if self.cfg.dynamic {
                let new = self.classify(room, &room_type, &mut considered);
                self.scan_nearest_first(&new);
                queue.extend(new);
                if queue.len() >= 2 {
                    queue = self.sort_carriers(&room_type, &queue, true);
                }
            }
        }
        false
    }

    /// Dynamic update before leaving `room` (ours, beyond the paper): the carriers
    /// ClassifyCarrier left out are searched here, likeliest first, while one is likelier than
    /// the next room's likeliest carrier: P(room) P(c | room) >= P(next) max P(c' | next), with
    /// P(room) from the first SortRooms and P(c | room) from SortCarriers over all of the room's
    /// carriers (asked again, counted as re-evaluations), each searched at the features
    /// ReasonFeatures chooses. Under one target and perfect looks every hypothesis not yet ruled
    /// out keeps its prior up to one common factor, so comparing priors compares posteriors.
    /// Without probabilities (a reasoner that only orders) nothing is searched here. Whether
    /// the target was found.
    fn search_leftovers(
        &mut self,
        room: usize,
        next: Option<usize>,
        p_room: &BTreeMap<usize, f64>,
    ) -> bool {
        let Some(next) = next else { return false };
        let searched = |e: &Self, t: &String| e.searched_units.iter().any(|(c, _)| c == t);
        let all = self.carriers_in(room);
        if all.len() < 2 || !all.iter().any(|t| !searched(self, t)) || self.done() {
            return false;
        }
        let room_type = self.room_types.get(room).cloned().unwrap_or_default();
        let order = self.sort_carriers(&room_type, &all, true);
        let here: Vec<(String, f64)> = order
            .iter()
            .filter_map(|t| self.last_probs.get(t).map(|p| (t.clone(), *p)))
            .filter(|(t, _)| !searched(self, t))
            .collect();
        if here.is_empty() {
            return false;
        }
        let next_type = self.room_types.get(next).cloned().unwrap_or_default();
        let there = self.carriers_in(next);
        let best_there = match there.len() {
            0 => 0.0,
            1 => 1.0,
            _ => {
                let o = self.sort_carriers(&next_type, &there, true);
                o.first().and_then(|t| self.last_probs.get(t).copied()).unwrap_or(1.0)
            }
        };
        let bar = p_room.get(&next).copied().unwrap_or(0.0) * best_there;
        let p_here = p_room.get(&room).copied().unwrap_or(0.0);
        for (track, p) in here {
            if self.done() || p_here * p < bar {
                break;
            }
            self.scan(&track);
            let feats = self.reasoned_features(&track);
            if self.look_all(&track, &feats) {
                return true;
            }
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::super::double::{carrier_order, decisions, search_with, units, Faults, Prefer};
    use crate::trace::Event;
    use crate::{SearchReport, Strategy};

    fn godhs(prefer: Vec<&'static str>) -> SearchReport {
        search_with(Faults::default(), Strategy::Godhs, "orange", &Prefer(prefer), 0)
    }

    fn scans(r: &SearchReport) -> Vec<String> {
        r.trace
            .iter()
            .filter_map(|e| match e {
                Event::Scan { carrier, .. } => Some(carrier.clone()),
                _ => None,
            })
            .collect()
    }

    #[test]
    fn godhs_asks_the_five_queries_in_the_papers_order_and_looks_where_they_point() {
        let r = godhs(vec!["cabinet", "inside"]);
        let asked: Vec<String> = r
            .trace
            .iter()
            .filter_map(|e| match e {
                Event::Decision { record, .. } => Some(record.query.clone()),
                _ => None,
            })
            .collect();
        assert_eq!(
            asked,
            ["infer_room", "sort_rooms", "classify_carrier", "sort_carriers", "reason_features"]
        );
        assert_eq!(units(&r), [("cabinet".to_owned(), "inside".to_owned())]);
        assert_eq!(r.metrics.units[0], 1);
    }

    #[test]
    fn godhs_searches_carriers_in_the_reasoners_order_and_scans_them_nearest_first() {
        let likely = godhs(vec!["cabinet", "inside"]);
        let unlikely = godhs(vec!["counter", "table", "cabinet"]);
        assert_eq!(carrier_order(&unlikely), ["counter", "table", "cabinet"]);
        // The focused scans do not follow the ranking: nearest first, the same either way.
        assert_eq!(scans(&likely), scans(&unlikely));
        // Dynamic update: after a carrier that did not hold the target, the carriers left are
        // ranked again, and that call is a re-evaluation.
        let sorts = decisions(&unlikely, "sort_carriers");
        assert!(sorts.len() >= 2 && !sorts[0].reevaluation && sorts[1].reevaluation);
        assert_eq!(sorts[1].candidates, ["table", "cabinet"]);
        assert!(unlikely.metrics.success && unlikely.metrics.units[0] > likely.metrics.units[0]);
    }
}

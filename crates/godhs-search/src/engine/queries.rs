//! The reasoner's queries as the strategies ask them: InferRoom for every room, SortRooms (rooms
//! given nearest first), ClassifyCarrier on a room's carriers not yet considered, SortCarriers,
//! ReasonFeatures among the features a carrier offers, and the probabilities of an answer.

use std::collections::BTreeSet;

use godhs_scene::Feature;

use super::Engine;

impl Engine<'_> {
    /// InferRoom for every room with objects.
    pub(super) fn infer_rooms(&mut self) {
        let types: Vec<String> = self.cfg.room_types.clone();
        for r in 0..self.seg.rooms.len() {
            let labels: Vec<String> =
                self.seg.rooms[r].objects.iter().map(|o| o.label.clone()).collect();
            if labels.is_empty() {
                self.room_types[r] = "unknown".into();
                continue;
            }
            let about = format!("room {r}: {}", labels.join(", "));
            let answer = self.ask("infer_room", &about, &types, false, false, |rs| {
                let o: Vec<&str> = labels.iter().map(String::as_str).collect();
                let t: Vec<&str> = types.iter().map(String::as_str).collect();
                rs.infer_room(&o, &t)
            });
            self.room_types[r] = answer.first().cloned().unwrap_or_else(|| "unknown".into());
        }
    }

    pub(super) fn sort_rooms(&mut self, keys: &[String], reevaluation: bool) -> Vec<String> {
        // Rooms go to the reasoner nearest first (navigation distance to their entry), so that
        // rooms it cannot tell apart (two bedrooms) are taken in the order that drives less.
        let field = self.field_here();
        let mut by_distance: Vec<(f64, &String)> = keys
            .iter()
            .map(|k| {
                let d = k.parse().map_or(f64::INFINITY, |r| self.room_distance(&field, r));
                (d, k)
            })
            .collect();
        // A stable sort: equally far rooms keep the caller's order.
        by_distance.sort_by(|a, b| a.0.total_cmp(&b.0));
        let keys: Vec<String> = by_distance.into_iter().map(|(_, k)| k.clone()).collect();
        let keys = keys.as_slice();
        let pairs: Vec<(String, String)> = keys
            .iter()
            .map(|k| {
                let t = k.parse::<usize>().ok().and_then(|r| self.room_types.get(r).cloned());
                (k.clone(), t.unwrap_or_default())
            })
            .collect();
        let target = self.target.clone();
        self.ask("sort_rooms", "", keys, true, reevaluation, |r| r.sort_rooms(&target, &pairs))
    }

    /// ClassifyCarrier on the room's carriers not yet considered.
    pub(super) fn classify(
        &mut self,
        room: usize,
        room_type: &str,
        considered: &mut BTreeSet<String>,
    ) -> Vec<String> {
        let fresh: Vec<String> =
            self.carriers_in(room).into_iter().filter(|t| !considered.contains(t)).collect();
        if fresh.is_empty() {
            return Vec::new();
        }
        considered.extend(fresh.iter().cloned());
        let pairs: Vec<(String, String)> =
            fresh.iter().map(|t| (t.clone(), self.label_of(t))).collect();
        let target = self.target.clone();
        let reeval = !self.searched_units.is_empty()
            && self.searched_units.iter().any(|(c, _)| self.carriers_in(room).contains(c));
        self.ask("classify_carrier", &format!("room {room}"), &fresh, false, reeval, |r| {
            r.classify_carrier(&target, room_type, &pairs)
        })
    }

    pub(super) fn sort_carriers(
        &mut self,
        room_type: &str,
        tracks: &[String],
        reeval: bool,
    ) -> Vec<String> {
        if tracks.len() <= 1 {
            return tracks.to_vec();
        }
        let pairs: Vec<(String, String)> =
            tracks.iter().map(|t| (t.clone(), self.label_of(t))).collect();
        let target = self.target.clone();
        self.ask("sort_carriers", room_type, tracks, true, reeval, |r| {
            r.sort_carriers(&target, room_type, &pairs)
        })
    }

    /// ReasonFeatures for a carrier (only the features its structure offers).
    pub(super) fn reasoned_features(&mut self, track: &str) -> Vec<Feature> {
        let feats = self.features_of(track);
        if feats.len() <= 1 {
            return feats;
        }
        let answer = self.ask_features(track, &feats);
        let chosen: Vec<Feature> = answer.iter().filter_map(|n| Feature::parse(n)).collect();
        if chosen.is_empty() {
            feats
        } else {
            chosen
        }
    }

    /// Asks ReasonFeatures about a carrier's features; the answer's feature names.
    pub(super) fn ask_features(&mut self, track: &str, feats: &[Feature]) -> Vec<String> {
        let label = self.label_of(track);
        let names = Self::feature_names(feats);
        let target = self.target.clone();
        self.ask("reason_features", track, &names, false, false, |r| {
            r.reason_features(&target, &label, feats)
        })
    }

    /// Probabilities for an answer: the decision's own where it gave them for every entry,
    /// else weights from the ranks ([`crate::plus::rank_weights`]).
    pub(super) fn answer_probs(&self, answer: &[String]) -> Vec<f64> {
        let given: Option<Vec<f64>> =
            answer.iter().map(|k| self.last_probs.get(k).copied()).collect();
        match given {
            Some(v) if v.iter().sum::<f64>() > 0.0 => {
                let s: f64 = v.iter().sum();
                v.into_iter().map(|x| x / s).collect()
            }
            _ => crate::plus::rank_weights(answer.len()),
        }
    }

    pub(super) fn feature_names(features: &[Feature]) -> Vec<String> {
        features.iter().map(|f| f.to_string()).collect()
    }
}

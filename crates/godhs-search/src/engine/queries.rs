//! The reasoner's queries as the strategies ask them: InferRoom for every room, SortRooms (rooms
//! given nearest first), ClassifyCarrier on a room's carriers not yet considered, SortCarriers,
//! ReasonFeatures among the features a carrier offers, and the probabilities of an answer.

use std::collections::BTreeSet;

use godhs_reason::MAX_CANDIDATES;
use godhs_scene::Feature;

use super::Engine;

impl Engine<'_> {
    /// InferRoom for every room with objects.
    pub(super) fn infer_rooms(&mut self) {
        let types: Vec<String> = self.cfg.room_types.clone();
        for r in 0..self.seg.rooms.len() {
            // Typed for an earlier goal of the same run: the type stands.
            if !self.room_types[r].is_empty() {
                continue;
            }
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
        if tracks.len() > MAX_CANDIDATES {
            return self.sort_carriers_in_chunks(room_type, tracks, reeval);
        }
        self.sort_carriers_once(room_type, tracks, reeval)
    }

    fn sort_carriers_once(
        &mut self,
        room_type: &str,
        tracks: &[String],
        reeval: bool,
    ) -> Vec<String> {
        let pairs: Vec<(String, String)> =
            tracks.iter().map(|t| (t.clone(), self.label_of(t))).collect();
        let target = self.target.clone();
        self.ask("sort_carriers", room_type, tracks, true, reeval, |r| {
            r.sort_carriers(&target, room_type, &pairs)
        })
    }

    /// SortCarriers over more carriers than one query holds ([`MAX_CANDIDATES`]): the first
    /// chunk is ranked alone, and its likeliest carrier (the anchor) joins every later chunk, so
    /// that a carrier's probability over the anchor's in the same answer puts every chunk on one
    /// scale. The merged ranking orders all carriers by that ratio (ties: the earlier chunk, then
    /// the better rank), and its probabilities (the ratios, normalised) stand as the answer's.
    fn sort_carriers_in_chunks(
        &mut self,
        room_type: &str,
        tracks: &[String],
        reeval: bool,
    ) -> Vec<String> {
        let (first, rest) = tracks.split_at(MAX_CANDIDATES);
        let order = self.sort_carriers_once(room_type, first, reeval);
        let probs = self.answer_probs(&order);
        let anchor = order[0].clone();
        let mut answers = vec![(order, probs)];
        for chunk in rest.chunks(MAX_CANDIDATES - 1) {
            let mut asked = vec![anchor.clone()];
            asked.extend(chunk.iter().cloned());
            let order = self.sort_carriers_once(room_type, &asked, reeval);
            let probs = self.answer_probs(&order);
            answers.push((order, probs));
        }
        let merged = anchored_merge(&answers, &anchor);
        self.last_probs = merged.iter().cloned().collect();
        merged.into_iter().map(|(t, _)| t).collect()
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

/// Chunked answers merged on one scale: every answer (keys in ranked order, their probabilities)
/// holds `anchor`, and a key's score is its probability over the anchor's in the same answer.
/// All keys, each once, by score (ties: the earlier answer, then its order), with the scores
/// normalised to sum to 1. The anchor takes its score from the first answer.
fn anchored_merge(answers: &[(Vec<String>, Vec<f64>)], anchor: &str) -> Vec<(String, f64)> {
    let mut scored: Vec<(f64, usize, String)> = Vec::new();
    for (k, (order, probs)) in answers.iter().enumerate() {
        let at = order.iter().position(|t| t == anchor).unwrap_or(0);
        let scale = probs.get(at).copied().unwrap_or(0.0).max(f64::MIN_POSITIVE);
        for (t, p) in order.iter().zip(probs) {
            if (k > 0 && t == anchor) || scored.iter().any(|s| s.2 == *t) {
                continue;
            }
            scored.push((p / scale, k, t.clone()));
        }
    }
    // A stable sort: within an answer its own order breaks ties.
    scored.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    let total: f64 = scored.iter().map(|s| s.0).sum::<f64>().max(f64::MIN_POSITIVE);
    scored.into_iter().map(|(s, _, t)| (t, s / total)).collect()
}

#[cfg(test)]
mod tests {
    use super::anchored_merge;

    /// Answers as a backend with true scores `score` gives them: a chunk's keys ranked by score,
    /// probabilities the scores normalised within the chunk.
    fn answer(keys: &[String], score: &dyn Fn(&str) -> f64) -> (Vec<String>, Vec<f64>) {
        let mut order = keys.to_vec();
        order.sort_by(|a, b| score(b).total_cmp(&score(a)));
        let total: f64 = order.iter().map(|k| score(k)).sum();
        let probs = order.iter().map(|k| score(k) / total).collect();
        (order, probs)
    }

    #[test]
    fn chunks_anchored_on_the_first_chunks_best_merge_into_the_whole_ranking() {
        // 150 keys with distinct scores in a scrambled order, asked 64 then 63 (+ the anchor).
        let keys: Vec<String> = (0..150).map(|i| format!("c{}", (i * 67) % 150)).collect();
        let score = |k: &str| 1.0 + k[1..].parse::<f64>().unwrap().powi(2);
        let first = answer(&keys[..64], &score);
        let anchor = first.0[0].clone();
        let mut answers = vec![first];
        for chunk in keys[64..].chunks(63) {
            let mut asked = vec![anchor.clone()];
            asked.extend(chunk.iter().cloned());
            answers.push(answer(&asked, &score));
        }
        let merged = anchored_merge(&answers, &anchor);
        let mut whole = keys.clone();
        whole.sort_by(|a, b| score(b).total_cmp(&score(a)));
        assert_eq!(merged.iter().map(|(k, _)| k.clone()).collect::<Vec<_>>(), whole);
        let total: f64 = keys.iter().map(|k| score(k)).sum();
        for (k, p) in &merged {
            assert!((p - score(k) / total).abs() < 1e-9, "{k}: {p}");
        }
    }

    #[test]
    fn an_answer_without_the_anchor_or_with_zeros_still_gives_every_key_once() {
        let keys = |r: std::ops::Range<usize>| r.map(|i| format!("k{i}")).collect::<Vec<_>>();
        let answers = vec![(keys(0..3), vec![0.5, 0.3, 0.2]), (keys(3..6), vec![0.0, 0.0, 0.0])];
        let merged = anchored_merge(&answers, "k0");
        let names: Vec<&str> = merged.iter().map(|(k, _)| k.as_str()).collect();
        assert_eq!(names, ["k0", "k1", "k2", "k3", "k4", "k5"]);
        assert!(merged.iter().all(|(_, p)| p.is_finite()));
    }
}

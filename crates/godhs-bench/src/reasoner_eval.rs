//! The reasoner evaluation (`godhs reasoner eval`): a reasoner scored level by level against real
//! houses' ground truth.
//!
//! Eligible targets: every item except fixtures (the benchmark's one list,
//! [`crate::episodes::is_fixture`]: things built in or fixed to the building that nobody searches
//! for). Levels:
//! - room: rank of the item's true room type among the distinct room types of its house (houses
//!   with one room type are skipped): top-1 and mean reciprocal rank. SortRooms is asked as the
//!   search asks it, over the house's rooms (each with its type), and a type scores the sum of
//!   its rooms' probabilities: the chance that the item is in some room of that type, so that a
//!   house's three bedrooms together outweigh its one kitchen. A reasoner that gives no
//!   probabilities ranks types by their first room in its order. The row "types asked once"
//!   asks SortRooms once over the distinct types instead;
//!   the "per room" frequency baseline (column `FREQ. x COUNT`) knows how many items a room of
//!   each type holds on average and how many rooms of each type the house has;
//! - carrier: rank of its true carrier's type among the distinct carrier types of its room: MRR,
//!   asked the same way (SortCarriers over the room's carriers, a type scoring the sum of its
//!   carriers' probabilities), again beside the types asked once and a per-carrier frequency
//!   baseline (items per carrier of the type, times the carriers of the type in the room);
//! - feature: whether the first feature is the true one (among its carrier's features): top-1;
//! - InferRoom: accuracy of the room type from the carrier labels of each room, among the four
//!   ProcTHOR types and again among the search's ten default types
//!   (`godhs_search::DEFAULT_ROOM_TYPES`, what the search asks);
//! - vocabulary: share of item and carrier types that resolve to a known concept.
//!
//! The breakdown (`--breakdown`) adds, for the room and carrier levels, the true types and the targets (in
//! their true room type; on their true carrier in its room type) where the reasoner loses most
//! to the frequency baseline.
//!
//! Each beside uniform random order (expected values) and a frequency baseline that knows only how
//! often items are found in each room type and carrier type across the evaluated houses.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use std::time::Instant;

use godhs_reason::Knowledge;
use godhs_reason::Reasoner;
use godhs_scene::Scene;
use godhs_scene::{import_house, AssetDatabase};
use serde_json::json;

use crate::episodes::is_fixture;
use crate::error::BenchError;
use crate::summary::text_table as table;

/// The first `limit` houses (all without one) of a ProcTHOR JSONL, imported and validated.
pub fn load_houses(
    houses: &Path,
    assets: &AssetDatabase,
    limit: Option<usize>,
) -> Result<Vec<Scene>, BenchError> {
    let mut scenes = Vec::new();
    let mut index = 0;
    loop {
        if limit.is_some_and(|l| index >= l) {
            break;
        }
        match import_house(houses, index, assets) {
            Ok((s, _, _)) => scenes.push(s),
            Err(godhs_scene::SceneError::Parse { message, .. })
                if message.starts_with("there is no house") =>
            {
                break
            }
            Err(e) => return Err(e.into()),
        }
        index += 1;
    }
    Ok(scenes)
}

/// What the evaluation measured: the summary (JSON, the keys `godhs reasoner eval --json`
/// prints) and the tables behind the text report.
#[derive(Debug)]
pub struct ReasonerEval {
    /// Every figure, as JSON.
    pub summary: serde_json::Value,
    houses: usize,
    reasoner: String,
    rows: Vec<Vec<String>>,
    known_items: usize,
    item_types: usize,
    known_carriers: usize,
    carrier_types: usize,
    vocab_items: f64,
    vocab_carriers: f64,
    unresolved: Vec<String>,
    per_query_us: f64,
    breakdowns: [Breakdown; 4],
}

/// Per true type: episodes, reasoner reciprocal-rank sum, frequency reciprocal-rank sum.
type Breakdown = BTreeMap<String, (usize, f64, f64)>;

fn tally(b: &mut Breakdown, truth: &str, rank: usize, freq_rank: usize) {
    let e = b.entry(truth.to_owned()).or_default();
    e.0 += 1;
    e.1 += 1.0 / (rank + 1) as f64;
    e.2 += 1.0 / (freq_rank + 1) as f64;
}

/// The `n` types with the largest loss to the frequency baseline, as table rows.
fn worst(b: &Breakdown, n: usize) -> Vec<Vec<String>> {
    let mut v: Vec<(&String, &(usize, f64, f64))> = b.iter().collect();
    v.sort_by(|x, y| (y.1 .2 - y.1 .1).total_cmp(&(x.1 .2 - x.1 .1)).then(x.0.cmp(y.0)));
    v.into_iter()
        .take(n)
        .map(|(k, (c, r, f))| {
            let c = *c as f64;
            vec![
                k.clone(),
                format!("{}", c as usize),
                format!("{:.3}", r / c),
                format!("{:.3}", f / c),
            ]
        })
        .collect()
}

#[derive(Debug, Default)]
struct Level {
    n: usize,
    top1: f64,
    rr: f64,
    uni_top1: f64,
    uni_rr: f64,
    freq_top1: f64,
    freq_rr: f64,
}

impl Level {
    fn add(&mut self, rank: usize, n: usize, freq_rank: usize) {
        self.n += 1;
        self.top1 += f64::from(rank == 0);
        self.rr += 1.0 / (rank + 1) as f64;
        self.uni_top1 += 1.0 / n as f64;
        self.uni_rr += (1..=n).map(|k| 1.0 / k as f64).sum::<f64>() / n as f64;
        self.freq_top1 += f64::from(freq_rank == 0);
        self.freq_rr += 1.0 / (freq_rank + 1) as f64;
    }
    fn mean(&self, v: f64) -> f64 {
        if self.n == 0 {
            0.0
        } else {
            v / self.n as f64
        }
    }
}

/// Room types in the order of the probability mass of their rooms in a SortRooms answer over
/// room ids (`type_of` maps each id to its type); ties, and every type where the answer has no
/// probabilities, in the order of their first room.
fn types_by_mass(d: &godhs_reason::Decision, type_of: &BTreeMap<&str, &str>) -> Vec<String> {
    let mut types: Vec<(String, f64)> = Vec::new();
    for (k, id) in d.order().iter().enumerate() {
        let Some(ty) = type_of.get(id.as_str()) else { continue };
        let p = d.probabilities().and_then(|p| p.get(k)).copied().unwrap_or(0.0);
        match types.iter_mut().find(|(t, _)| t == ty) {
            Some(e) => e.1 += p,
            None => types.push(((*ty).to_owned(), p)),
        }
    }
    // A stable sort keeps first appearance among equal masses.
    types.sort_by(|a, b| b.1.total_cmp(&a.1));
    types.into_iter().map(|(t, _)| t).collect()
}

fn rank_of(order: &[String], truth: &str) -> usize {
    order.iter().position(|k| k == truth).unwrap_or(order.len())
}

fn freq_rank(cands: &[String], counts: &BTreeMap<String, usize>, truth: &str) -> usize {
    let mut c: Vec<&String> = cands.iter().collect();
    c.sort_by(|a, b| counts.get(*b).unwrap_or(&0).cmp(counts.get(*a).unwrap_or(&0)).then(a.cmp(b)));
    c.iter().position(|k| *k == truth).unwrap_or(c.len())
}

/// The rank of `truth` among `cands` for the frequency-times-count baseline: a type scores the
/// items found on (in) one of its kind over the evaluated houses (`items / all`) times how many
/// of its kind are here (`here`).
fn freq_count_rank(
    cands: &[String],
    items: &BTreeMap<String, usize>,
    all: &BTreeMap<String, usize>,
    here: &BTreeMap<&str, usize>,
    truth: &str,
) -> usize {
    let score = |ty: &String| {
        let n = items.get(ty).copied().unwrap_or(0) as f64;
        let kinds = all.get(ty).copied().unwrap_or(1).max(1) as f64;
        n / kinds * here.get(ty.as_str()).copied().unwrap_or(0) as f64
    };
    let mut c: Vec<&String> = cands.iter().collect();
    c.sort_by(|a, b| score(b).total_cmp(&score(a)).then(a.cmp(b)));
    c.iter().position(|k| *k == truth).unwrap_or(c.len())
}

/// How many times each value of `pairs` (the second of each) occurs.
fn counts(pairs: &[(String, String)]) -> BTreeMap<&str, usize> {
    let mut m = BTreeMap::new();
    for (_, ty) in pairs {
        *m.entry(ty.as_str()).or_default() += 1;
    }
    m
}

/// Scores `reasoner` on `scenes` (see the module docs); fails on the first query it cannot
/// answer.
pub fn evaluate(reasoner: &dyn Reasoner, scenes: &[Scene]) -> Result<ReasonerEval, BenchError> {
    // Frequency baseline counts over the evaluated houses.
    let (mut room_freq, mut carrier_freq): (BTreeMap<String, usize>, BTreeMap<String, usize>) =
        Default::default();
    // Rooms of each type over the evaluated houses (the per-room frequency baseline).
    let mut room_count: BTreeMap<String, usize> = BTreeMap::new();
    // Carriers of each type over the evaluated houses (the per-carrier frequency baseline).
    let mut carrier_count: BTreeMap<String, usize> = BTreeMap::new();
    for s in scenes {
        let t = s.ground_truth();
        for ty in t.room_types.values() {
            *room_count.entry(ty.clone()).or_default() += 1;
        }
        for c in &s.layout().carriers {
            *carrier_count.entry(c.label.clone()).or_default() += 1;
        }
        for i in t.items.iter().filter(|i| !is_fixture(&i.label)) {
            if let Some(c) = s.layout().carrier(&i.carrier) {
                *room_freq.entry(t.room_types[&c.room].clone()).or_default() += 1;
                *carrier_freq.entry(c.label.clone()).or_default() += 1;
            }
        }
    }
    let (mut room, mut carrier, mut feature, mut infer) =
        (Level::default(), Level::default(), Level::default(), Level::default());
    // The same items: types asked once each, and the frequency-times-count baselines' top-1
    // and reciprocal rank sums.
    let (mut by_type, mut carrier_once) = (Level::default(), Level::default());
    let (mut per_room, mut per_carrier) = ((0.0f64, 0.0f64), 0.0f64);
    // InferRoom over the search's room types: (rooms, right).
    let wide: Vec<&str> = godhs_search::DEFAULT_ROOM_TYPES.to_vec();
    let mut infer_wide = (0usize, 0usize);
    let (mut room_by, mut carrier_by, mut target_by, mut carrier_target_by) =
        (Breakdown::new(), Breakdown::new(), Breakdown::new(), Breakdown::new());
    let mut queries = 0usize;
    let t0 = Instant::now();
    let (mut item_types, mut carrier_types) = (BTreeSet::new(), BTreeSet::new());
    for s in scenes {
        let l = s.layout();
        let t = s.ground_truth();
        let types: BTreeSet<String> = t.room_types.values().cloned().collect();
        let types: Vec<String> = types.into_iter().collect();
        // The house's rooms as the search passes them: (room id, its type).
        let rooms_here: Vec<(String, String)> = l
            .rooms
            .iter()
            .filter_map(|r| t.room_types.get(&r.id).map(|ty| (r.id.to_string(), ty.clone())))
            .collect();
        let type_of: BTreeMap<&str, &str> =
            rooms_here.iter().map(|(id, ty)| (id.as_str(), ty.as_str())).collect();
        let rooms_of_type = counts(&rooms_here);
        for c in &l.carriers {
            carrier_types.insert(c.label.clone());
        }
        // InferRoom from the carrier labels of each room.
        let all_types: Vec<&str> = ["Kitchen", "LivingRoom", "Bedroom", "Bathroom"].to_vec();
        for r in &l.rooms {
            let labels: Vec<&str> = l.carriers_in(&r.id).map(|c| c.label.as_str()).collect();
            if labels.is_empty() {
                continue;
            }
            let d = reasoner.infer_room(&labels, &all_types)?;
            queries += 1;
            let truth = &t.room_types[&r.id];
            let order: Vec<String> = d.order().to_vec();
            let fr = freq_rank(
                &all_types.iter().map(|s| (*s).to_owned()).collect::<Vec<_>>(),
                &room_freq,
                truth,
            );
            infer.add(rank_of(&order, truth), all_types.len(), fr);
            // The same over the search's default choice of room types.
            let d = reasoner.infer_room(&labels, &wide)?;
            queries += 1;
            let hit = d.order().first().is_some_and(|t| {
                godhs_reason::normalize_label(t) == godhs_reason::normalize_label(truth)
            });
            infer_wide.0 += 1;
            infer_wide.1 += usize::from(hit);
        }
        for item in t.items.iter().filter(|i| !is_fixture(&i.label)) {
            item_types.insert(item.label.clone());
            let Some(c) = l.carrier(&item.carrier) else { continue };
            let true_type = &t.room_types[&c.room];
            if types.len() > 1 {
                let d = reasoner.sort_rooms(&item.label, &rooms_here)?;
                queries += 1;
                let order = types_by_mass(&d, &type_of);
                let (r, fr) =
                    (rank_of(&order, true_type), freq_rank(&types, &room_freq, true_type));
                room.add(r, types.len(), fr);
                let pr =
                    freq_count_rank(&types, &room_freq, &room_count, &rooms_of_type, true_type);
                per_room.0 += f64::from(pr == 0);
                per_room.1 += 1.0 / (pr + 1) as f64;
                let once: Vec<(String, String)> =
                    types.iter().map(|ty| (ty.clone(), ty.clone())).collect();
                let d = reasoner.sort_rooms(&item.label, &once)?;
                queries += 1;
                by_type.add(rank_of(d.order(), true_type), types.len(), fr);
                tally(&mut room_by, true_type, r, fr);
                tally(&mut target_by, &format!("{} in {true_type}", item.label), r, fr);
            }
            // The room's carriers as the search passes them: (carrier id, label).
            let here: Vec<(String, String)> =
                l.carriers_in(&c.room).map(|x| (x.id.to_string(), x.label.clone())).collect();
            let type_of_c: BTreeMap<&str, &str> =
                here.iter().map(|(id, ty)| (id.as_str(), ty.as_str())).collect();
            let mut labels: Vec<String> = here.iter().map(|(_, x)| x.clone()).collect();
            labels.sort();
            labels.dedup();
            if labels.len() > 1 {
                let cands: Vec<(String, String)> =
                    labels.iter().map(|x| (x.clone(), x.clone())).collect();
                let d = reasoner.sort_carriers(&item.label, true_type, &here)?;
                queries += 1;
                let order = types_by_mass(&d, &type_of_c);
                let (r, fr) =
                    (rank_of(&order, &c.label), freq_rank(&labels, &carrier_freq, &c.label));
                carrier.add(r, labels.len(), fr);
                let pr = freq_count_rank(
                    &labels,
                    &carrier_freq,
                    &carrier_count,
                    &counts(&here),
                    &c.label,
                );
                per_carrier += 1.0 / (pr + 1) as f64;
                let d = reasoner.sort_carriers(&item.label, true_type, &cands)?;
                queries += 1;
                carrier_once.add(rank_of(d.order(), &c.label), labels.len(), fr);
                tally(&mut carrier_by, &c.label, r, fr);
                tally(
                    &mut carrier_target_by,
                    &format!("{} on {} in {true_type}", item.label, c.label),
                    r,
                    fr,
                );
            }
            let feats: Vec<godhs_scene::Feature> = c.features.iter().collect();
            if feats.len() > 1 {
                let d = reasoner.reason_features(&item.label, &c.label, &feats)?;
                queries += 1;
                let order: Vec<String> = d.order().to_vec();
                feature.add(
                    rank_of(&order, item.feature.as_str()),
                    feats.len(),
                    usize::from(item.feature != godhs_scene::Feature::Top),
                );
            }
        }
    }
    let per_query_us = t0.elapsed().as_secs_f64() * 1e6 / queries.max(1) as f64;
    let k = Knowledge::get();
    let unresolved: Vec<&String> = item_types.iter().filter(|t| !k.knows_object(t)).collect();
    let known_items = item_types.len() - unresolved.len();
    let known_carriers = carrier_types.iter().filter(|t| k.knows_receptacle(t)).count();
    let vocab_items = known_items as f64 / item_types.len().max(1) as f64;
    let vocab_carriers = known_carriers as f64 / carrier_types.len().max(1) as f64;
    let wide_accuracy = infer_wide.1 as f64 / infer_wide.0.max(1) as f64;
    let summary = json!({
        "houses": scenes.len(),
        "reasoner": reasoner.name(),
        "room": {"n": room.n, "top1": room.mean(room.top1), "mrr": room.mean(room.rr), "uniform_top1": room.mean(room.uni_top1), "uniform_mrr": room.mean(room.uni_rr), "frequency_top1": room.mean(room.freq_top1), "frequency_mrr": room.mean(room.freq_rr), "frequency_per_room_top1": room.mean(per_room.0), "frequency_per_room_mrr": room.mean(per_room.1), "types_asked_once_top1": by_type.mean(by_type.top1), "types_asked_once_mrr": by_type.mean(by_type.rr)},
        "carrier": {"n": carrier.n, "top1": carrier.mean(carrier.top1), "mrr": carrier.mean(carrier.rr), "uniform_mrr": carrier.mean(carrier.uni_rr), "frequency_mrr": carrier.mean(carrier.freq_rr), "frequency_per_carrier_mrr": carrier.mean(per_carrier), "types_asked_once_mrr": carrier_once.mean(carrier_once.rr)},
        "feature": {"n": feature.n, "top1": feature.mean(feature.top1), "uniform_top1": feature.mean(feature.uni_top1), "frequency_top1": feature.mean(feature.freq_top1)},
        "infer_room": {"n": infer.n, "accuracy": infer.mean(infer.top1), "uniform": infer.mean(infer.uni_top1), "frequency": infer.mean(infer.freq_top1), "accuracy_search_types": wide_accuracy, "search_types": wide.len()},
        "vocabulary": {"item_types": item_types.len(), "item_share": vocab_items, "carrier_types": carrier_types.len(), "carrier_share": vocab_carriers, "unresolved_item_types": unresolved},
        "microseconds_per_query": per_query_us,
    });
    let f = |x: f64| format!("{x:.3}");
    let rows = vec![
        vec![
            "room top-1".into(),
            f(room.mean(room.top1)),
            f(room.mean(room.uni_top1)),
            f(room.mean(room.freq_top1)),
            f(room.mean(per_room.0)),
            room.n.to_string(),
        ],
        vec![
            "room MRR".into(),
            f(room.mean(room.rr)),
            f(room.mean(room.uni_rr)),
            f(room.mean(room.freq_rr)),
            f(room.mean(per_room.1)),
            room.n.to_string(),
        ],
        vec![
            "room top-1, types asked once".into(),
            f(by_type.mean(by_type.top1)),
            f(by_type.mean(by_type.uni_top1)),
            f(by_type.mean(by_type.freq_top1)),
            "-".into(),
            by_type.n.to_string(),
        ],
        vec![
            "room MRR, types asked once".into(),
            f(by_type.mean(by_type.rr)),
            f(by_type.mean(by_type.uni_rr)),
            f(by_type.mean(by_type.freq_rr)),
            "-".into(),
            by_type.n.to_string(),
        ],
        vec![
            "carrier MRR".into(),
            f(carrier.mean(carrier.rr)),
            f(carrier.mean(carrier.uni_rr)),
            f(carrier.mean(carrier.freq_rr)),
            f(carrier.mean(per_carrier)),
            carrier.n.to_string(),
        ],
        vec![
            "carrier MRR, types asked once".into(),
            f(carrier_once.mean(carrier_once.rr)),
            f(carrier_once.mean(carrier_once.uni_rr)),
            f(carrier_once.mean(carrier_once.freq_rr)),
            "-".into(),
            carrier_once.n.to_string(),
        ],
        vec![
            "feature top-1".into(),
            f(feature.mean(feature.top1)),
            f(feature.mean(feature.uni_top1)),
            f(feature.mean(feature.freq_top1)),
            "-".into(),
            feature.n.to_string(),
        ],
        vec![
            "InferRoom accuracy".into(),
            f(infer.mean(infer.top1)),
            f(infer.mean(infer.uni_top1)),
            f(infer.mean(infer.freq_top1)),
            "-".into(),
            infer.n.to_string(),
        ],
        vec![
            "InferRoom, 10 types".into(),
            f(wide_accuracy),
            f(1.0 / wide.len() as f64),
            "-".into(),
            "-".into(),
            infer_wide.0.to_string(),
        ],
    ];
    Ok(ReasonerEval {
        summary,
        houses: scenes.len(),
        reasoner: reasoner.name().to_owned(),
        rows,
        known_items,
        item_types: item_types.len(),
        known_carriers,
        carrier_types: carrier_types.len(),
        vocab_items,
        vocab_carriers,
        unresolved: unresolved.into_iter().cloned().collect(),
        per_query_us,
        breakdowns: [room_by, target_by, carrier_by, carrier_target_by],
    })
}

impl ReasonerEval {
    /// The text report; `breakdown` adds, per level, the true types (and targets) where the
    /// reasoner loses most to the frequency baseline.
    pub fn text(&self, breakdown: bool) -> String {
        let mut out = format!("reasoner {} on {} houses\n\n", self.reasoner, self.houses);
        out.push_str(&table(
            &["LEVEL", "REASONER", "UNIFORM", "FREQUENCY", "FREQ. x COUNT", "N"],
            &self.rows,
        ));
        out.push_str(&format!(
            "\nvocabulary: {}/{} item types ({:.1}%), {}/{} carrier types ({:.1}%) resolve\n",
            self.known_items,
            self.item_types,
            100.0 * self.vocab_items,
            self.known_carriers,
            self.carrier_types,
            100.0 * self.vocab_carriers
        ));
        if !self.unresolved.is_empty() {
            out.push_str(&format!(
                "unresolved item types (uninformed answers): {}\n",
                self.unresolved.join(", ")
            ));
        }
        out.push_str(&format!(
            "time: {:.1} us per query (this build, all levels)\n",
            self.per_query_us
        ));
        if breakdown {
            let [room_by, target_by, carrier_by, carrier_target_by] = &self.breakdowns;
            for (title, key, b) in [
                ("room level", "TRUE ROOM TYPE", room_by),
                ("room level by target", "TARGET IN ITS TRUE ROOM TYPE", target_by),
                ("carrier level", "TRUE CARRIER TYPE", carrier_by),
                (
                    "carrier level by target",
                    "TARGET ON ITS TRUE CARRIER IN ITS ROOM TYPE",
                    carrier_target_by,
                ),
            ] {
                out.push_str(&format!("\n{title}, largest losses to the frequency baseline:\n"));
                out.push_str(&table(&[key, "N", "REASONER MRR", "FREQUENCY MRR"], &worst(b, 25)));
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use godhs_reason::EmbeddedReasoner;

    fn rooms(list: &[(&str, &str)]) -> Vec<(String, String)> {
        list.iter().map(|(a, b)| ((*a).to_owned(), (*b).to_owned())).collect()
    }

    #[test]
    fn three_bedrooms_together_outweigh_one_living_room() {
        // A book: each bedroom less likely than the living room, the three together more.
        let here =
            rooms(&[("a", "bedroom"), ("b", "bedroom"), ("c", "bedroom"), ("k", "living room")]);
        let d = EmbeddedReasoner.sort_rooms("book", &here).unwrap();
        assert_eq!(d.first(), Some("k"));
        let type_of: BTreeMap<&str, &str> =
            here.iter().map(|(id, ty)| (id.as_str(), ty.as_str())).collect();
        assert_eq!(types_by_mass(&d, &type_of), vec!["bedroom", "living room"]);
        let once = EmbeddedReasoner
            .sort_rooms("book", &rooms(&[("bedroom", "bedroom"), ("living room", "living room")]))
            .unwrap();
        assert_eq!(once.first(), Some("living room"));
    }

    #[test]
    fn without_probabilities_types_follow_their_first_room() {
        let here = rooms(&[("a", "bedroom"), ("k", "kitchen"), ("b", "bedroom")]);
        let d = godhs_reason::OrderReasoner.sort_rooms("book", &here).unwrap();
        assert!(d.probabilities().is_none());
        let type_of: BTreeMap<&str, &str> =
            here.iter().map(|(id, ty)| (id.as_str(), ty.as_str())).collect();
        assert_eq!(types_by_mass(&d, &type_of), vec!["bedroom", "kitchen"]);
    }
}

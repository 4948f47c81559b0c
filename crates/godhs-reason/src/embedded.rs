//! The embedded offline reasoner: commonsense from human annotations, in-process, in
//! microseconds, with probabilities.
//!
//! Knowledge: the tables in `crates/godhs-reason/knowledge/` (compiled in), derived by
//! `scripts/build-knowledge.py` from Housekeep, BEHAVIOR BDDL and TidyBot (all MIT; never from
//! ProcTHOR or iTHOR, which are what it is scored on).
//!
//! Vocabulary: a label is normalised to plain words ([`crate::clean::normalize_label`]) and
//! loses its instance numbers (`chair-diningtable-6` is a `chair diningtable`); then, in order,
//! the phrase, its singular, the words written as one (`basket ball`), our synonym table
//! ([`LABEL_SYNONYMS`]), the WordNet-hypernym lexicon, what comes before "for" (`pan for
//! cooking`), and the same for its head noun are tried until one names a concept the table at
//! hand knows. The lexicon also maps labels with no annotated ancestor to pooled concepts (the
//! mean of the annotated objects of their kind; `knowledge/README.md`). A label that resolves to
//! nothing gets an uninformed answer, flagged in the provenance.
//!
//! Probabilities (each argsorted for the ranking, ties in input order):
//! - P(room type | target): the table's distribution, the shares of room types the house lacks
//!   passed on to the types that take over their role ([`ROOM_AFFINITY`]), plus 0.02 times the
//!   room prior plus 0.002, renormalised over the candidates (eq. 2).
//! - P(room type | observed objects) (eq. 1): every object votes with its posterior over the
//!   candidate rooms (likelihoods from the room inventories, add-0.5 smoothing, uniform prior),
//!   weighted by one minus the normalised entropy of that posterior; votes summed and
//!   renormalised.
//! - P(carrier | target, room): [`PRIOR_SHARE`] of the receptacle prior beside P(receptacle |
//!   target), each renormalised over the kinds of receptacle present; the prior, in a room of a
//!   known type, is [`ROOM_SHARE`] of P(receptacle | room) and the rest P(receptacle), elsewhere
//!   P(receptacle). Candidates of the same kind share its score within a room (six chairs share
//!   the chair's); a house-wide ranking ([`HOUSE`]) does not share. Carriers that resolve to no
//!   receptacle get 0.002 (eq. 3).
//! - ClassifyCarrier keeps the carriers scoring at least [`CLASSIFY_KEEP`] of the best;
//!   ReasonFeatures the features scoring at least [`FEATURES_KEEP`] of the best.
//! - P(feature | carrier): the receptacle's feature counts plus 0.5 each, over the carrier's
//!   features; an unknown carrier gets [`FEATURE_PRIOR`].
//!
//! The constants were chosen on the ProcTHOR train houses, each doc naming the figure; the
//! alternatives tried and their measurements are in `docs/experiments/embedded-reasoner.md`.

use std::collections::BTreeMap;
use std::sync::LazyLock;

use godhs_scene::Feature;

use crate::clean::{normalize_label, Prepared};
use crate::decision::{Decision, Provenance};
use crate::query::QueryKind;
use crate::reasoner::{ReasonError, Reasoner};

const OBJECT_ROOM: &str = include_str!("../knowledge/object_room.tsv");
const OBJECT_RECEPTACLE: &str = include_str!("../knowledge/object_receptacle.tsv");
const RECEPTACLE_FEATURE: &str = include_str!("../knowledge/receptacle_feature.tsv");
const ROOM_INVENTORY: &str = include_str!("../knowledge/room_inventory.tsv");
const ROOM_RECEPTACLE: &str = include_str!("../knowledge/room_receptacle.tsv");
const LEXICON: &str = include_str!("../knowledge/lexicon.tsv");

/// The sources mark of a pooled concept's rows (see `knowledge/README.md`).
const POOLED: &str = "wordnet-pool";

/// ClassifyCarrier keeps the carriers scoring at least this share of the best. Tuned on ProcTHOR
/// train by GODHS's OSR in `godhs bench search`: the first 40 houses chose it (0.1 33.5%, 0.05
/// 30.7%, 0.02 30.9%, 0.01 30.4%), the 100 houses re-checked it (per episode against 0.05: 0.025
/// +0.47 [+0.36, +0.59], 0.1 +0.29 [-0.16, +0.81]).
pub const CLASSIFY_KEEP: f64 = 0.05;
/// P(carrier | target, room): the share of the receptacle prior beside P(receptacle | target),
/// both renormalised over the kinds of receptacle present. Tuned on the 100 ProcTHOR train houses
/// by GODHS's OSR per episode against the rule before the renormalisation: 0.5 -0.61 [-0.88,
/// -0.35], 0.35 -0.39, 0.65 -0.41.
pub const PRIOR_SHARE: f64 = 0.5;
/// The receptacle prior in a room of known type: this share of P(receptacle | room), the rest
/// of P(receptacle). Tuned on the 100 ProcTHOR train houses by GODHS's OSR (before the
/// renormalisation): 22.8%, 22.4%, 22.3% at 0.5, 0.65, 0.8.
pub const ROOM_SHARE: f64 = 0.8;
/// The room type of a house-wide carrier query (the flat strategy, godhs-plus's prior).
pub const HOUSE: &str = "house";
/// Where things lie on a carrier the tables do not know, by feature: top 0.5, inside 0.3, bottom
/// 0.15, sides 0.05 (a common-sense split, not fitted: most things are put on top of furniture,
/// then in it; few under it, fewer on its sides). The one feature prior: ReasonFeatures of the
/// embedded reasoner falls back to it, and godhs-plus splits a carrier's mass by it until
/// ReasonFeatures is asked.
pub const FEATURE_PRIOR: [(Feature, f64); 4] =
    [(Feature::Top, 0.5), (Feature::Inside, 0.3), (Feature::Bottom, 0.15), (Feature::Sides, 0.05)];

/// The prior share of `feature` ([`FEATURE_PRIOR`]).
pub fn feature_prior(feature: Feature) -> f64 {
    FEATURE_PRIOR.iter().find(|(f, _)| *f == feature).map_or(0.0, |x| x.1)
}

/// ReasonFeatures keeps the features scoring at least this share of the best. Tuned on the first
/// 40 ProcTHOR train houses by GODHS's OSR (0.5 30.7%, 0.25 31.7%, every feature 35.0%).
pub const FEATURES_KEEP: f64 = 0.5;

/// Our own synonyms for common household words, mapped to the sources' names: vocabulary, each
/// entry justified by meaning alone. An entry names the same thing (`refrigerator` is a fridge,
/// `dresser` a chest of drawers, spellings and compounds such as `countertop`), or maps a word to
/// the sources' name for the kind of thing it is (a mug is a cup, a nightstand a small cabinet, a
/// rubber duck a toy animal), or a general word to the one narrower name the sources know it by
/// (a sandwich to their club sandwich). Words were added where a label was not understood, never
/// because a mapping scored better, and an entry that names a different thing (a garbage bag as
/// a trash can) does not belong here.
pub const LABEL_SYNONYMS: &[(&str, &str)] = &[
    ("refrigerator", "fridge"),
    ("counter top", "counter"),
    ("countertop", "counter"),
    ("kitchen counter", "counter"),
    ("couch", "sofa"),
    ("armchair", "sofa chair"),
    ("arm chair", "sofa chair"),
    ("dining table", "table"),
    ("diningtable", "table"),
    ("coffeetable", "table"),
    ("coffee table", "table"),
    ("sidetable", "table"),
    ("desk with chair", "table"),
    ("tvstand", "console table"),
    ("sink with faucet", "sink"),
    ("kitchen table", "table"),
    ("side table", "table"),
    ("end table", "table"),
    ("study table", "table"),
    ("desk", "table"),
    ("console table", "console table"),
    ("nightstand", "bottom cabinet"),
    ("night stand", "bottom cabinet"),
    ("bed table", "bottom cabinet"),
    ("dresser", "chest"),
    ("dressing table", "chest"),
    ("bureau", "chest"),
    ("commode", "chest"),
    ("wardrobe", "closet"),
    ("tv stand", "console table"),
    ("tv shelf", "console table"),
    ("shelving unit", "shelf"),
    ("bookcase", "shelf"),
    ("bookshelf", "shelf"),
    ("cupboard", "top cabinet"),
    ("kitchen cabinet", "bottom cabinet"),
    ("filing cabinet", "bottom cabinet"),
    ("file cabinet", "bottom cabinet"),
    ("garbage can", "trash can"),
    ("bin", "trash can"),
    ("tv", "television"),
    ("cell phone", "smartphone"),
    ("cellphone", "smartphone"),
    ("mobile phone", "smartphone"),
    ("phone", "smartphone"),
    ("cellular telephone", "smartphone"),
    ("eyeglass", "eyeglasses"),
    ("glasses", "eyeglasses"),
    ("headset", "headphones"),
    ("earphone", "headphones"),
    ("earbuds", "headphones"),
    // "tube of toothpaste" is known from one BDDL chore (packing in a bedroom): its kind speaks
    // for toothpaste better than that single observation.
    ("toothpaste", "toiletry"),
    ("perfume", "bottle of perfume"),
    ("computer mouse", "mouse"),
    ("mouse computer equipment", "mouse"),
    ("router computer equipment", "router"),
    ("cap headwear", "baseball cap"),
    ("cap", "baseball cap"),
    ("block", "toy block"),
    ("football american", "football"),
    ("american football", "football"),
    ("robot", "toy robot"),
    ("sandwich", "club sandwich"),
    ("soup", "bottle of soup"),
    ("remote", "remote control"),
    ("house plant", "pot plant"),
    ("houseplant", "pot plant"),
    ("plant", "pot plant"),
    ("mug", "cup"),
    ("dish sponge", "sponge"),
    ("toilet paper", "toilet tissue"),
    ("paper towel roll", "paper towel"),
    ("soap bottle", "soap dispenser"),
    ("soap", "bar soap"),
    ("soap bar", "bar soap"),
    ("rubber duck", "toy animal"),
    ("spray bottle", "spray bottle"),
    ("key chain", "key"),
    ("keychain", "key"),
    ("credit card", "credit card"),
    ("alarm clock", "alarm clock"),
    ("basket ball", "basketball"),
    ("tennis racket", "tennis racket"),
    ("teddy bear", "teddy bear"),
    ("wine bottle", "wine bottle"),
    ("salt shaker", "salt shaker"),
    ("pepper shaker", "pepper shaker"),
    ("butter knife", "table knife"),
    ("desk lamp", "lamp"),
    ("floor lamp", "lamp"),
    ("laundry hamper", "hamper"),
    ("washing machine", "washer"),
    ("clothes dryer", "dryer"),
    ("toilet", "toilet"),
    ("bathtub", "bathtub"),
    ("bath tub", "bathtub"),
    ("sink", "sink"),
    ("stove burner", "stove"),
    ("stove", "stove"),
    ("living", "living room"),
];

/// Room-type names mapped to the tables' room names.
pub const ROOM_SYNONYMS: &[(&str, &str)] = &[
    ("livingroom", "living room"),
    ("living room", "living room"),
    ("lounge", "living room"),
    ("restroom", "bathroom"),
    ("toilet", "bathroom"),
    ("washroom", "bathroom"),
    ("office", "study"),
    ("study room", "study"),
    ("studyroom", "study"),
    ("home office", "study"),
    ("hallway", "corridor"),
    ("hall", "corridor"),
    ("dining", "dining room"),
    ("diningroom", "dining room"),
];

/// Where a room type's share goes when the house has no room of that type: the rooms that
/// usually take over its role in a home (our own commonsense, never read from a benchmark). A
/// pencil that people keep in a study is, in a house without one, in a bedroom or the living
/// room. Shares are split equally over the listed types the house has; types not listed here
/// (garages, storage rooms, shops, laboratories) pass nothing on. Written down before measuring,
/// with one entry removed after the search benchmark on the ProcTHOR train houses (never val):
/// `closet -> bedroom` raised room top-1 of `godhs reasoner eval` (train 0.490 -> 0.528) but made
/// GODHS search worse (train OSR 28.8% -> 29.5%): Housekeep's closets are storage rooms, and
/// their share (sponges, medicine, cleaning things) sent the robot to bedrooms. Dropping the
/// study and child's-room entries made both worse (train top-1 0.436, OSR 29.4%).
pub const ROOM_AFFINITY: &[(&str, &[&str])] = &[
    ("childs room", &["bedroom"]),
    ("study", &["bedroom", "living room"]),
    ("playroom", &["living room", "bedroom"]),
    ("dining room", &["kitchen", "living room"]),
    ("pantry room", &["kitchen"]),
    ("utility room", &["kitchen", "bathroom"]),
    ("corridor", &["living room"]),
    ("bar", &["kitchen", "living room"]),
    ("break room", &["kitchen", "living room"]),
    ("spa", &["bathroom"]),
    ("sauna", &["bathroom"]),
    ("hammam", &["bathroom"]),
    ("locker room", &["bathroom"]),
];

/// The compiled tables.
pub struct Knowledge {
    object_room: BTreeMap<String, BTreeMap<String, f64>>,
    room_prior: BTreeMap<String, f64>,
    object_recep: BTreeMap<String, BTreeMap<String, f64>>,
    recep_prior: BTreeMap<String, f64>,
    room_recep: BTreeMap<String, BTreeMap<String, f64>>,
    recep_feature: BTreeMap<String, BTreeMap<String, f64>>,
    inventory: BTreeMap<String, BTreeMap<String, f64>>,
    inventory_total: BTreeMap<String, f64>,
    inventory_vocab: usize,
    inventory_index: BTreeMap<String, ()>,
    lexicon: BTreeMap<String, String>,
}

fn rows(text: &str) -> impl Iterator<Item = Vec<&str>> {
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| l.split('\t').collect())
}

fn table3(text: &str) -> BTreeMap<String, BTreeMap<String, f64>> {
    let mut m: BTreeMap<String, BTreeMap<String, f64>> = BTreeMap::new();
    for r in rows(text) {
        if r.len() >= 3 {
            if let Ok(w) = r[2].parse::<f64>() {
                *m.entry(r[0].to_owned()).or_default().entry(r[1].to_owned()).or_default() += w;
            }
        }
    }
    m
}

impl Knowledge {
    fn load() -> Self {
        let object_room = table3(OBJECT_ROOM);
        let object_recep = table3(OBJECT_RECEPTACLE);
        // The priors average the annotated objects; pooled concepts (means of annotated
        // relatives, marked `wordnet-pool`) would count their members twice.
        let pooled = |text: &'static str| -> std::collections::BTreeSet<&'static str> {
            rows(text).filter(|r| r.get(3) == Some(&POOLED)).map(|r| r[0]).collect()
        };
        let (pooled_room, pooled_recep) = (pooled(OBJECT_ROOM), pooled(OBJECT_RECEPTACLE));
        let annotated_room: Vec<&BTreeMap<String, f64>> = object_room
            .iter()
            .filter(|(o, _)| !pooled_room.contains(o.as_str()))
            .map(|(_, d)| d)
            .collect();
        let mut room_prior: BTreeMap<String, f64> = BTreeMap::new();
        for dist in &annotated_room {
            for (r, p) in *dist {
                *room_prior.entry(r.clone()).or_default() += p / annotated_room.len() as f64;
            }
        }
        let mut recep_prior: BTreeMap<String, f64> = BTreeMap::new();
        for (_, dist) in object_recep.iter().filter(|(o, _)| !pooled_recep.contains(o.as_str())) {
            for (r, p) in dist {
                *recep_prior.entry(r.clone()).or_default() += p;
            }
        }
        let total: f64 = recep_prior.values().sum::<f64>().max(1e-9);
        for v in recep_prior.values_mut() {
            *v /= total;
        }
        let inventory = table3(ROOM_INVENTORY);
        let inventory_total =
            inventory.iter().map(|(r, m)| (r.clone(), m.values().sum())).collect();
        let mut vocab: Vec<&String> = inventory.values().flat_map(|m| m.keys()).collect();
        vocab.sort();
        vocab.dedup();
        let inventory_vocab = vocab.len();
        let inventory_index = vocab.iter().map(|k| ((*k).clone(), ())).collect();
        let lexicon = rows(LEXICON)
            .filter(|r| r.len() >= 2)
            .map(|r| (r[0].to_owned(), r[1].to_owned()))
            .collect();
        Self {
            object_room,
            room_prior,
            object_recep,
            recep_prior,
            room_recep: table3(ROOM_RECEPTACLE),
            recep_feature: table3(RECEPTACLE_FEATURE),
            inventory,
            inventory_total,
            inventory_vocab,
            inventory_index,
            lexicon,
        }
    }

    /// Whether an object label resolves to a concept with room or receptacle knowledge.
    pub fn knows_object(&self, label: &str) -> bool {
        resolve_concept(label, &self.object_room, self).is_some()
            || resolve_concept(label, &self.object_recep, self).is_some()
    }

    /// How an object label resolves: the concept its room knowledge comes from and how it was
    /// reached (`exact`, `singular`, `compound`, `synonym`, `hypernym`, `head noun`), then the
    /// same for its receptacle knowledge; `None` where it resolves to nothing (uninformed).
    #[allow(clippy::type_complexity)]
    pub fn explain_object(
        &self,
        label: &str,
    ) -> (Option<(&str, &'static str)>, Option<(&str, &'static str)>) {
        (
            resolve_concept(label, &self.object_room, self),
            resolve_concept(label, &self.object_recep, self),
        )
    }

    /// Whether a carrier label resolves to a known receptacle.
    pub fn knows_receptacle(&self, label: &str) -> bool {
        resolve_concept(label, &self.recep_prior, self).is_some()
    }

    /// The shared, compiled-in knowledge.
    pub fn get() -> &'static Knowledge {
        static K: LazyLock<Knowledge> = LazyLock::new(Knowledge::load);
        &K
    }
}

/// A plural's singular (`boxes` -> `box`, `berries` -> `berry`); the one rule, shared with the
/// request reading.
pub(crate) fn singular(w: &str) -> String {
    if let Some(s) = w.strip_suffix("ies") {
        format!("{s}y")
    } else if w.ends_with("ches")
        || w.ends_with("shes")
        || w.ends_with("xes")
        || w.ends_with("sses")
    {
        w[..w.len() - 2].to_owned()
    } else if let Some(s) = w.strip_suffix('s').filter(|s| !s.ends_with('s') && s.len() > 2) {
        s.to_owned()
    } else {
        w.to_owned()
    }
}

/// How a label was resolved.
pub fn resolve_concept<'a, V>(
    label: &str,
    table: &'a BTreeMap<String, V>,
    k: &Knowledge,
) -> Option<(&'a str, &'static str)> {
    // Numbers name instances ("chair-diningtable-6"), not kinds.
    let words = normalize_label(label)?
        .split(' ')
        .filter(|w| !w.chars().all(|c| c.is_ascii_digit()))
        .collect::<Vec<_>>()
        .join(" ");
    if words.is_empty() {
        return None;
    }
    let try_phrase = |p: &str| -> Option<(&'a str, &'static str)> {
        let s = singular(p);
        let mut cands: Vec<(String, &'static str)> =
            vec![(p.to_owned(), "exact"), (s.clone(), "singular")];
        // "basket ball", "tooth brush": split from CamelCase, written as one word.
        if p.contains(' ') {
            cands.push((singular(&p.replace(' ', "")), "compound"));
        }
        for (from, to) in LABEL_SYNONYMS {
            if *from == p || *from == s {
                cands.push(((*to).to_owned(), "synonym"));
            }
        }
        if let Some(c) = k.lexicon.get(p).or_else(|| k.lexicon.get(&s)) {
            cands.push((c.clone(), "hypernym"));
        }
        cands
            .into_iter()
            .find_map(|(c, via)| table.get_key_value(&c).map(|(key, _)| (key.as_str(), via)))
    };
    if let Some(r) = try_phrase(&words) {
        return Some(r);
    }
    // "pan for cooking", "rack for shoes": the thing is what comes before "for".
    if let Some((thing, _)) = words.split_once(" for ").filter(|(t, _)| !t.is_empty()) {
        if let Some((c, _)) = resolve_concept(thing, table, k) {
            return Some((c, "head noun"));
        }
    }
    let ws: Vec<&str> = words.split(' ').collect();
    for n in (1..ws.len()).rev() {
        let tail = ws[ws.len() - n..].join(" ");
        if let Some((c, _)) = try_phrase(&tail) {
            return Some((c, "head noun"));
        }
    }
    None
}

/// A target's distribution in `table`: its concept's own, or for a category without knowledge of
/// its own (fruit, [`crate::category_members`]) and for alternatives ("mug or cup") the mean of
/// its members' distributions, each normalised first: every member weighs the same (no member
/// is known to be commoner than another; the tables hold no frequencies).
fn target_dist(
    target: &str,
    table: &BTreeMap<String, BTreeMap<String, f64>>,
    k: &Knowledge,
) -> Option<BTreeMap<String, f64>> {
    let parts: Vec<&str> = target.split(" or ").map(str::trim).filter(|p| !p.is_empty()).collect();
    // A concept of the tables' own is answered from them, without the request vocabulary (whose
    // load, tens of milliseconds once per process, a single-label search does not need).
    // (Exactly what follows would do: `category_members` is none for a concept with room knowledge.)
    if parts.len() <= 1 && k.object_room.contains_key(target) {
        return resolve_concept(target, table, k).map(|(t, _)| table[t].clone());
    }
    let members: Vec<String> = if parts.len() > 1 {
        parts.iter().map(|p| (*p).to_owned()).collect()
    } else if let Some(m) = crate::category_members(target) {
        m.to_vec()
    } else {
        return resolve_concept(target, table, k).map(|(t, _)| table[t].clone());
    };
    let dists: Vec<BTreeMap<String, f64>> = members
        .iter()
        .filter_map(|m| {
            if parts.len() > 1 && m != target {
                target_dist(m, table, k)
            } else {
                resolve_concept(m, table, k).map(|(t, _)| table[t].clone())
            }
        })
        .collect();
    if dists.is_empty() {
        return None;
    }
    let mut out: BTreeMap<String, f64> = BTreeMap::new();
    for d in &dists {
        let total: f64 = d.values().sum();
        if total > 0.0 {
            for (key, p) in d {
                *out.entry(key.clone()).or_default() += p / total / dists.len() as f64;
            }
        }
    }
    Some(out)
}

fn room_concept(label: &str) -> String {
    let w = normalize_label(label).unwrap_or_default();
    ROOM_SYNONYMS.iter().find(|(f, _)| *f == w).map_or(w, |(_, t)| (*t).to_owned())
}

/// A target's room distribution with the shares of room types the house lacks passed on to the
/// present types that take over their role ([`ROOM_AFFINITY`]).
fn passed_on(dist: &BTreeMap<String, f64>, present: &[String]) -> BTreeMap<String, f64> {
    let mut out: BTreeMap<String, f64> = BTreeMap::new();
    for (r, p) in dist {
        if present.contains(r) {
            *out.entry(r.clone()).or_default() += p;
            continue;
        }
        let Some((_, to)) = ROOM_AFFINITY.iter().find(|(f, _)| f == r) else { continue };
        let heirs: Vec<&&str> = to.iter().filter(|t| present.iter().any(|c| c == **t)).collect();
        for h in &heirs {
            *out.entry((**h).to_owned()).or_default() += p / heirs.len() as f64;
        }
    }
    out
}

/// The embedded reasoner.
#[derive(Debug, Clone, Copy, Default)]
pub struct EmbeddedReasoner;

fn argsort(scores: &[f64]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..scores.len()).collect();
    idx.sort_by(|&a, &b| scores[b].total_cmp(&scores[a]).then(a.cmp(&b)));
    idx
}

fn normalise(v: &mut [f64]) {
    let s: f64 = v.iter().sum();
    if s > 0.0 && s.is_finite() {
        for x in v.iter_mut() {
            *x /= s;
        }
    } else {
        let n = v.len().max(1) as f64;
        for x in v.iter_mut() {
            *x = 1.0 / n;
        }
    }
}

impl EmbeddedReasoner {
    /// Scores of each candidate of a query (probabilities), and whether nothing was known.
    pub fn scores(&self, p: &Prepared) -> (Vec<f64>, bool) {
        let k = Knowledge::get();
        let q = &p.query;
        let n = q.candidates.len();
        match q.kind {
            QueryKind::SortRooms => {
                let concepts: Vec<String> =
                    q.candidates.iter().map(|c| room_concept(&c.label)).collect();
                let prior = |r: &String| k.room_prior.get(r).copied().unwrap_or(0.0);
                let Some(own) = target_dist(&q.target, &k.object_room, k) else {
                    let mut s: Vec<f64> = concepts.iter().map(|r| prior(r) + 0.002).collect();
                    normalise(&mut s);
                    return (s, true);
                };
                let dist = passed_on(&own, &concepts);
                let mut s: Vec<f64> = concepts
                    .iter()
                    .map(|r| dist.get(r).copied().unwrap_or(0.0) + 0.02 * prior(r) + 0.002)
                    .collect();
                normalise(&mut s);
                (s, false)
            }
            QueryKind::InferRoom => {
                let objs: Vec<&str> = q
                    .context
                    .iter()
                    .filter_map(|o| resolve_concept(o, &k.inventory_index, k).map(|(c, _)| c))
                    .collect();
                let objs: Vec<String> = objs.into_iter().map(str::to_owned).collect();
                if objs.is_empty() {
                    return (vec![1.0 / n as f64; n], true);
                }
                // Each object votes with its own posterior over the candidate rooms (uniform
                // prior), weighted by how informative it is (one minus its normalised
                // entropy): a fridge speaks loudly for a kitchen, a painting hardly at all. A
                // sum of votes rather than a product of likelihoods (naive Bayes), so that one
                // object common elsewhere cannot outvote the rest.
                let v = k.inventory_vocab as f64;
                let like = |o: &str, c: &crate::query::Candidate| {
                    let r = room_concept(&c.label);
                    let inv = k.inventory.get(&r);
                    let total = k.inventory_total.get(&r).copied().unwrap_or(0.0);
                    (inv.and_then(|m| m.get(o)).copied().unwrap_or(0.0) + 0.5) / (total + 0.5 * v)
                };
                let mut s = vec![1e-9; n];
                let log_n = (n.max(2) as f64).ln();
                for o in &objs {
                    let mut post: Vec<f64> = q.candidates.iter().map(|c| like(o, c)).collect();
                    normalise(&mut post);
                    let h: f64 = post.iter().filter(|p| **p > 0.0).map(|p| -p * p.ln()).sum();
                    let w = (1.0 - h / log_n).max(0.0) + 1e-3;
                    for (x, p) in s.iter_mut().zip(&post) {
                        *x += w * p;
                    }
                }
                normalise(&mut s);
                (s, false)
            }
            QueryKind::ClassifyCarrier | QueryKind::SortCarriers => {
                let own = target_dist(&q.target, &k.object_recep, k);
                let target = own.as_ref();
                let concepts: Vec<Option<&str>> = q
                    .candidates
                    .iter()
                    .map(|c| resolve_concept(&c.label, &k.recep_prior, k).map(|(r, _)| r))
                    .collect();
                // The tables give P(receptacle | target) per kind of receptacle: the candidates
                // of one kind in a room (six chairs) share their kind's score instead of each
                // taking it. A house-wide ranking (room `house`) has no room to share within.
                let house_wide = q.context.first().is_some_and(|r| r == HOUSE);
                let in_room = q.context.first().and_then(|r| k.room_recep.get(&room_concept(r)));
                let mut of_kind: BTreeMap<&str, usize> = BTreeMap::new();
                for r in concepts.iter().flatten() {
                    *of_kind.entry(r).or_default() += 1;
                }
                // The receptacle prior of a kind: the room's share for it where the room type is
                // known, else how often it holds anything at all.
                let prior_of = |r: &str| match in_room {
                    Some(m) => {
                        ROOM_SHARE * m.get(r).copied().unwrap_or(0.0)
                            + (1.0 - ROOM_SHARE) * k.recep_prior[r]
                    }
                    None => k.recep_prior[r],
                };
                // Both terms are conditioned on the kinds the room has: each is renormalised
                // over them, so a vase whose counter is missing goes to the table the tables
                // name next, not to the bed the room prior favours.
                let prior_sum: f64 = of_kind.keys().map(|r| prior_of(r)).sum();
                let target_sum: f64 = target.map_or(0.0, |d| {
                    of_kind.keys().map(|r| d.get(*r).copied().unwrap_or(0.0)).sum()
                });
                let mut s: Vec<f64> = concepts
                    .iter()
                    .map(|concept| match concept {
                        Some(r) => {
                            let prior = if prior_sum > 0.0 { prior_of(r) / prior_sum } else { 0.0 };
                            let p = match target {
                                Some(d) if target_sum > 0.0 => {
                                    (1.0 - PRIOR_SHARE) * d.get(*r).copied().unwrap_or(0.0)
                                        / target_sum
                                        + PRIOR_SHARE * prior
                                }
                                _ => prior,
                            };
                            if house_wide {
                                p
                            } else {
                                p / of_kind.get(r).copied().unwrap_or(1) as f64
                            }
                        }
                        None => 0.002,
                    })
                    .collect();
                normalise(&mut s);
                (s, target.is_none())
            }
            // The readings are the embedded reading's own: every one is meant.
            QueryKind::ParseRequest => (vec![1.0 / n as f64; n], false),
            // A find is the target where its label is the target's own, one of its category's
            // members or below one in WordNet ([`crate::target_of_concept`]), or one of the
            // labels the query carries (`prepare_verify_target`) or below one.
            QueryKind::VerifyFind => {
                let seen = q.context.first().map(String::as_str).unwrap_or("");
                let given = crate::Target {
                    labels: q.context.iter().skip(1).cloned().collect(),
                    ..crate::target_of_concept(&q.target)
                };
                let yes = crate::target_of_concept(&q.target).matches(seen)
                    || (q.context.len() > 1 && given.matches(seen));
                let s = q
                    .candidates
                    .iter()
                    .map(|c| if (c.id == "yes") == yes { 0.99 } else { 0.01 })
                    .collect();
                (s, false)
            }
            QueryKind::ReasonFeatures => {
                let carrier = q.context.first().map(String::as_str).unwrap_or("");
                let counts =
                    resolve_concept(carrier, &k.recep_feature, k).map(|(r, _)| &k.recep_feature[r]);
                let mut s: Vec<f64> = q
                    .candidates
                    .iter()
                    .map(|c| match counts {
                        Some(m) => m.get(&c.id).copied().unwrap_or(0.0) + 0.5,
                        None => Feature::parse(&c.id).map_or(FEATURE_PRIOR[3].1, feature_prior),
                    })
                    .collect();
                normalise(&mut s);
                (s, counts.is_none())
            }
        }
    }
}

/// A decision from probabilities of the query's candidates (in candidate order): their argsort,
/// ties in input order; ClassifyCarrier keeps the candidates scoring at least [`CLASSIFY_KEEP`]
/// of the best and ReasonFeatures at least [`FEATURES_KEEP`]. Shared by every reasoner that
/// scores (the tables, the language-model scorer, their combination).
pub(crate) fn decide_from_scores(
    prepared: &Prepared,
    scores: &[f64],
    mut prov: Provenance,
) -> Decision {
    let mut order = argsort(scores);
    let keep = match prepared.query.kind {
        QueryKind::ClassifyCarrier => CLASSIFY_KEEP,
        QueryKind::ReasonFeatures => FEATURES_KEEP,
        _ => 0.0,
    };
    if keep > 0.0 {
        if let Some(&first) = order.first() {
            let best = scores[first];
            order.retain(|&i| scores[i] >= keep * best);
        }
    }
    let ids: Vec<String> = order.iter().map(|&i| prepared.query.candidates[i].id.clone()).collect();
    let probs: Vec<f64> = order.iter().map(|&i| scores[i]).collect();
    if !prepared.cleaning.dropped.is_empty() {
        prov.corrections.push(crate::decision::Correction::Cleaned {
            dropped: prepared.cleaning.dropped.clone(),
        });
    }
    Decision::from_ids(prepared, &ids, Some(probs), prov)
}

impl Reasoner for EmbeddedReasoner {
    fn name(&self) -> &str {
        "embedded"
    }

    fn decide(&self, prepared: &Prepared) -> Result<Decision, ReasonError> {
        if prepared.query.candidates.is_empty() {
            return Err(ReasonError::NoCandidates { kind: prepared.query.kind });
        }
        let (scores, uninformed) = self.scores(prepared);
        let mut prov = Provenance::local("embedded");
        prov.model = "commonsense-tables/v1".into();
        prov.uninformed = uninformed;
        Ok(decide_from_scores(prepared, &scores, prov))
    }
}

//! Requests in words (paper Fig. 2: the user names the target in natural language, the model
//! extracts the intent): "the orange", "something to eat", "a mug or a cup", "my keys and my
//! wallet" become one or more [`Target`]s, each a concept and the labels that count as finding it.
//!
//! The embedded reading ([`read_request`]), in order:
//! 1. *Checked*: at most [`MAX_REQUEST_CHARS`] characters; control characters become spaces;
//!    only letters, digits, spaces, apostrophes, hyphens and the separators below survive (a
//!    request cannot carry markup or instructions into a prompt as anything but plain words).
//! 2. *Split*: into targets at `and`, `,`, `;`, `&`, `plus`, `as well as`, `also`; a target into
//!    alternatives at `or` / `/` ("a mug or a cup" is one target with two labels).
//! 3. *Purposes*: "something to eat" / "to drink" / ... name a category ([`PURPOSES`], ours,
//!    each a WordNet category).
//! 4. *Stop words* ([`STOP_WORDS`]: determiners, possessives, politeness, verbs of asking) and
//!    possessive nouns ("mom's") are dropped.
//! 5. *Resolved*, each alternative: the phrase, its singular, the words written as one, then a
//!    typo within [`typo_budget`] edits of a known term (ties: the more frequent reading, then
//!    alphabetical), then its head noun, against the vocabulary: the embedded reasoner's
//!    concepts, its lexicon (WordNet lemmas, our synonyms) and its categories
//!    (`knowledge/category.tsv`: every household WordNet synset above at least two annotated
//!    objects, with those objects as members; built by `scripts/build-knowledge.py`).
//!
//! A target's labels: the term itself, and for a category its members (fruit: apple, banana,
//! orange, ...). A detection matches ([`Target::matches`]) when its label's comparable form
//! ([`crate::canonical`]) is one of the labels, or when the lexicon reaches, from the label, a
//! member through WordNet hypernyms (a "granny smith" is an apple, so it is fruit). The exact
//! form ([`Target::exact`]) matches only its own label, as `--target` always has.
//!
//! Every backend answers the request through the reasoner query ParseRequest
//! ([`crate::Reasoner::parse_request`]): its candidates are the readings found here, under ids
//! (`t1`, `t2`, ...), never the request's free text; a model selects the readings meant. A
//! model cannot add a label the vocabulary does not know, so whatever it answers stays within
//! the schema; a failed answer falls back to the embedded reading.

use std::collections::{BTreeMap, BTreeSet};
use std::sync::LazyLock;

use crate::clean::canonical;
use crate::embedded::singular;

const LEXICON: &str = include_str!("../knowledge/lexicon.tsv");
const CATEGORY: &str = include_str!("../knowledge/category.tsv");
const OBJECT_ROOM: &str = include_str!("../knowledge/object_room.tsv");

/// Longest request accepted, in characters (a sentence or two; a longer text is not a request).
pub const MAX_REQUEST_CHARS: usize = 500;

/// Most targets in one request.
pub const MAX_TARGETS: usize = 8;

/// Words that say nothing about what is wanted: articles and determiners, possessives,
/// politeness, verbs and adverbs of asking. Ours.
pub const STOP_WORDS: &[&str] = &[
    "a",
    "an",
    "the",
    "some",
    "any",
    "my",
    "your",
    "our",
    "his",
    "her",
    "their",
    "its",
    "this",
    "that",
    "these",
    "those",
    "one",
    "ones",
    "please",
    "pls",
    "kindly",
    "find",
    "fetch",
    "get",
    "bring",
    "grab",
    "locate",
    "search",
    "look",
    "looking",
    "for",
    "me",
    "us",
    "i",
    "we",
    "you",
    "can",
    "could",
    "would",
    "will",
    "need",
    "want",
    "where",
    "is",
    "are",
    "was",
    "were",
    "be",
    "it",
    "them",
    "there",
    "here",
    "go",
    "and",
    "or",
    "of",
    "again",
    "now",
    "thanks",
    "thank",
    "help",
    "see",
    "spot",
    "show",
    "tell",
    "little",
    "favourite",
    "favorite",
    "lost",
    "missing",
    "left",
    "put",
    "have",
    "has",
    "do",
    "did",
    "somewhere",
    "which",
    "what",
    "all",
    "every",
    "both",
    "pair",
    "two",
    "to",
    "in",
    "on",
    "at",
    "with",
    "from",
    "by",
    "kind",
    "sort",
    "type",
    "piece",
    "bit",
    "just",
    "only",
    "new",
    "old",
    "mine",
    "yours",
    "ours",
    "theirs",
    "hey",
    "hi",
    "robot",
    "something",
    "anything",
    "stuff",
    "thing",
    "things",
    "item",
    "items",
    "object",
    "objects",
];

/// "Something to eat": what a purpose names, each a WordNet category of `category.tsv`. Ours.
pub const PURPOSES: &[(&str, &str)] = &[
    ("to eat", "solid food"),
    ("to snack on", "solid food"),
    ("to drink", "beverage"),
    ("to read", "book"),
    ("to write with", "writing implement"),
    ("to write", "writing implement"),
    ("to play with", "toy"),
    ("to cook with", "kitchen utensil"),
    ("to cut with", "cutlery"),
    ("to eat with", "tableware"),
];

/// One thing asked for.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Target {
    /// The words of the request it came from ("my keys").
    pub phrase: String,
    /// The concept, given to the other queries ("key", "fruit", "mug or cup").
    pub concept: String,
    /// What counts as finding it, plain words, the concept's own first (for a head-noun reading,
    /// the words as said first).
    pub labels: Vec<String>,
    /// Whether a label is a category (fruit), not one kind of thing.
    pub category: bool,
    /// How it was read (`exact`, `singular`, `compound`, `typo`, `head noun`, `purpose`,
    /// `unknown`; `label` for the exact form).
    pub via: String,
    /// Whether finds of the lexicon's hyponyms count ([`Target::matches`]); off for the exact
    /// form.
    #[serde(default)]
    pub hyponyms: bool,
    /// Whether the vocabulary knows every alternative; an unknown one ("unicorn") is searched by
    /// its exact words, or not at all where the caller is strict.
    #[serde(default = "yes")]
    pub known: bool,
}

fn yes() -> bool {
    true
}

impl Target {
    /// The exact-label form of `--target`: only its own label counts, no hyponyms.
    pub fn exact(label: &str) -> Target {
        let label = label.trim().to_owned();
        Target {
            phrase: label.clone(),
            concept: label.clone(),
            labels: vec![label],
            category: false,
            via: "label".into(),
            hyponyms: false,
            known: true,
        }
    }

    /// Whether a detected label names this target (module docs).
    pub fn matches(&self, label: &str) -> bool {
        let c = canonical(label);
        if c.is_empty() {
            return false;
        }
        if self.labels.iter().any(|l| canonical(l) == c) {
            return true;
        }
        if !self.hyponyms {
            return false;
        }
        let v = Vocabulary::get();
        let words = crate::clean::normalize_label(label).unwrap_or_default();
        // Up the lexicon's WordNet hypernyms only: a synonym entry is not a kind.
        [words.clone(), singular(&words)]
            .iter()
            .any(|w| v.hypernym.get(w).is_some_and(|up| self.labels.iter().any(|l| l == up)))
    }

    /// A one-line reading: `fruit (category: apple, avocado, ... 23 labels)`.
    pub fn describe(&self) -> String {
        if self.labels.len() <= 1 {
            return self.concept.clone();
        }
        let shown: Vec<&str> = self.labels.iter().take(6).map(String::as_str).collect();
        let more = if self.labels.len() > 6 {
            format!(", ... {} labels", self.labels.len())
        } else {
            String::new()
        };
        let kind = if self.category { "category" } else { "any of" };
        format!("{} ({kind}: {}{more})", self.concept, shown.join(", "))
    }
}

/// Why a request could not be read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RequestError {
    /// Nothing but spaces.
    #[error("the request is empty: say what to look for, for example \"the orange\"")]
    Empty,
    /// Only words that say nothing about a thing.
    #[error("the request \"{0}\" names no object (only words such as \"the\", \"my\", \"please\"): say what to look for, for example \"my keys\"")]
    NoObject(String),
    /// Longer than [`MAX_REQUEST_CHARS`].
    #[error("the request is {0} characters long; at most {MAX_REQUEST_CHARS} are read: say what to look for in a sentence")]
    TooLong(usize),
}

/// How a request was read: the targets, and the phrases the vocabulary does not know.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct Reading {
    /// The request as checked (control characters gone).
    pub text: String,
    /// The targets, in the request's order.
    pub targets: Vec<Target>,
    /// Phrases that name nothing the vocabulary knows ("unicorn").
    pub unknown: Vec<String>,
}

/// The vocabulary of the embedded reading.
struct Vocabulary {
    /// Concepts with knowledge (annotated objects and pooled concepts).
    concepts: BTreeSet<String>,
    /// Lexicon term -> concept (any via).
    lexicon: BTreeMap<String, String>,
    /// Lexicon term -> concept reached through WordNet hypernyms only.
    hypernym: BTreeMap<String, String>,
    /// Category term -> members (annotated objects).
    categories: BTreeMap<String, Vec<String>>,
    /// Category term -> its synset's name (the first of its lemmas that names it).
    category_name: BTreeMap<String, String>,
    /// Every term, for typo correction: term -> how many rows name it (frequency proxy).
    terms: Vec<String>,
}

impl Vocabulary {
    fn load() -> Self {
        let rows = |text: &'static str| {
            text.lines()
                .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
                .map(|l| l.split('\t').collect::<Vec<&str>>())
        };
        let concepts: BTreeSet<String> =
            rows(OBJECT_ROOM).filter_map(|r| r.first().map(|s| (*s).to_owned())).collect();
        let mut lexicon = BTreeMap::new();
        let mut hypernym = BTreeMap::new();
        for r in rows(LEXICON).filter(|r| r.len() >= 3) {
            lexicon.insert(r[0].to_owned(), r[1].to_owned());
            if r[2].starts_with("wordnet3:") {
                hypernym.insert(r[0].to_owned(), r[1].to_owned());
            }
        }
        let categories: BTreeMap<String, Vec<String>> = rows(CATEGORY)
            .filter(|r| r.len() >= 3)
            .map(|r| (r[0].to_owned(), r[2].split(',').map(str::to_owned).collect()))
            .collect();
        let category_name: BTreeMap<String, String> = rows(CATEGORY)
            .filter(|r| r.len() >= 4 && !r[3].is_empty())
            .map(|r| (r[0].to_owned(), r[3].to_owned()))
            .collect();
        let mut terms: Vec<String> = concepts
            .iter()
            .chain(lexicon.keys())
            .chain(categories.keys())
            .filter(|t| t.len() >= 3 && t.chars().all(|c| c.is_ascii_lowercase() || c == ' '))
            .cloned()
            .collect();
        terms.sort();
        terms.dedup();
        Vocabulary { concepts, lexicon, hypernym, categories, category_name, terms }
    }

    fn get() -> &'static Vocabulary {
        static V: LazyLock<Vocabulary> = LazyLock::new(Vocabulary::load);
        &V
    }

    fn knows(&self, term: &str) -> bool {
        self.concepts.contains(term)
            || self.lexicon.contains_key(term)
            || self.categories.contains_key(term)
    }
}

/// A request's words, checked: control characters out, cut to what may be read.
fn checked(text: &str) -> Result<String, RequestError> {
    let n = text.chars().count();
    if n > MAX_REQUEST_CHARS {
        return Err(RequestError::TooLong(n));
    }
    let s: String = text
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || matches!(c, '\'' | '-' | ',' | ';' | '&' | '/') {
                c
            } else {
                ' '
            }
        })
        .collect();
    let s = s.split_whitespace().collect::<Vec<_>>().join(" ");
    if s.is_empty() {
        return Err(RequestError::Empty);
    }
    Ok(s)
}

/// How many edits a word of `len` letters may be from a known term: none up to 4 letters, one
/// up to 7, two from 8 (a short word's neighbours are other words: "soap" is not a typo of
/// "soup", nor "cap" of "cup").
pub fn typo_budget(len: usize) -> usize {
    match len {
        0..=4 => 0,
        5..=7 => 1,
        _ => 2,
    }
}

/// Edit distance with adjacent transpositions ("oragne" is one edit from "orange"; optimal
/// string alignment), with a cut-off: `None` when above `max`.
fn edits_within(a: &str, b: &str, max: usize) -> Option<usize> {
    let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
    if a.len().abs_diff(b.len()) > max {
        return None;
    }
    let w = b.len() + 1;
    let mut d = vec![0usize; (a.len() + 1) * w];
    for (j, x) in d.iter_mut().enumerate().take(w) {
        *x = j;
    }
    for i in 1..=a.len() {
        d[i * w] = i;
        let mut row_min = i;
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut x = (d[(i - 1) * w + j] + 1)
                .min(d[i * w + j - 1] + 1)
                .min(d[(i - 1) * w + j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                x = x.min(d[(i - 2) * w + j - 2] + 1);
            }
            d[i * w + j] = x;
            row_min = row_min.min(x);
        }
        if row_min > max {
            return None;
        }
    }
    let out = d[a.len() * w + b.len()];
    (out <= max).then_some(out)
}

/// A known term for a phrase without guessing: the phrase, its singular, the words written as
/// one, each first among the concepts with knowledge, then categories and the lexicon.
fn resolve_exact(phrase: &str, v: &Vocabulary) -> Option<(String, &'static str)> {
    let s = singular(phrase);
    let mut forms = vec![(phrase.to_owned(), "exact"), (s, "singular")];
    if phrase.contains(' ') {
        forms.push((singular(&phrase.replace(' ', "")), "compound"));
    }
    let tiers: [&dyn Fn(&str) -> bool; 2] =
        [&|t| v.concepts.contains(t) || v.categories.contains_key(t), &|t| v.knows(t)];
    tiers
        .iter()
        .find_map(|known| forms.iter().find(|(f, _)| known(f)).map(|(f, via)| (f.clone(), *via)))
}

/// The nearest known term within the typo budget: fewest edits, then concepts with knowledge
/// and categories before the lexicon's other terms, then alphabetical.
fn resolve_typo(phrase: &str, v: &Vocabulary) -> Option<String> {
    let budget = typo_budget(phrase.chars().filter(|c| c.is_alphabetic()).count());
    if budget == 0 {
        return None;
    }
    let s = singular(phrase);
    v.terms
        .iter()
        .filter_map(|t| {
            let d = edits_within(&s, t, budget).or_else(|| edits_within(phrase, t, budget))?;
            let lexicon_only = !(v.concepts.contains(t) || v.categories.contains_key(t));
            Some(((d, lexicon_only), t))
        })
        .min_by(|a, b| a.0.cmp(&b.0).then(a.1.cmp(b.1)))
        .map(|(_, t)| t.clone())
}

/// A known term for a phrase, and how it was reached: exact forms, then the head noun's exact
/// forms ("teh apple" is an apple), then a typo of the phrase, then of its head noun.
fn resolve(phrase: &str, v: &Vocabulary) -> Option<(String, &'static str)> {
    if let Some(r) = resolve_exact(phrase, v) {
        return Some(r);
    }
    let ws: Vec<&str> = phrase.split(' ').collect();
    let tails: Vec<String> = (1..ws.len()).rev().map(|n| ws[ws.len() - n..].join(" ")).collect();
    if let Some((c, _)) = tails.iter().find_map(|t| resolve_exact(t, v)) {
        return Some((c, "head noun"));
    }
    if let Some(t) = resolve_typo(phrase, v) {
        return Some((t, "typo"));
    }
    tails.iter().find_map(|t| resolve_typo(t, v)).map(|c| (c, "typo"))
}

/// The labels of a known term: itself, then its category members.
fn labels_of(term: &str, v: &Vocabulary) -> (Vec<String>, bool) {
    let mut labels = vec![term.to_owned()];
    let mut category = false;
    if let Some(m) = v.categories.get(term) {
        category = m.iter().any(|x| x != term);
        for x in m {
            if !labels.contains(x) {
                labels.push(x.clone());
            }
        }
    }
    (labels, category)
}

/// Words of a phrase less the stop words and possessive nouns ("mom's").
fn content_words(phrase: &str) -> Vec<String> {
    phrase
        .split(' ')
        .map(|w| w.trim_matches(|c: char| c == '\'' || c == '-'))
        .filter(|w| !w.is_empty())
        .filter(|w| !w.ends_with("'s") && !w.ends_with("s'"))
        .filter(|w| !STOP_WORDS.contains(w))
        .map(str::to_owned)
        .collect()
}

/// Reads a request with the embedded vocabulary (module docs).
pub fn read_request(text: &str) -> Result<Reading, RequestError> {
    let v = Vocabulary::get();
    let checked = checked(text)?;
    let lower = checked.to_lowercase();
    // Separators become their words, so that one split handles both.
    let spaced = lower
        .replace([',', ';', '&'], " and ")
        .replace('/', " or ")
        .replace(" as well as ", " and ")
        .replace(" plus ", " and ")
        .replace(" also ", " and ");
    let spaced = format!(" {} ", spaced.split_whitespace().collect::<Vec<_>>().join(" "));
    let mut targets: Vec<Target> = Vec::new();
    let mut unknown = Vec::new();
    let mut any_words = false;
    for part in spaced.split(" and ").map(str::trim).filter(|p| !p.is_empty()) {
        let mut alternatives: Vec<(String, String, &'static str)> = Vec::new();
        for alt in format!(" {part} ").split(" or ").map(str::trim).filter(|p| !p.is_empty()) {
            let purpose = PURPOSES.iter().find(|(p, _)| {
                alt == p.trim_start_matches("to ")
                    || alt.ends_with(p)
                    || alt.contains(&format!("{p} "))
            });
            if let Some((_, cat)) = purpose {
                any_words = true;
                alternatives.push((alt.to_owned(), (*cat).to_owned(), "purpose"));
                continue;
            }
            let words = content_words(alt);
            if words.is_empty() {
                continue;
            }
            any_words = true;
            let phrase = words.join(" ");
            match resolve(&phrase, v) {
                Some((term, via)) => alternatives.push((alt.to_owned(), term, via)),
                None => {
                    unknown.push(phrase.clone());
                    alternatives.push((alt.to_owned(), phrase, "unknown"));
                }
            }
        }
        if alternatives.is_empty() {
            continue;
        }
        let mut labels: Vec<String> = Vec::new();
        let mut category = false;
        let mut concepts: Vec<String> = Vec::new();
        for (alt, term, via) in &alternatives {
            // A head noun is a guess (a newton's cradle is no cradle): the words as said count
            // too.
            if *via == "head noun" {
                let said = content_words(alt).join(" ");
                if !labels.contains(&said) {
                    labels.push(said);
                }
            }
            let (ls, cat) = labels_of(term, v);
            category |= cat;
            if !concepts.contains(term) {
                concepts.push(term.clone());
            }
            for l in ls {
                if !labels.contains(&l) {
                    labels.push(l);
                }
            }
        }
        let via = alternatives.iter().map(|a| a.2).find(|w| *w != "exact").unwrap_or("exact");
        let known = alternatives.iter().all(|a| a.2 != "unknown");
        let t = Target {
            phrase: part.to_owned(),
            concept: concepts.join(" or "),
            labels,
            category,
            via: via.to_owned(),
            hyponyms: true,
            known,
        };
        if !targets.iter().any(|x| x.labels == t.labels) && targets.len() < MAX_TARGETS {
            targets.push(t);
        }
    }
    if !any_words {
        return Err(RequestError::NoObject(checked));
    }
    Ok(Reading { text: checked, targets, unknown })
}

/// The target of a category term the vocabulary knows ("fruit"): its members as labels, WordNet
/// hyponyms matched; `None` for a term that is no category.
pub fn category_target(term: &str) -> Option<Target> {
    let v = Vocabulary::get();
    let (labels, category) = labels_of(term, v);
    (category && v.categories.contains_key(term)).then(|| Target {
        phrase: term.to_owned(),
        concept: term.to_owned(),
        labels,
        category: true,
        via: "category".into(),
        hyponyms: true,
        known: true,
    })
}

/// The target a concept names, as the search's queries receive it ("fruit", "mug or cup",
/// "newtons cradle"): each alternative a category the vocabulary knows by that very term, else its
/// exact label with the lexicon's hyponyms; its own words always count. What VerifyFind of the
/// embedded reasoner checks a find against (the request is not read again: "piece of cloth" is
/// a category, not a cloth).
pub fn target_of_concept(concept: &str) -> Target {
    let v = Vocabulary::get();
    let mut labels: Vec<String> = Vec::new();
    let mut category = false;
    for part in concept.split(" or ").map(str::trim).filter(|p| !p.is_empty()) {
        let (ls, cat) = if v.categories.contains_key(part) {
            labels_of(part, v)
        } else {
            (vec![part.to_owned()], false)
        };
        category |= cat;
        for l in ls {
            if !labels.contains(&l) {
                labels.push(l);
            }
        }
    }
    Target {
        phrase: concept.to_owned(),
        concept: concept.to_owned(),
        labels,
        category,
        via: "concept".into(),
        hyponyms: true,
        known: true,
    }
}

/// The categories above a detector's label (its concept among their members), each by its
/// synset's name (vegetable, not veg), with their sizes, smallest first (ties alphabetical):
/// "Apple" is edible fruit, fruit, produce, ...
pub fn categories_above(label: &str) -> Vec<(String, usize)> {
    let v = Vocabulary::get();
    let words = crate::clean::normalize_label(label).unwrap_or_default();
    let Some((concept, _)) = resolve_exact(&words, v) else { return Vec::new() };
    let concept = v
        .hypernym
        .get(&concept)
        .filter(|_| !v.concepts.contains(&concept))
        .cloned()
        .unwrap_or(concept);
    let mut out: Vec<(String, usize)> = v
        .categories
        .iter()
        .filter(|(t, m)| **t != concept && m.contains(&concept))
        .map(|(t, m)| (v.category_name.get(t).unwrap_or(t).clone(), m.len()))
        .filter(|(name, _)| *name != concept)
        .collect();
    out.sort_by(|a, b| a.1.cmp(&b.1).then(a.0.cmp(&b.0)));
    out.dedup();
    out
}

/// Labels a detector may take `label` for: the other members of the smallest WordNet category
/// above it that has at least two (a mug for a cup, a pear for an apple), alphabetical; empty
/// for a label the vocabulary does not know. The simulator's detector confuses among these.
pub fn similar_labels(label: &str) -> Vec<String> {
    let v = Vocabulary::get();
    let words = crate::clean::normalize_label(label).unwrap_or_default();
    let Some((concept, _)) = resolve_exact(&words, v) else { return Vec::new() };
    let best = v
        .categories
        .iter()
        .filter(|(t, m)| **t != concept && m.len() >= 2 && m.contains(&concept))
        .min_by(|a, b| a.1.len().cmp(&b.1.len()).then(a.0.cmp(b.0)));
    let Some((_, members)) = best else { return Vec::new() };
    let mut out: Vec<String> = members.iter().filter(|m| **m != concept).cloned().collect();
    out.sort();
    out.dedup();
    out
}

/// The concept's members where `concept` is a category the vocabulary knows and has no
/// knowledge of its own (fruit; not cup, whose own tables stand): the embedded reasoner ranks for
/// the mixture of their tables.
pub fn category_members(concept: &str) -> Option<&'static [String]> {
    let v = Vocabulary::get();
    if v.concepts.contains(concept) {
        return None;
    }
    v.categories.get(concept).map(Vec::as_slice).filter(|m| m.len() >= 2)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn concepts(text: &str) -> Vec<String> {
        read_request(text).unwrap().targets.into_iter().map(|t| t.concept).collect()
    }

    #[test]
    fn determiners_possessives_and_plurals_go() {
        assert_eq!(concepts("the orange"), ["orange"]);
        assert_eq!(concepts("my keys"), ["key"]);
        assert_eq!(concepts("Please find mom's oranges!"), ["orange"]);
    }

    #[test]
    fn categories_and_alternatives() {
        let r = read_request("some fruit").unwrap();
        assert_eq!(r.targets.len(), 1);
        assert!(r.targets[0].category);
        assert!(r.targets[0].labels.contains(&"banana".to_owned()));
        assert_eq!(concepts("something to eat"), ["solid food"]);
        assert_eq!(concepts("a mug or a cup"), ["mug or cup"]);
        assert_eq!(concepts("my keys and my wallet"), ["key", "wallet"]);
    }

    #[test]
    fn matching_uses_labels_and_hypernyms() {
        let fruit = &read_request("fruit").unwrap().targets[0];
        assert!(fruit.matches("Apple"));
        assert!(fruit.matches("ObjaOrange"));
        assert!(!fruit.matches("Mug"));
        let exact = Target::exact("orange");
        assert!(exact.matches("Oranges"));
        assert!(!exact.matches("apple"));
    }

    #[test]
    fn typos_within_budget() {
        assert_eq!(concepts("the oragne"), ["orange"]);
        assert_eq!(edits_within("cap", "cup", 0), None);
        assert_eq!(typo_budget(3), 0);
    }

    #[test]
    fn bad_requests_get_errors() {
        assert_eq!(read_request("   "), Err(RequestError::Empty));
        assert!(matches!(read_request("the my please"), Err(RequestError::NoObject(_))));
        assert!(matches!(read_request(&"a".repeat(10_000)), Err(RequestError::TooLong(_))));
        let r = read_request("a unicorn").unwrap();
        assert_eq!(r.unknown, ["unicorn"]);
        assert!(!r.targets[0].known);
        assert_eq!(r.targets[0].labels, ["unicorn"]);
        let r = read_request("the \u{7}orange\u{0}").unwrap();
        assert_eq!(r.targets[0].concept, "orange");
    }
}

/// The corpus the embedded reading was developed on: 85 phrasings (determiners, plurals,
/// possessives, synonyms, categories, purposes, alternatives, two or three objects, typos).
pub const REQUEST_CORPUS: &str = include_str!("../tests/data/requests.tsv");
/// 40 phrasings written after the reading was developed and never used to change it.
pub const REQUEST_CORPUS_HELD_OUT: &str = include_str!("../tests/data/requests-heldout.tsv");

/// One phrasing of a request corpus and how it was read.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PhrasingResult {
    /// The request.
    pub request: String,
    /// The intended targets' concepts.
    pub intended: Vec<String>,
    /// The targets read, or the error.
    pub read: Result<Vec<String>, String>,
}

impl PhrasingResult {
    /// Whether the reading is the intended one: the same concepts in the same order, compared
    /// in their comparable form (`cell phone` is `cellphone`, as detections are matched).
    pub fn correct(&self) -> bool {
        let same = |a: &[String], b: &[String]| {
            a.len() == b.len()
                && a.iter().zip(b).all(|(x, y)| {
                    let (xs, ys): (Vec<&str>, Vec<&str>) =
                        (x.split(" or ").collect(), y.split(" or ").collect());
                    xs.len() == ys.len()
                        && xs.iter().zip(&ys).all(|(p, q)| canonical(p) == canonical(q))
                })
        };
        self.read.as_ref().is_ok_and(|r| same(r, &self.intended))
    }
}

/// Reads every phrasing of a corpus (`request<TAB>target | target ...` lines, `#` comments):
/// the results in file order, or the first malformed line.
pub fn read_corpus(text: &str) -> Result<Vec<PhrasingResult>, String> {
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        if line.starts_with('#') || line.trim().is_empty() {
            continue;
        }
        let Some((request, intended)) = line.split_once('\t') else {
            return Err(format!(
                "line {}: expected `request<TAB>target | target`, found {line:?}",
                n + 1
            ));
        };
        let intended: Vec<String> = intended.split(" | ").map(|s| s.trim().to_owned()).collect();
        let read = read_request(request)
            .map(|r| r.targets.into_iter().map(|t| t.concept).collect())
            .map_err(|e| e.to_string());
        out.push(PhrasingResult { request: request.to_owned(), intended, read });
    }
    Ok(out)
}

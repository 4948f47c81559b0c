//! The embedded reasoner: valid decisions with probabilities for all five queries, sensible
//! commonsense, explicit uninformed answers, and bad input handled without a panic.

use godhs_reason::{EmbeddedReasoner, ReasonError, Reasoner};
use godhs_scene::Feature;

fn objs(v: &[(&str, &str)]) -> Vec<(String, String)> {
    v.iter().map(|(a, b)| ((*a).to_owned(), (*b).to_owned())).collect()
}

fn check(d: &godhs_reason::Decision, allowed: &[&str]) {
    assert!(d.order().iter().all(|k| allowed.contains(&k.as_str())), "{:?}", d.order());
    let mut seen = d.order().to_vec();
    seen.sort();
    seen.dedup();
    assert_eq!(seen.len(), d.order().len(), "each candidate at most once");
    let p = d.probabilities().expect("the embedded reasoner gives probabilities");
    assert_eq!(p.len(), d.order().len());
    assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-9);
    assert!(p.windows(2).all(|w| w[0] >= w[1] - 1e-12), "ranked by probability: {p:?}");
    assert_eq!(d.provenance().backend, "embedded");
}

#[test]
fn the_five_queries_give_commonsense_answers() {
    let r = EmbeddedReasoner;
    let d = r
        .infer_room(
            &["Bed", "Dresser", "Pillow"],
            &["Kitchen", "LivingRoom", "Bedroom", "Bathroom"],
        )
        .unwrap();
    check(&d, &["Kitchen", "LivingRoom", "Bedroom", "Bathroom"]);
    assert_eq!(d.first(), Some("Bedroom"));
    let d = r
        .infer_room(
            &["Fridge", "CounterTop", "Toaster"],
            &["Kitchen", "LivingRoom", "Bedroom", "Bathroom"],
        )
        .unwrap();
    assert_eq!(d.first(), Some("Kitchen"));

    let rooms = objs(&[("k", "Kitchen"), ("b", "Bathroom"), ("r", "Bedroom")]);
    let d = r.sort_rooms("Pillow", &rooms).unwrap();
    check(&d, &["k", "b", "r"]);
    assert_eq!(d.first(), Some("r"));

    let carriers = objs(&[("p", "Painting"), ("f", "Fridge"), ("t", "DiningTable")]);
    let d = r.sort_carriers("Apple", "Kitchen", &carriers).unwrap();
    check(&d, &["p", "f", "t"]);
    assert_eq!(
        d.order().last().map(String::as_str),
        Some("p"),
        "a painting holds no apple: {:?}",
        d.order()
    );
    let d = r.classify_carrier("Apple", "Kitchen", &carriers).unwrap();
    assert!(!d.order().contains(&"p".to_owned()), "{:?}", d.order());

    let d = r
        .reason_features("Orange", "Fridge", &[Feature::Top, Feature::Sides, Feature::Inside])
        .unwrap();
    check(&d, &["top", "sides", "inside"]);
    assert_eq!(d.first(), Some("inside"));
    let d = r.reason_features("Book", "DiningTable", &Feature::ALL).unwrap();
    assert_eq!(d.first(), Some("top"));
    // A chest of drawers holds things on its top and in its drawers, and Housekeep's votes do
    // not say which: the uninformed rule (top, then inside), both kept, flagged as such.
    let d = r.reason_features("Watch", "Dresser", &Feature::ALL).unwrap();
    assert_eq!(d.order()[..2], ["top".to_owned(), "inside".to_owned()], "{:?}", d.order());
    assert!(d.provenance().uninformed);
}

#[test]
fn open_vocabulary_labels_resolve_and_unknown_ones_are_flagged() {
    let r = EmbeddedReasoner;
    let rooms = objs(&[("k", "Kitchen"), ("b", "Bathroom")]);
    let d = r.sort_rooms("ObjaAvocado", &rooms).unwrap();
    assert!(!d.provenance().uninformed, "an avocado is known through its hypernyms");
    // No annotated ancestor: treated like the annotated things of its kind (a pooled concept).
    let four = objs(&[("k", "Kitchen"), ("b", "Bathroom"), ("l", "LivingRoom"), ("r", "Bedroom")]);
    let d = r.sort_rooms("ObjaPancake", &four).unwrap();
    assert!(!d.provenance().uninformed);
    assert_eq!(d.first(), Some("k"), "a pancake is food: {:?}", d.order());
    let d = r.sort_rooms("ObjaBinoculars", &four).unwrap();
    assert!(!d.provenance().uninformed, "binoculars pool with the annotated instruments");
    assert_ne!(d.first(), Some("b"), "{:?}", d.order());
    // "X for Y" names an X.
    let pan = r.sort_rooms("Pan", &four).unwrap();
    let d = r.sort_rooms("ObjaPanForCooking", &four).unwrap();
    assert_eq!((d.order(), d.probabilities()), (pan.order(), pan.probabilities()));
    let d = r.sort_rooms("Xqzzyvf", &rooms).unwrap();
    assert!(d.provenance().uninformed);
    check(&d, &["k", "b"]);
}

#[test]
fn bad_input_gives_decisions_or_typed_errors() {
    let r = EmbeddedReasoner;
    assert!(matches!(r.sort_rooms("orange", &[]), Err(ReasonError::NoCandidates { .. })));
    assert!(matches!(
        r.classify_carrier("orange", "kitchen", &objs(&[("w", "Wall"), ("f", "Floor")])),
        Err(ReasonError::NoCandidates { .. })
    ));
    let long = "x".repeat(10_000);
    let nasty = objs(&[
        ("a", "Fri\u{0}dge\u{7}"),
        ("b", &long),
        ("a", "Fridge"),
        ("c", "\u{202e}\u{1b}[31m"),
    ]);
    let d = r.sort_carriers(&long, "\u{0}", &nasty).unwrap();
    assert!(d.order().len() <= 2);
    assert!(d
        .provenance()
        .corrections
        .iter()
        .any(|c| matches!(c, godhs_reason::Correction::Cleaned { .. })));
    assert!(r.reason_features("orange", "Fridge", &[]).is_err());
}

#[test]
fn answers_are_deterministic() {
    let r = EmbeddedReasoner;
    let carriers = objs(&[("a", "Sofa"), ("b", "CounterTop"), ("c", "Bed"), ("d", "Dresser")]);
    let a = r.sort_carriers("CellPhone", "LivingRoom", &carriers).unwrap();
    let b = r.sort_carriers("CellPhone", "LivingRoom", &carriers).unwrap();
    assert_eq!(a, b);
}

#[test]
fn a_room_type_the_house_lacks_passes_its_share_to_the_rooms_that_take_its_role() {
    let r = EmbeddedReasoner;
    // People keep a pencil in a study or a child's room; a house with neither has it in a
    // bedroom or the living room, not in the kitchen or the bathroom.
    let rooms = objs(&[("k", "Kitchen"), ("l", "LivingRoom"), ("b", "Bedroom"), ("w", "Bathroom")]);
    let d = r.sort_rooms("Pencil", &rooms).unwrap();
    check(&d, &["k", "l", "b", "w"]);
    let top2: Vec<&str> = d.order()[..2].iter().map(String::as_str).collect();
    assert!(top2.contains(&"b") && top2.contains(&"l"), "{:?}", d.order());
    // With a study among the candidates, the study keeps its own share.
    let rooms = objs(&[("k", "Kitchen"), ("w", "Bathroom"), ("s", "Study")]);
    assert_eq!(r.sort_rooms("Pencil", &rooms).unwrap().first(), Some("s"));
}

#[test]
fn toiletries_are_looked_for_in_the_bathroom() {
    let r = EmbeddedReasoner;
    let rooms = objs(&[("k", "Kitchen"), ("l", "LivingRoom"), ("b", "Bedroom"), ("w", "Bathroom")]);
    for t in ["ObjaSoap", "SoapBar", "ObjaToothpaste", "Toothpaste", "SoapBottle"] {
        let d = r.sort_rooms(t, &rooms).unwrap();
        assert_eq!(d.first(), Some("w"), "{t}: {:?}", d.order());
        assert!(!d.provenance().uninformed, "{t} resolves");
    }
}

#[test]
fn carriers_of_one_kind_share_its_probability() {
    let r = EmbeddedReasoner;
    let prob = |d: &godhs_reason::Decision, key: &str| {
        let i = d.order().iter().position(|k| k == key).unwrap();
        d.probabilities().unwrap()[i]
    };
    let one = r
        .sort_carriers("book", "dining room", &objs(&[("c1", "Chair"), ("t", "DiningTable")]))
        .unwrap();
    let ratio_one = prob(&one, "c1") / prob(&one, "t");
    let mut six: Vec<(&str, &str)> =
        ["c1", "c2", "c3", "c4", "c5", "c6"].iter().map(|c| (*c, "Chair")).collect();
    six.push(("t", "DiningTable"));
    let d = r.sort_carriers("book", "dining room", &objs(&six)).unwrap();
    check(&d, &["c1", "c2", "c3", "c4", "c5", "c6", "t"]);
    for c in ["c1", "c6"] {
        assert!((prob(&d, c) / prob(&d, "t") - ratio_one / 6.0).abs() < 1e-9, "{c}");
    }
    // Six chairs together weigh what one chair weighs alone, so the table comes first.
    assert_eq!(d.first(), Some("t"));
    // A house-wide ranking has no room to share within: each chair keeps its kind's score.
    // (A house-wide ranking weighs receptacles by the house-wide prior, not the dining room's.)
    let house_one = r
        .sort_carriers("book", godhs_reason::HOUSE, &objs(&[("c1", "Chair"), ("t", "DiningTable")]))
        .unwrap();
    let house_ratio = prob(&house_one, "c1") / prob(&house_one, "t");
    let house = r.sort_carriers("book", godhs_reason::HOUSE, &objs(&six)).unwrap();
    check(&house, &["c1", "c2", "c3", "c4", "c5", "c6", "t"]);
    assert!((prob(&house, "c3") / prob(&house, "t") - house_ratio).abs() < 1e-9);
}

#[test]
fn a_rooms_receptacles_weigh_by_what_people_put_there() {
    let r = EmbeddedReasoner;
    // No source puts a soap bar on a toilet, but people put things on bathroom toilets: it comes
    // after the sink and before what the tables do not know.
    let bath =
        objs(&[("b", "ObjaBucket"), ("m", "ObjaSewingMachine"), ("w", "Toilet"), ("s", "Sink")]);
    let d = r.sort_carriers("SoapBar", "bathroom", &bath).unwrap();
    check(&d, &["b", "m", "w", "s"]);
    assert_eq!(&d.order()[..2], ["s", "w"], "{:?}", d.order());
    // The room's own receptacles: for a thing the tables do not know, a bed holds more of a
    // bedroom's things than a fridge does, and a fridge more of a kitchen's than a bed.
    let pair = objs(&[("f", "Fridge"), ("d", "Bed")]);
    let in_bedroom = r.sort_carriers("ObjaCollectible", "bedroom", &pair).unwrap();
    assert_eq!(in_bedroom.first(), Some("d"), "{:?}", in_bedroom.order());
    let in_kitchen = r.sort_carriers("ObjaCollectible", "kitchen", &pair).unwrap();
    assert_eq!(in_kitchen.first(), Some("f"), "{:?}", in_kitchen.order());
    // The target still counts: in the same kitchen, milk's fridge and a book's counter.
    let kitchen = objs(&[("f", "Fridge"), ("c", "CounterTop")]);
    assert_eq!(r.sort_carriers("Milk", "kitchen", &kitchen).unwrap().first(), Some("f"));
    assert_eq!(r.sort_carriers("Book", "kitchen", &kitchen).unwrap().first(), Some("c"));
}

#[test]
fn a_target_whose_usual_places_are_missing_goes_where_the_tables_put_it_next() {
    let r = EmbeddedReasoner;
    // People put a vase on a counter or a shelf, then on a table; a bedroom has neither of the
    // first two, and its bed, which holds most of what people put in bedrooms, holds no vases.
    let bedroom = objs(&[("b", "Bed"), ("d", "Dresser"), ("t", "DiningTable")]);
    let d = r.sort_carriers("Vase", "bedroom", &bedroom).unwrap();
    check(&d, &["b", "d", "t"]);
    assert_eq!(d.first(), Some("t"), "{:?}", d.order());
    // Where the tables name none of the room's receptacles for the target, the room decides.
    let d = r.sort_carriers("ObjaCollectible", "bedroom", &bedroom).unwrap();
    assert_eq!(d.first(), Some("b"), "{:?}", d.order());
    // The probabilities stay a distribution over the candidates.
    let p: f64 = d.probabilities().unwrap().iter().sum();
    assert!((p - 1.0).abs() < 1e-9, "{p}");
}

/// A category without tables of its own ranks for the mixture of its members': fruit goes to
/// the kitchen and to the fridge, as its members do; alternatives mix the same way.
#[test]
fn categories_rank_for_their_members() {
    let r = godhs_reason::EmbeddedReasoner;
    let rooms: Vec<(String, String)> = ["bathroom", "bedroom", "kitchen", "garage"]
        .iter()
        .map(|t| ((*t).to_owned(), (*t).to_owned()))
        .collect();
    let d = r.sort_rooms("fruit", &rooms).unwrap();
    assert_eq!(d.first(), Some("kitchen"), "{:?}", d.order());
    assert!(!d.provenance().uninformed);
    let d = r.sort_rooms("toothbrush or towel", &rooms).unwrap();
    assert_eq!(d.first(), Some("bathroom"), "{:?}", d.order());
    let carriers: Vec<(String, String)> = [("b", "bed"), ("f", "fridge"), ("s", "sofa")]
        .iter()
        .map(|(a, b)| ((*a).into(), (*b).into()))
        .collect();
    let d = r.sort_carriers("fruit", "kitchen", &carriers).unwrap();
    assert_eq!(d.first(), Some("f"), "{:?}", d.order());
    let d = r.verify_find("fruit", "ObjaApple").unwrap();
    assert_eq!(d.first(), Some("yes"));
    let d = r.verify_find("fruit", "Mug").unwrap();
    assert_eq!(d.first(), Some("no"));
    // A category whose words a request would read otherwise ("piece" and "of" are stop words).
    let cloth = godhs_reason::category_target("piece of cloth").unwrap();
    let member = cloth.labels.iter().find(|l| l.as_str() != "piece of cloth").unwrap().clone();
    assert_eq!(r.verify_find("piece of cloth", &member).unwrap().first(), Some("yes"), "{member}");
    assert_eq!(r.verify_find("mug or cup", "Cup").unwrap().first(), Some("yes"));
    assert_eq!(r.verify_find("newtons cradle", "NewtonsCradle").unwrap().first(), Some("yes"));
    // A search's own target: its labels go with the query ("newtons cradle" read by its head
    // noun, the words as said among its labels).
    let t = godhs_reason::read_request("a newtons cradle").unwrap().targets.remove(0);
    assert_eq!(r.verify_target(&t, "NewtonsCradle").unwrap().first(), Some("yes"), "{t:?}");
    assert_eq!(r.verify_target(&t, "Mug").unwrap().first(), Some("no"));
}

/// A category whose term a label cleaner changes ("self-propelled vehicle" loses its hyphen)
/// is verified against the search's own target.
#[test]
fn a_search_target_is_verified_by_its_own_labels() {
    let r = godhs_reason::EmbeddedReasoner;
    let t = godhs_reason::category_target("self-propelled vehicle").unwrap();
    let member = t.labels[1].clone();
    assert_eq!(r.verify_target(&t, &member).unwrap().first(), Some("yes"), "{member}");
    assert_eq!(r.verify_target(&t, "Mug").unwrap().first(), Some("no"));
}

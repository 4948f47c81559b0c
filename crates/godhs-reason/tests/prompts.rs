//! Every rendered prompt is snapshot-tested (with its template version and answer schema).

use godhs_reason::{render_prompt, template_version};
use godhs_scene::Feature;

fn show(p: &godhs_reason::Prepared) -> String {
    format!(
        "template: {}\n\n{}\n\nschema: {}",
        template_version(p.query.kind),
        render_prompt(&p.query),
        serde_json::to_string_pretty(&p.query.answer_schema()).unwrap()
    )
}

#[test]
fn rendered_prompts() {
    let objs = |v: &[(&str, &str)]| {
        v.iter().map(|(a, b)| ((*a).to_owned(), (*b).to_owned())).collect::<Vec<_>>()
    };
    insta::assert_snapshot!(
        "infer_room",
        show(&godhs_reason::prepare_infer_room(
            &["Fridge", "Oven", "Floor", "CounterTop"],
            &["kitchen", "bathroom", "bedroom", "living room"]
        ))
    );
    insta::assert_snapshot!(
        "sort_rooms",
        show(&godhs_reason::prepare_sort_rooms(
            "orange",
            &objs(&[("room|1", "Kitchen"), ("room|2", "LivingRoom"), ("room|3", "Bathroom")])
        ))
    );
    insta::assert_snapshot!(
        "classify_carrier",
        show(&godhs_reason::prepare_classify_carrier(
            "ObjaAvocado",
            "Kitchen",
            &objs(&[("f", "Fridge"), ("t", "DiningTable"), ("w", "Wall"), ("p", "Painting")])
        ))
    );
    insta::assert_snapshot!(
        "sort_carriers",
        show(&godhs_reason::prepare_sort_carriers(
            "orange",
            "kitchen",
            &objs(&[("f", "Fridge"), ("t", "DiningTable")])
        ))
    );
    insta::assert_snapshot!(
        "reason_features",
        show(&godhs_reason::prepare_reason_features(
            "orange",
            "Fridge",
            &[Feature::Top, Feature::Sides, Feature::Inside]
        ))
    );
    let readings = godhs_reason::read_request("my keys and some fruit").unwrap().targets;
    insta::assert_snapshot!(
        "parse_request",
        show(&godhs_reason::prepare_parse_request("My keys, and some fruit!", &readings))
    );
    insta::assert_snapshot!(
        "verify_find",
        show(&godhs_reason::prepare_verify_find("fruit", "ObjaApple"))
    );
}

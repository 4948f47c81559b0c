//! Criterion benchmarks: one query of each kind to the embedded reasoner (`cargo bench -p godhs-reason`).

use criterion::{criterion_group, criterion_main, Criterion};
use godhs_reason::{EmbeddedReasoner, Reasoner};
use godhs_scene::Feature;

fn queries(c: &mut Criterion) {
    let r = EmbeddedReasoner;
    let rooms: Vec<(String, String)> = ["Kitchen", "LivingRoom", "Bedroom", "Bathroom"]
        .iter()
        .map(|t| ((*t).to_owned(), (*t).to_owned()))
        .collect();
    let carriers: Vec<(String, String)> = [
        "CounterTop",
        "DiningTable",
        "Fridge",
        "Sofa",
        "TVStand",
        "Dresser",
        "Bed",
        "Painting",
        "Chair",
        "Sink",
    ]
    .iter()
    .enumerate()
    .map(|(i, l)| (format!("c{i}"), (*l).to_owned()))
    .collect();
    let _ = r.sort_rooms("warm up", &rooms);
    c.bench_function("embedded_infer_room", |b| {
        b.iter(|| {
            r.infer_room(
                &["Bed", "Dresser", "Pillow", "AlarmClock"],
                &["Kitchen", "LivingRoom", "Bedroom", "Bathroom"],
            )
        })
    });
    c.bench_function("embedded_sort_rooms", |b| b.iter(|| r.sort_rooms("ObjaAvocado", &rooms)));
    c.bench_function("embedded_classify_carrier_10", |b| {
        b.iter(|| r.classify_carrier("CellPhone", "LivingRoom", &carriers))
    });
    c.bench_function("embedded_sort_carriers_10", |b| {
        b.iter(|| r.sort_carriers("CellPhone", "LivingRoom", &carriers))
    });
    c.bench_function("embedded_reason_features", |b| {
        b.iter(|| r.reason_features("Orange", "Fridge", &Feature::ALL))
    });
}

criterion_group!(benches, queries);
criterion_main!(benches);

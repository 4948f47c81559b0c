//! Criterion benchmarks of the simulator: one camera observation in the example flat, and
//! exploring the flat. `cargo bench -p godhs-sim`.

use criterion::{criterion_group, criterion_main, Criterion};
use godhs_robot::camera_looking_at;
use godhs_scene::{scene_from_str, Point3};
use godhs_sim::{SimConfig, Simulator};

fn flat() -> godhs_scene::Scene {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/flat.json"))
            .unwrap();
    scene_from_str(&text, "flat.json").unwrap()
}

fn camera_observation(c: &mut Criterion) {
    let mut sim = Simulator::new(flat(), SimConfig::default(), 0).unwrap();
    let cam = camera_looking_at(Point3::new(-4.2, -4.5, 1.2), Point3::new(-5.5, -4.5, 1.0));
    assert!(!sim.detect_from(&cam).is_empty());
    c.bench_function("camera_observation_flat_kitchen", |b| b.iter(|| sim.detect_from(&cam)));
}

fn explore(c: &mut Criterion) {
    let scene = flat();
    let mut g = c.benchmark_group("explore");
    g.sample_size(10);
    g.bench_function("explore_flat", |b| {
        b.iter(|| {
            let mut sim = Simulator::new(scene.clone(), SimConfig::default(), 0).unwrap();
            sim.explore()
        })
    });
    g.finish();
}

criterion_group!(benches, camera_observation, explore);
criterion_main!(benches);

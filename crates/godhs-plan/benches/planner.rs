//! Criterion benchmarks of the planner. `cargo bench -p godhs-plan`.
//!
//! - `ik/reachable_cycle`: IK on 1000 seeded targets reachable by construction (forward
//!   kinematics of random joint vectors within the limits), one target per iteration, cycling:
//!   the mean solve time.
//! - `ik/reachable_median_target`: the target whose solve takes the median number of
//!   iterations among the 1000: the median solve time (target: 100 us or less).
//! - `ik/unreachable`: a target 3 m away, which exhausts every restart: the bound on a failure
//!   (target: under 50 ms).
//! - `plan/flat_fridge_inside`, `plan/flat_study_table_top`: planning one feature (points, EE
//!   cover, chassis cover, IK, our ordering) in the example flat (target: 20 ms median).

use criterion::{criterion_group, criterion_main, Criterion};
use godhs_plan::SensedWorld;
use godhs_plan::{ChOrder, EeOrder, PlanConfig, Planner};
use godhs_plan::{IkConfig, Joints, PandaIk};
use godhs_robot::{PandaModel, HOME_JOINTS};
use godhs_scene::Feature;
use godhs_sim::{SimConfig, Simulator};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn targets(ik: &PandaIk) -> Vec<Isometry3<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    let (lo, hi) = ik.limits();
    (0..1000)
        .map(|_| {
            let mut q: Joints = [0.0; 7];
            for k in 0..7 {
                q[k] = rng.random_range(lo[k]..=hi[k]);
            }
            ik.forward(&q)
        })
        .collect()
}

fn ik(c: &mut Criterion) {
    let ik = PandaIk::new(&PandaModel::load().unwrap(), IkConfig::default());
    let ts = targets(&ik);
    let mut iters: Vec<(usize, usize)> =
        ts.iter().enumerate().map(|(k, t)| (ik.solve(t, &[HOME_JOINTS]).iterations(), k)).collect();
    iters.sort();
    let median = ts[iters[iters.len() / 2].1];
    let mut g = c.benchmark_group("ik");
    let mut k = 0;
    g.bench_function("reachable_cycle", |b| {
        b.iter(|| {
            k = (k + 1) % ts.len();
            ik.solve(&ts[k], &[HOME_JOINTS])
        })
    });
    g.bench_function("reachable_median_target", |b| b.iter(|| ik.solve(&median, &[HOME_JOINTS])));
    let far = Isometry3::from_parts(Translation3::new(3.0, 0.0, 0.5), UnitQuaternion::identity());
    g.sample_size(10);
    g.bench_function("unreachable", |b| b.iter(|| ik.solve(&far, &[HOME_JOINTS])));
    g.finish();
}

fn plan(c: &mut Criterion) {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/flat.json"))
            .unwrap();
    let scene = godhs_scene::scene_from_str(&text, "flat.json").unwrap();
    let mut sim = Simulator::new(scene, SimConfig::default(), 0).unwrap();
    let planner = Planner::new(&sim.config().spec(), PlanConfig::default()).unwrap();
    sim.explore();
    let world = SensedWorld::of(&sim);
    let mut g = c.benchmark_group("plan");
    for (id, feature, name) in [
        ("fridge", Feature::Inside, "flat_fridge_inside"),
        ("study-table", Feature::Top, "flat_study_table_top"),
    ] {
        let model = world.carrier_model(id).unwrap();
        let start = world.approach_pose(&model).unwrap();
        let views = world.scan_viewpoints(&model);
        let obs = sim.focused_scan(&id.into(), Some(&views)).unwrap();
        let shape = world.own_shape(&model, feature);
        g.bench_function(name, |b| {
            b.iter(|| {
                let m = planner
                    .plan(world.world(), &model, shape.clone(), &obs, feature, start)
                    .unwrap();
                m.ordered(EeOrder::Shortest, ChOrder::Shortest)
            })
        });
    }
    g.finish();
}

criterion_group!(benches, ik, plan);
criterion_main!(benches);

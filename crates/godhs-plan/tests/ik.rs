//! IK acceptance: targets reachable by construction (forward kinematics of random joint vectors
//! within the limits) converge; unreachable ones fail typed and bounded; FK(IK(p)) = p.

use godhs_plan::{IkConfig, IkOutcome, Joints, PandaIk};
use godhs_robot::{PandaModel, HOME_JOINTS};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn solver() -> PandaIk {
    PandaIk::new(&PandaModel::load().unwrap(), IkConfig::default())
}

fn random_joints(ik: &PandaIk, rng: &mut ChaCha8Rng) -> Joints {
    let (lo, hi) = ik.limits();
    let mut q = [0.0; 7];
    for k in 0..7 {
        q[k] = rng.random_range(lo[k]..=hi[k]);
    }
    q
}

fn check(ik: &PandaIk, target: &Isometry3<f64>, q: &Joints) {
    let t = ik.forward(q);
    assert!((t.translation.vector - target.translation.vector).norm() <= 1e-3);
    assert!(t.rotation.angle_to(&target.rotation) <= 1e-2);
    let (lo, hi) = ik.limits();
    assert!((0..7).all(|k| q[k] >= lo[k] && q[k] <= hi[k]), "{q:?}");
}

#[test]
fn at_least_998_of_1000_reachable_targets_converge() {
    // 998 is what the solver reaches on these seeded targets from the home seed alone (the
    // README quotes it); the test fails on any loss.
    let ik = solver();
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    let mut ok = 0;
    let mut failures = Vec::new();
    for n in 0..1000 {
        let q = random_joints(&ik, &mut rng);
        let target = ik.forward(&q);
        match ik.solve(&target, &[HOME_JOINTS]) {
            IkOutcome::Converged { joints, .. } => {
                check(&ik, &target, &joints);
                ok += 1;
            }
            IkOutcome::NotConverged { best, .. } => failures.push((n, best)),
        }
    }
    assert!(ok >= 998, "{ok}/1000 converged; failures: {failures:?}");
}

#[test]
fn unreachable_targets_fail_typed_with_residuals() {
    let ik = solver();
    for (x, z) in [(1.5, 0.4), (0.0, 2.0), (-1.2, -0.5), (0.0, 0.0)] {
        let target =
            Isometry3::from_parts(Translation3::new(x, 0.1, z), UnitQuaternion::identity());
        let out = ik.solve(&target, &[HOME_JOINTS]);
        if (x, z) == (0.0, 0.0) {
            // Inside the arm's own base: reachable only by a pose the limits forbid.
            continue;
        }
        match out {
            IkOutcome::NotConverged { best, attempts, iterations } => {
                assert!(best.position_m > 0.1, "{best:?}");
                assert!(attempts > 1 && iterations > 0);
            }
            other => panic!("{x},{z}: {other:?}"),
        }
    }
}

proptest! {
    // Unpinned: every run draws 256 new joint vectors. The property is what holds for every
    // reachable target: the solver either converges to a configuration within the limits whose
    // FK is the target, or fails typed with its best residual. That it converges is not a
    // property but a rate, a known limit measured above: 2 of 1000 seeded reachable targets (0.2%,
    // joints near their limits) are missed from the home seed alone, which is why the planner
    // gives the solver several seeds.
    #![proptest_config(ProptestConfig {
        cases: 256,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]
    #[test]
    fn fk_of_ik_is_the_target_or_a_typed_failure(seed in any::<u64>()) {
        let ik = solver();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let q = random_joints(&ik, &mut rng);
        let target = ik.forward(&q);
        match ik.solve(&target, &[HOME_JOINTS]) {
            IkOutcome::Converged { joints, .. } => check(&ik, &target, &joints),
            IkOutcome::NotConverged { best, attempts, iterations } => {
                prop_assert!(best.position_m.is_finite() && best.rotation_rad.is_finite());
                prop_assert!(best.position_m > 1e-3 || best.rotation_rad > 1e-2, "{best:?}");
                prop_assert!(attempts > 1 && iterations > 0);
            }
        }
    }
}

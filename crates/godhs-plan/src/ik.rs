//! Inverse kinematics of the Panda on a fixed base pose: Levenberg-Marquardt (damped least
//! squares with adaptive damping), projected onto the official joint limits, with seeded random
//! restarts (paper Sec. III-B, stage 4, citing [26]).
//!
//! Forward kinematics and the Jacobian are the robot model's own
//! ([`godhs_robot::PandaChain`], read once from the URDF into fixed-size transforms), so
//! one iteration (forward kinematics, the 6 x 7 Jacobian and a 7 x 7 Cholesky solve) allocates
//! nothing.
//!
//! One attempt from a seed `q`:
//! - error `e = [p* - p(q); w_rot log(R* R(q)^T)]` (position in metres, orientation as a rotation
//!   vector scaled by `w_rot`, both in the arm-base frame);
//! - step `dq = (J^T J + lambda I)^-1 J^T e` with the Jacobian rows weighted the same way;
//! - accept when the weighted error shrinks (`lambda /= 3`), else reject and raise `lambda`
//!   (`lambda *= 4`); after a step, clamp `q` into the limits;
//! - stop when the position error is within `tol_pos_m` and the orientation error within
//!   `tol_rot_rad`, or after `max_iterations`, or when `lambda` grows past 1e8 (stalled).
//!
//! Attempts run from the given seeds first, then from configurations drawn uniformly within the
//! limits by a generator seeded from [`IkConfig::seed`], up to [`IkConfig::restarts`]. The
//! outcome is typed: [`IkOutcome::Converged`] with the joints and residuals, or
//! [`IkOutcome::NotConverged`] with the best residuals met. Every call is bounded by
//! `(seeds + restarts) * max_iterations` iterations.
//!
//! Why not a crate: `levenberg-marquardt` 0.15 is built on nalgebra 0.34 (we use 0.35) and has no
//! box constraints; `k` 0.32 pulls nalgebra 0.30 and an older urdf-rs. The solver here is small.

// Joint loops index several parallel 7-arrays (q, limits, axes) at once; ranges read clearer.
#![allow(clippy::needless_range_loop)]

use nalgebra::{Isometry3, Matrix6x1, SMatrix, SVector, Translation3, UnitQuaternion};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use godhs_robot::{PandaChain, PandaModel};

/// Joint vector.
pub type Joints = [f64; 7];

/// Solver settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct IkConfig {
    /// Position tolerance, metres.
    pub tol_pos_m: f64,
    /// Orientation tolerance, radians.
    pub tol_rot_rad: f64,
    /// Iterations per attempt.
    pub max_iterations: usize,
    /// Random restarts after the given seeds.
    pub restarts: usize,
    /// Weight of the orientation error against the position error, metres per radian.
    pub rot_weight_m: f64,
    /// Initial damping.
    pub lambda0: f64,
    /// Seed of the restart generator.
    pub seed: u64,
}

impl Default for IkConfig {
    fn default() -> Self {
        Self {
            tol_pos_m: 1e-3,
            tol_rot_rad: 1e-2,
            max_iterations: 60,
            restarts: 40,
            rot_weight_m: 0.3,
            lambda0: 1e-2,
            seed: 0x5eed,
        }
    }
}

/// Residuals of a solution.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Residuals {
    /// Position error, metres.
    pub position_m: f64,
    /// Orientation error, radians.
    pub rotation_rad: f64,
}

/// What IK found.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "outcome", rename_all = "snake_case")]
pub enum IkOutcome {
    /// Within tolerance and within the joint limits.
    Converged {
        /// The joints.
        joints: Joints,
        /// Its residuals.
        residuals: Residuals,
        /// Attempts used (1 = the first seed).
        attempts: usize,
        /// Iterations used over all attempts.
        iterations: usize,
    },
    /// No attempt reached the tolerances.
    NotConverged {
        /// The best residuals met (smallest weighted error).
        best: Residuals,
        /// Attempts made.
        attempts: usize,
        /// Iterations made.
        iterations: usize,
    },
}

impl IkOutcome {
    /// The joints, when converged.
    pub fn joints(&self) -> Option<Joints> {
        match self {
            Self::Converged { joints, .. } => Some(*joints),
            Self::NotConverged { .. } => None,
        }
    }

    /// Iterations spent.
    pub fn iterations(&self) -> usize {
        match self {
            Self::Converged { iterations, .. } | Self::NotConverged { iterations, .. } => {
                *iterations
            }
        }
    }
}

/// The IK solver for the Panda's chain ([`godhs_robot::PandaChain`]).
#[derive(Debug, Clone)]
pub struct PandaIk {
    chain: PandaChain,
    lower: Joints,
    upper: Joints,
    /// Solver settings.
    pub config: IkConfig,
}

impl PandaIk {
    /// The solver for a kinematic model.
    pub fn new(model: &PandaModel, config: IkConfig) -> Self {
        let chain = model.chain().clone();
        let (lower, upper) = chain.limits();
        Self { chain, lower, upper, config }
    }

    /// The official joint limits `(lower, upper)`.
    pub fn limits(&self) -> (Joints, Joints) {
        (self.lower, self.upper)
    }

    /// Pose of `panda_hand` in the arm-base frame.
    pub fn forward(&self, q: &Joints) -> Isometry3<f64> {
        self.chain.forward(q)
    }

    /// Hand pose and weighted Jacobian (linear rows, then angular rows times `w`).
    #[cfg(test)]
    fn forward_jacobian(&self, q: &Joints, w: f64) -> (Isometry3<f64>, SMatrix<f64, 6, 7>) {
        self.chain.forward_jacobian(q, w)
    }

    fn error(target: &Isometry3<f64>, t: &Isometry3<f64>, w: f64) -> (Matrix6x1<f64>, Residuals) {
        let dp = target.translation.vector - t.translation.vector;
        let dr = (target.rotation * t.rotation.inverse()).scaled_axis();
        let e = Matrix6x1::new(dp.x, dp.y, dp.z, w * dr.x, w * dr.y, w * dr.z);
        (e, Residuals { position_m: dp.norm(), rotation_rad: dr.norm() })
    }

    fn clamp(&self, q: &mut Joints) {
        for k in 0..7 {
            q[k] = q[k].clamp(self.lower[k], self.upper[k]);
        }
    }

    fn within(&self, r: &Residuals) -> bool {
        r.position_m <= self.config.tol_pos_m && r.rotation_rad <= self.config.tol_rot_rad
    }

    /// One attempt from `seed`: the final joints, residuals and iterations.
    ///
    /// A rejected step leaves `q`, its Jacobian and its error as they were, so the normal
    /// equations' `J^T J` and `J^T e` are kept until a step is accepted, and an accepted step's
    /// Jacobian reuses the joint rotations of its trial pass: the same numbers as computing each
    /// afresh, with less work in the stalls that most failing attempts end in.
    fn attempt(&self, target: &Isometry3<f64>, seed: Joints) -> (Joints, Residuals, f64, usize) {
        let w = self.config.rot_weight_m;
        let mut q = seed;
        self.clamp(&mut q);
        let (mut t, mut jac) = self.chain.forward_jacobian_with(&self.chain.joint_rotations(&q), w);
        let (mut e, mut res) = Self::error(target, &t, w);
        let mut cost = e.norm_squared();
        let mut lambda = self.config.lambda0;
        let mut iters = 0;
        let mut normal: Option<(SMatrix<f64, 7, 7>, SVector<f64, 7>)> = None;
        while iters < self.config.max_iterations && !self.within(&res) && lambda < 1e8 {
            iters += 1;
            let (jtj, g) = *normal.get_or_insert_with(|| {
                let jt = jac.transpose();
                (jt * jac, jt * e)
            });
            let mut a = jtj;
            for k in 0..7 {
                a[(k, k)] += lambda;
            }
            let Some(chol) = a.cholesky() else {
                lambda *= 4.0;
                continue;
            };
            let dq = chol.solve(&g);
            let mut q2 = q;
            for k in 0..7 {
                q2[k] += dq[k];
            }
            self.clamp(&mut q2);
            let rotations = self.chain.joint_rotations(&q2);
            let t2 = self.chain.forward_with(&rotations);
            let (e2, res2) = Self::error(target, &t2, w);
            let cost2 = e2.norm_squared();
            if cost2 < cost {
                q = q2;
                cost = cost2;
                e = e2;
                res = res2;
                (t, jac) = self.chain.forward_jacobian_with(&rotations, w);
                normal = None;
                lambda = (lambda / 3.0).max(1e-7);
            } else {
                lambda *= 4.0;
            }
        }
        let _ = t;
        (q, res, cost, iters)
    }

    /// Solves for a hand pose in the arm-base frame, trying `seeds` first, then seeded random
    /// restarts.
    pub fn solve(&self, target: &Isometry3<f64>, seeds: &[Joints]) -> IkOutcome {
        self.solve_accepting(target, seeds, |_| true).0
    }

    /// Like [`Self::solve`], but a converged solution that `accept` refuses (one that collides,
    /// say) does not end the search: the next seed or restart is tried. Also returns how many
    /// converged solutions were refused.
    pub fn solve_accepting(
        &self,
        target: &Isometry3<f64>,
        seeds: &[Joints],
        mut accept: impl FnMut(&Joints) -> bool,
    ) -> (IkOutcome, usize) {
        let mut refused = 0;
        let finite = target.translation.vector.iter().all(|v| v.is_finite())
            && target.rotation.coords.iter().all(|v| v.is_finite());
        if !finite {
            let nan = Residuals { position_m: f64::INFINITY, rotation_rad: f64::INFINITY };
            return (IkOutcome::NotConverged { best: nan, attempts: 0, iterations: 0 }, 0);
        }
        let mut rng = ChaCha8Rng::seed_from_u64(self.config.seed);
        let mut best: Option<(f64, Residuals)> = None;
        let mut iterations = 0;
        let total = seeds.len() + self.config.restarts;
        for n in 0..total {
            let seed = match seeds.get(n) {
                Some(s) => *s,
                None => {
                    let mut q = [0.0; 7];
                    for k in 0..7 {
                        q[k] = rng.random_range(self.lower[k]..=self.upper[k]);
                    }
                    q
                }
            };
            let (q, res, cost, it) = self.attempt(target, seed);
            iterations += it;
            if self.within(&res) {
                if accept(&q) {
                    let out = IkOutcome::Converged {
                        joints: q,
                        residuals: res,
                        attempts: n + 1,
                        iterations,
                    };
                    return (out, refused);
                }
                refused += 1;
                continue;
            }
            if best.is_none_or(|(c, _)| cost < c) {
                best = Some((cost, res));
            }
        }
        let best = best.map_or(
            Residuals { position_m: f64::INFINITY, rotation_rad: f64::INFINITY },
            |(_, r)| r,
        );
        (IkOutcome::NotConverged { best, attempts: total, iterations }, refused)
    }
}

/// Builds an isometry from a translation and a quaternion (for callers without nalgebra).
pub fn isometry(p: [f64; 3], rotation: UnitQuaternion<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::new(p[0], p[1], p[2]), rotation)
}

#[cfg(test)]
mod tests {
    use super::*;
    use godhs_robot::HOME_JOINTS;

    fn solver() -> PandaIk {
        PandaIk::new(&PandaModel::load().unwrap(), IkConfig::default())
    }

    #[test]
    fn solves_a_pose_near_home() {
        let ik = solver();
        let q = [0.2, -0.6, 0.1, -2.1, 0.2, 1.6, 0.9];
        let target = ik.forward(&q);
        let out = ik.solve(&target, &[HOME_JOINTS]);
        let sol = out.joints().expect("converged");
        let t = ik.forward(&sol);
        assert!((t.translation.vector - target.translation.vector).norm() <= 1e-3);
        assert!(t.rotation.angle_to(&target.rotation) <= 1e-2);
    }

    /// The attempt as first written: every iteration forms the normal equations afresh and an
    /// accepted step recomputes its forward pass for the Jacobian.
    fn attempt_afresh(
        ik: &PandaIk,
        target: &Isometry3<f64>,
        seed: Joints,
    ) -> (Joints, Residuals, f64, usize) {
        let w = ik.config.rot_weight_m;
        let mut q = seed;
        ik.clamp(&mut q);
        let (mut _t, mut jac) = ik.forward_jacobian(&q, w);
        let (mut e, mut res) = PandaIk::error(target, &_t, w);
        let mut cost = e.norm_squared();
        let mut lambda = ik.config.lambda0;
        let mut iters = 0;
        while iters < ik.config.max_iterations && !ik.within(&res) && lambda < 1e8 {
            iters += 1;
            let jt = jac.transpose();
            let mut a: SMatrix<f64, 7, 7> = jt * jac;
            for k in 0..7 {
                a[(k, k)] += lambda;
            }
            let g: SVector<f64, 7> = jt * e;
            let Some(chol) = a.cholesky() else {
                lambda *= 4.0;
                continue;
            };
            let dq = chol.solve(&g);
            let mut q2 = q;
            for k in 0..7 {
                q2[k] += dq[k];
            }
            ik.clamp(&mut q2);
            let t2 = ik.forward(&q2);
            let (e2, res2) = PandaIk::error(target, &t2, w);
            let cost2 = e2.norm_squared();
            if cost2 < cost {
                q = q2;
                cost = cost2;
                e = e2;
                res = res2;
                (_t, jac) = ik.forward_jacobian(&q, w);
                lambda = (lambda / 3.0).max(1e-7);
            } else {
                lambda *= 4.0;
            }
        }
        (q, res, cost, iters)
    }

    #[test]
    fn an_attempt_gives_the_afresh_attempts_numbers_to_the_bit() {
        // Reachable targets (forward kinematics of random configurations), targets beyond reach
        // and ones at the limits, from random seeds: the same joints, residuals, cost and
        // iterations, bit for bit.
        let ik = solver();
        let (lower, upper) = ik.limits();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let draw = |rng: &mut ChaCha8Rng| -> Joints {
            std::array::from_fn(|k| rng.random_range(lower[k]..=upper[k]))
        };
        for case in 0..400 {
            let target = match case % 3 {
                0 => ik.forward(&draw(&mut rng)),
                1 => isometry(
                    [
                        rng.random_range(-1.5..1.5),
                        rng.random_range(-1.5..1.5),
                        rng.random_range(-0.5..1.5),
                    ],
                    UnitQuaternion::from_euler_angles(rng.random_range(-3.0..3.0), 0.4, 1.0),
                ),
                _ => ik.forward(&upper),
            };
            let seed = draw(&mut rng);
            let a = ik.attempt(&target, seed);
            let b = attempt_afresh(&ik, &target, seed);
            assert_eq!(a.0.map(f64::to_bits), b.0.map(f64::to_bits), "case {case}");
            assert_eq!(a.1.position_m.to_bits(), b.1.position_m.to_bits(), "case {case}");
            assert_eq!(a.1.rotation_rad.to_bits(), b.1.rotation_rad.to_bits(), "case {case}");
            assert_eq!((a.2.to_bits(), a.3), (b.2.to_bits(), b.3), "case {case}");
        }
    }

    #[test]
    fn far_target_is_a_typed_failure() {
        let ik = solver();
        let target = isometry([3.0, 0.0, 0.5], UnitQuaternion::identity());
        match ik.solve(&target, &[HOME_JOINTS]) {
            IkOutcome::NotConverged { best, attempts, .. } => {
                assert!(best.position_m > 1.0);
                assert_eq!(attempts, 1 + IkConfig::default().restarts);
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn non_finite_target_is_rejected_without_iterating() {
        let ik = solver();
        let target = isometry([f64::NAN, 0.0, 0.5], UnitQuaternion::identity());
        assert_eq!(ik.solve(&target, &[HOME_JOINTS]).iterations(), 0);
    }
}

//! The robot: a Franka Emika Panda on an omnidirectional base, and the hand camera.
//!
//! The Panda's kinematic chain (panda_link0 -> panda_hand) is read from the official URDF that
//! ships in `robot/panda.urdf` (Apache-2.0); joint limits are the URDF's `safety_controller` soft
//! limits, the official ones, and joint speeds its `limit velocity`. The arm's base
//! (`panda_link0`) sits [`ARM_MOUNT`] in front of and above the base's centre (the DARKO robot
//! carries its Panda on top of the RB-KAIROS). The camera (the paper's RealSense D435) sits
//! [`CAMERA_OFFSET_M`] along the hand's z axis and looks along it; its image "up" is the hand's x
//! axis. Camera frames in godhs look along their local +x with +z up.
//!
//! Forward kinematics and the geometric Jacobian are written directly on nalgebra (a 7-joint
//! serial chain); inverse kinematics belongs to the planner.

use nalgebra::{Isometry3, SMatrix, Translation3, Unit, UnitQuaternion, Vector3};

/// The URDF text, compiled in.
pub const PANDA_URDF: &str = include_str!("../robot/panda.urdf");

/// Where `panda_link0` sits on the base: metres forward, left and up from the base's centre on
/// the floor.
pub const ARM_MOUNT: [f64; 3] = [0.2, 0.0, 0.6];

/// Camera position along the hand's z axis from `panda_hand`, metres.
pub const CAMERA_OFFSET_M: f64 = 0.05;

/// The Panda's "ready" configuration, radians.
pub const HOME_JOINTS: [f64; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

/// Why the robot model could not be built.
#[derive(Debug, thiserror::Error)]
pub enum RobotModelError {
    /// The URDF could not be parsed.
    #[error("cannot parse the Panda URDF: {0}")]
    Urdf(String),
    /// The chain from `panda_link0` to `panda_hand` is not as expected.
    #[error(
        "the URDF has no serial chain of 7 revolute joints from panda_link0 to panda_hand ({0})"
    )]
    Chain(String),
}

/// One joint of the chain: its fixed origin transform, then a rotation about `axis`.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainJoint {
    /// Joint name from the URDF.
    pub name: String,
    /// Transform from the parent link to the joint frame.
    pub origin: Isometry3<f64>,
    /// Rotation axis in the joint frame (`None` for a fixed joint).
    pub axis: Option<Vector3<f64>>,
    /// Official (soft) limits `(lower, upper)`, radians.
    pub limits: (f64, f64),
    /// Rated speed, rad/s.
    pub max_speed_radps: f64,
}

/// The Panda's kinematic chain from `panda_link0` to `panda_hand`.
#[derive(Debug, Clone, PartialEq)]
pub struct PandaModel {
    /// Joints in order from the base, fixed joints included.
    pub joints: Vec<ChainJoint>,
    chain: PandaChain,
}

fn rpy_to_quat(rpy: [f64; 3]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2])
}

impl PandaModel {
    /// Reads the chain from the compiled-in URDF.
    pub fn load() -> Result<Self, RobotModelError> {
        Self::from_urdf(PANDA_URDF)
    }

    /// Reads the chain from URDF text.
    pub fn from_urdf(text: &str) -> Result<Self, RobotModelError> {
        let robot =
            urdf_rs::read_from_string(text).map_err(|e| RobotModelError::Urdf(e.to_string()))?;
        let mut joints = Vec::new();
        let mut link = "panda_link0".to_owned();
        while link != "panda_hand" {
            let Some(j) = robot.joints.iter().find(|j| j.parent.link == link) else {
                return Err(RobotModelError::Chain(format!("no joint leaves {link}")));
            };
            let o = &j.origin;
            let origin = Isometry3::from_parts(
                Translation3::new(o.xyz.0[0], o.xyz.0[1], o.xyz.0[2]),
                rpy_to_quat(o.rpy.0),
            );
            let revolute = matches!(j.joint_type, urdf_rs::JointType::Revolute);
            let limits = match (&j.safety_controller, revolute) {
                (Some(s), true) => (s.soft_lower_limit, s.soft_upper_limit),
                (None, true) => (j.limit.lower, j.limit.upper),
                _ => (0.0, 0.0),
            };
            joints.push(ChainJoint {
                name: j.name.clone(),
                origin,
                axis: revolute
                    .then(|| Vector3::new(j.axis.xyz.0[0], j.axis.xyz.0[1], j.axis.xyz.0[2])),
                limits,
                max_speed_radps: j.limit.velocity,
            });
            link = j.child.link.clone();
            if joints.len() > 32 {
                return Err(RobotModelError::Chain("the chain does not end".into()));
            }
        }
        let dof = joints.iter().filter(|j| j.axis.is_some()).count();
        if dof != 7 {
            return Err(RobotModelError::Chain(format!("{dof} revolute joints")));
        }
        let chain = PandaChain::new(&joints);
        Ok(Self { joints, chain })
    }

    /// The revolute joints' limits, in order.
    pub fn limits(&self) -> Vec<(f64, f64)> {
        self.joints.iter().filter(|j| j.axis.is_some()).map(|j| j.limits).collect()
    }

    /// `Ok` when every joint of `q` is finite and within its limits, else the first that is not
    /// (what a robot refuses before it moves).
    pub fn check_limits(&self, q: &[f64; 7]) -> Result<(), crate::robot::ActionError> {
        for (k, ((lo, hi), v)) in self.limits().iter().zip(q).enumerate() {
            if !v.is_finite() || v < lo || v > hi {
                return Err(crate::robot::ActionError::JointLimit {
                    joint: k,
                    value: *v,
                    lower: *lo,
                    upper: *hi,
                });
            }
        }
        Ok(())
    }

    /// The revolute joints' rated speeds, in order.
    pub fn max_speeds(&self) -> Vec<f64> {
        self.joints.iter().filter(|j| j.axis.is_some()).map(|j| j.max_speed_radps).collect()
    }

    /// Whether `q` lies within the official limits.
    pub fn within_limits(&self, q: &[f64; 7]) -> bool {
        self.limits().iter().zip(q).all(|((lo, hi), v)| *v >= *lo && *v <= *hi)
    }

    /// The chain in fixed-size form, for forward kinematics and the Jacobian.
    pub fn chain(&self) -> &PandaChain {
        &self.chain
    }

    /// Pose of `panda_hand` in the `panda_link0` frame.
    pub fn forward(&self, q: &[f64; 7]) -> Isometry3<f64> {
        self.chain.forward(q)
    }

    /// Hand pose and the geometric Jacobian (6 x 7: linear rows, then angular), both in the
    /// `panda_link0` frame.
    pub fn forward_with_jacobian(&self, q: &[f64; 7]) -> (Isometry3<f64>, SMatrix<f64, 6, 7>) {
        self.chain.forward_jacobian(q, 1.0)
    }
}

/// The Panda's chain in fixed-size form (fixed joints folded into the transform before each
/// revolute joint), so forward kinematics and the Jacobian allocate nothing: the one
/// implementation the simulator's camera and the planner's IK share.
#[derive(Debug, Clone, PartialEq)]
pub struct PandaChain {
    /// Fixed transform before each revolute joint.
    pre: [Isometry3<f64>; 7],
    /// Unit axis of each revolute joint in its frame.
    axes: [Unit<Vector3<f64>>; 7],
    /// Fixed transform after the last revolute joint up to `panda_hand`.
    tool: Isometry3<f64>,
    lower: [f64; 7],
    upper: [f64; 7],
}

// Joint loops index several parallel 7-arrays (frames, axes, q) at once.
#[allow(clippy::needless_range_loop)]
impl PandaChain {
    fn new(joints: &[ChainJoint]) -> Self {
        let mut pre = [Isometry3::identity(); 7];
        let mut axes = [Vector3::z_axis(); 7];
        let (mut lower, mut upper) = ([0.0; 7], [0.0; 7]);
        let mut acc = Isometry3::identity();
        let mut k = 0;
        for j in joints {
            acc *= j.origin;
            if let Some(axis) = j.axis {
                if k < 7 {
                    pre[k] = acc;
                    axes[k] = Unit::new_normalize(axis);
                    (lower[k], upper[k]) = j.limits;
                }
                k += 1;
                acc = Isometry3::identity();
            }
        }
        Self { pre, axes, tool: acc, lower, upper }
    }

    /// The official joint limits `(lower, upper)`.
    pub fn limits(&self) -> ([f64; 7], [f64; 7]) {
        (self.lower, self.upper)
    }

    /// Pose of `panda_hand` in the `panda_link0` frame.
    pub fn forward(&self, q: &[f64; 7]) -> Isometry3<f64> {
        self.forward_with(&self.joint_rotations(q))
    }

    /// The rotation of each joint at `q` (about its axis, in its frame): what a forward pass
    /// turns by, for passes at the same `q` that reuse them ([`Self::forward_with`],
    /// [`Self::forward_jacobian_with`]: the same results as from `q`, to the bit).
    pub fn joint_rotations(&self, q: &[f64; 7]) -> [UnitQuaternion<f64>; 7] {
        std::array::from_fn(|k| UnitQuaternion::from_axis_angle(&self.axes[k], q[k]))
    }

    /// [`Self::forward`] from the joints' rotations ([`Self::joint_rotations`]).
    pub fn forward_with(&self, rotations: &[UnitQuaternion<f64>; 7]) -> Isometry3<f64> {
        let mut t = Isometry3::identity();
        for k in 0..7 {
            t = t * self.pre[k] * rotations[k];
        }
        t * self.tool
    }

    /// The frames of `panda_link0` .. `panda_link7` and `panda_hand` (index 8) in the
    /// `panda_link0` frame.
    pub fn link_frames(&self, q: &[f64; 7]) -> [Isometry3<f64>; 9] {
        let mut out = [Isometry3::identity(); 9];
        let mut t = Isometry3::identity();
        for k in 0..7 {
            t = t * self.pre[k] * UnitQuaternion::from_axis_angle(&self.axes[k], q[k]);
            out[k + 1] = t;
        }
        out[8] = t * self.tool;
        out
    }

    /// Hand pose and the Jacobian with its angular rows weighted by `w` (1: the geometric
    /// Jacobian; linear rows, then angular).
    pub fn forward_jacobian(&self, q: &[f64; 7], w: f64) -> (Isometry3<f64>, SMatrix<f64, 6, 7>) {
        self.forward_jacobian_with(&self.joint_rotations(q), w)
    }

    /// [`Self::forward_jacobian`] from the joints' rotations ([`Self::joint_rotations`]).
    pub fn forward_jacobian_with(
        &self,
        rotations: &[UnitQuaternion<f64>; 7],
        w: f64,
    ) -> (Isometry3<f64>, SMatrix<f64, 6, 7>) {
        let mut t = Isometry3::identity();
        let mut origins = [Vector3::zeros(); 7];
        let mut zs = [Vector3::zeros(); 7];
        for k in 0..7 {
            t *= self.pre[k];
            origins[k] = t.translation.vector;
            zs[k] = t.rotation * self.axes[k].into_inner();
            t *= rotations[k];
        }
        t *= self.tool;
        let p = t.translation.vector;
        let mut jac = SMatrix::<f64, 6, 7>::zeros();
        for k in 0..7 {
            let lin = zs[k].cross(&(p - origins[k]));
            for r in 0..3 {
                jac[(r, k)] = lin[r];
                jac[(r + 3, k)] = w * zs[k][r];
            }
        }
        (t, jac)
    }
}

/// The robot's full state: base pose and arm joints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotState {
    /// Base pose on the floor.
    pub base: godhs_scene::Pose2,
    /// Arm joints, radians.
    pub joints: [f64; 7],
}

/// Pose of `panda_link0` in the world for a base pose.
pub fn arm_base_in_world(base: godhs_scene::Pose2) -> Isometry3<f64> {
    let m = base.transform(godhs_scene::Point2::new(ARM_MOUNT[0], ARM_MOUNT[1]));
    Isometry3::from_parts(
        Translation3::new(m.x, m.y, ARM_MOUNT[2]),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), base.yaw_rad),
    )
}

/// The camera frame (looking along local +x, +z up) from the hand frame: the optical axis is the
/// hand's z axis and the image "up" its x axis.
pub fn camera_from_hand(hand: Isometry3<f64>) -> Isometry3<f64> {
    let offset = Translation3::new(0.0, 0.0, CAMERA_OFFSET_M);
    // Columns are the camera axes in the hand frame: x (forward) = z_h, z (up) = x_h, and
    // y = z cross x = x_h cross z_h = -y_h, which keeps the frame right-handed.
    let m = nalgebra::Matrix3::new(0.0, 0.0, 1.0, 0.0, -1.0, 0.0, 1.0, 0.0, 0.0);
    let r = UnitQuaternion::from_matrix(&m);
    hand * offset * r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn urdf_chain_has_seven_joints_and_official_limits() {
        let m = PandaModel::load().unwrap();
        let limits = m.limits();
        assert_eq!(limits.len(), 7);
        assert_eq!(limits[0], (-2.8973, 2.8973));
        assert_eq!(limits[3], (-3.0718, -0.0698));
        assert_eq!(limits[5], (-0.0175, 3.7525));
        assert!(m.within_limits(&HOME_JOINTS));
    }

    #[test]
    fn zero_configuration_reaches_the_known_flange_height() {
        // With all joints at zero the Panda stands upright: hand at x = 0.088, z = 0.333 + 0.316
        // + 0.384 - 0.107 (link 7 points down after joint 7's frame) per the URDF offsets.
        let m = PandaModel::load().unwrap();
        let t = m.forward(&[0.0; 7]);
        let p = t.translation.vector;
        assert!((p.x - 0.088).abs() < 1e-6, "{p}");
        assert!(p.y.abs() < 1e-6, "{p}");
        assert!((p.z - (0.333 + 0.316 + 0.384 - 0.107)).abs() < 1e-6, "{p}");
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let m = PandaModel::load().unwrap();
        let q = [0.3, -0.5, 0.2, -2.0, 0.1, 1.7, 0.5];
        let (t, jac) = m.forward_with_jacobian(&q);
        for c in 0..7 {
            let mut q2 = q;
            q2[c] += 1e-6;
            let p2 = m.forward(&q2).translation.vector;
            let dp = (p2 - t.translation.vector) / 1e-6;
            for r in 0..3 {
                assert!((dp[r] - jac[(r, c)]).abs() < 1e-4, "joint {c} row {r}");
            }
        }
    }

    #[test]
    fn the_fixed_size_chain_matches_a_walk_over_the_urdf_joints() {
        // The reference: every URDF joint in turn, fixed ones included, nothing folded.
        let m = PandaModel::load().unwrap();
        for q in [[0.0; 7], HOME_JOINTS, [0.4, -0.3, 0.2, -1.9, 0.3, 1.4, -0.6]] {
            let mut t = Isometry3::identity();
            let mut k = 0;
            for j in &m.joints {
                t *= j.origin;
                if let Some(axis) = j.axis {
                    t *= UnitQuaternion::from_axis_angle(&Unit::new_normalize(axis), q[k]);
                    k += 1;
                }
            }
            let c = m.forward(&q);
            assert!((t.translation.vector - c.translation.vector).norm() < 1e-12);
            assert!(t.rotation.angle_to(&c.rotation) < 1e-12);
        }
    }

    #[test]
    fn camera_looks_along_the_hand_z_axis() {
        let hand = Isometry3::identity();
        let cam = camera_from_hand(hand);
        let fwd = cam.rotation * Vector3::x();
        assert!((fwd - Vector3::z()).norm() < 1e-9);
        assert!((cam.rotation.to_rotation_matrix().matrix().determinant() - 1.0).abs() < 1e-9);
    }
}

//! The messages and action parts a robot speaks: poses to drive to, joint trajectories for the
//! arm, joint states, point clouds, the simulated clock (ROS 2 Jazzy, field for field).
//!
//! Action goals, results and feedback are plain structs (an action is not a message type of its
//! own in ROS 2; `ros2-client` wraps them in the action's goal, result and feedback services and
//! topics), with the action's `.action` sections as their field order.

use serde::{Deserialize, Serialize};

use crate::messages::{Duration, Header, Pose, Quaternion, Time, Transform, Vector3};
use crate::schema::ros_message;

/// `geometry_msgs/msg/PoseStamped`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseStamped {
    /// When, and the pose's frame.
    pub header: Header,
    /// The pose.
    pub pose: Pose,
}
ros_message!(
    PoseStamped,
    "geometry_msgs",
    "PoseStamped",
    "std_msgs/Header header\ngeometry_msgs/Pose pose\n",
    [Header, Pose]
);

impl PoseStamped {
    /// A planar pose `(x, y, yaw)` in `frame` at `stamp`.
    pub fn planar(frame: &str, stamp: Time, x: f64, y: f64, yaw_rad: f64) -> PoseStamped {
        PoseStamped {
            header: Header { stamp, frame_id: frame.to_owned() },
            pose: Pose {
                position: crate::messages::Point { x, y, z: 0.0 },
                orientation: Quaternion::from_yaw(yaw_rad),
            },
        }
    }
}

/// `nav_msgs/msg/Path`: poses in order (the route the base has driven).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PathMsg {
    /// When, and the poses' frame.
    pub header: Header,
    /// The poses, in order.
    pub poses: Vec<PoseStamped>,
}
ros_message!(
    PathMsg,
    "nav_msgs",
    "Path",
    "std_msgs/Header header\ngeometry_msgs/PoseStamped[] poses\n",
    [Header, PoseStamped]
);

/// `geometry_msgs/msg/Twist`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Twist {
    /// Linear velocity.
    pub linear: Vector3,
    /// Angular velocity.
    pub angular: Vector3,
}
ros_message!(
    Twist,
    "geometry_msgs",
    "Twist",
    "geometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular\n",
    [Vector3]
);

/// `rosgraph_msgs/msg/Clock`: what `/clock` carries when `use_sim_time` is on.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Clock {
    /// The simulated time.
    pub clock: Time,
}
ros_message!(Clock, "rosgraph_msgs", "Clock", "builtin_interfaces/Time clock\n", [Time]);

/// `sensor_msgs/msg/JointState`: what `/joint_states` carries.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct JointState {
    /// When.
    pub header: Header,
    /// Joint names.
    pub name: Vec<String>,
    /// Positions, radians (or metres for prismatic joints).
    pub position: Vec<f64>,
    /// Velocities (may be empty).
    pub velocity: Vec<f64>,
    /// Efforts (may be empty).
    pub effort: Vec<f64>,
}
ros_message!(
    JointState,
    "sensor_msgs",
    "JointState",
    "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort\n",
    [Header]
);

/// `sensor_msgs/msg/PointField`: one field of a point cloud's points.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct PointField {
    /// Field name (`x`, `y`, `z`, ...).
    pub name: String,
    /// Byte offset in a point.
    pub offset: u32,
    /// One of the `POINT_FIELD_*` data types.
    pub datatype: u8,
    /// Elements in the field.
    pub count: u32,
}
ros_message!(
    PointField,
    "sensor_msgs",
    "PointField",
    "uint8 INT8=1\nuint8 UINT8=2\nuint8 INT16=3\nuint8 UINT16=4\nuint8 INT32=5\nuint8 UINT32=6\nuint8 FLOAT32=7\nuint8 FLOAT64=8\nstring name\nuint32 offset\nuint8 datatype\nuint32 count\n",
    []
);

/// `PointField` data type of a 32-bit float.
pub const POINT_FIELD_FLOAT32: u8 = 7;
/// `PointField` data type of a 64-bit float.
pub const POINT_FIELD_FLOAT64: u8 = 8;

/// `sensor_msgs/msg/PointCloud2`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PointCloud2 {
    /// When, and the points' frame.
    pub header: Header,
    /// Rows (1 for an unordered cloud).
    pub height: u32,
    /// Points per row.
    pub width: u32,
    /// The layout of a point.
    pub fields: Vec<PointField>,
    /// Whether the data is big endian.
    pub is_bigendian: bool,
    /// Bytes per point.
    pub point_step: u32,
    /// Bytes per row.
    pub row_step: u32,
    /// The points.
    pub data: Vec<u8>,
    /// Whether every point is finite.
    pub is_dense: bool,
}
ros_message!(
    PointCloud2,
    "sensor_msgs",
    "PointCloud2",
    "std_msgs/Header header\nuint32 height\nuint32 width\nsensor_msgs/PointField[] fields\nbool is_bigendian\nuint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense\n",
    [Header, PointField]
);

/// Why a point cloud cannot be read as points.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CloudError {
    /// A field the reader needs is missing or not a float.
    #[error("the cloud has no float32 or float64 field `{0}`")]
    MissingField(&'static str),
    /// The sizes do not add up.
    #[error("the cloud's sizes disagree: {0}")]
    Sizes(String),
}

impl PointCloud2 {
    /// An unordered little-endian cloud of `points` (`x`, `y`, `z` as float32).
    pub fn from_points(header: Header, points: &[[f64; 3]]) -> PointCloud2 {
        let fields = ["x", "y", "z"]
            .iter()
            .enumerate()
            .map(|(i, n)| PointField {
                name: (*n).to_owned(),
                offset: 4 * i as u32,
                datatype: POINT_FIELD_FLOAT32,
                count: 1,
            })
            .collect();
        let mut data = Vec::with_capacity(points.len() * 12);
        for p in points {
            for v in p {
                data.extend_from_slice(&(*v as f32).to_le_bytes());
            }
        }
        let width = u32::try_from(points.len()).unwrap_or(u32::MAX);
        PointCloud2 {
            header,
            height: 1,
            width,
            fields,
            is_bigendian: false,
            point_step: 12,
            row_step: width.saturating_mul(12),
            data,
            is_dense: points.iter().all(|p| p.iter().all(|v| v.is_finite())),
        }
    }

    /// The cloud's `(x, y, z)` points (float32 or float64 fields, either byte order); points with
    /// a coordinate that is not finite are left out.
    pub fn points(&self) -> Result<Vec<[f64; 3]>, CloudError> {
        let field = |name: &'static str| {
            self.fields
                .iter()
                .find(|f| f.name == name)
                .filter(|f| matches!(f.datatype, POINT_FIELD_FLOAT32 | POINT_FIELD_FLOAT64))
                .ok_or(CloudError::MissingField(name))
        };
        let fx = [field("x")?, field("y")?, field("z")?];
        let step = self.point_step as usize;
        let n = self.width as usize * self.height as usize;
        for f in fx {
            let size = if f.datatype == POINT_FIELD_FLOAT32 { 4 } else { 8 };
            if f.offset as usize + size > step {
                return Err(CloudError::Sizes(format!(
                    "field `{}` at offset {} does not fit a point of {step} bytes",
                    f.name, f.offset
                )));
            }
        }
        let rows = self.height as usize;
        let row_step = self.row_step as usize;
        if row_step < self.width as usize * step
            || self.data.len() < rows.saturating_sub(1) * row_step + self.width as usize * step
        {
            return Err(CloudError::Sizes(format!(
                "{} points of {step} bytes in rows of {row_step} bytes need more than the {} bytes of data",
                n,
                self.data.len()
            )));
        }
        let read = |at: usize, datatype: u8| -> f64 {
            let big = self.is_bigendian;
            if datatype == POINT_FIELD_FLOAT32 {
                let b: [u8; 4] = self.data[at..at + 4].try_into().unwrap_or([0; 4]);
                f64::from(if big { f32::from_be_bytes(b) } else { f32::from_le_bytes(b) })
            } else {
                let b: [u8; 8] = self.data[at..at + 8].try_into().unwrap_or([0; 8]);
                if big {
                    f64::from_be_bytes(b)
                } else {
                    f64::from_le_bytes(b)
                }
            }
        };
        let mut out = Vec::with_capacity(n);
        for r in 0..rows {
            for c in 0..self.width as usize {
                let base = r * row_step + c * step;
                let p = fx.map(|f| read(base + f.offset as usize, f.datatype));
                if p.iter().all(|v| v.is_finite()) {
                    out.push(p);
                }
            }
        }
        Ok(out)
    }
}

/// `trajectory_msgs/msg/JointTrajectoryPoint`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct JointTrajectoryPoint {
    /// Positions, one per joint name.
    pub positions: Vec<f64>,
    /// Velocities (empty or one per joint).
    pub velocities: Vec<f64>,
    /// Accelerations (empty or one per joint).
    pub accelerations: Vec<f64>,
    /// Efforts (empty or one per joint).
    pub effort: Vec<f64>,
    /// When the point is to be reached, from the trajectory's start.
    pub time_from_start: Duration,
}
ros_message!(
    JointTrajectoryPoint,
    "trajectory_msgs",
    "JointTrajectoryPoint",
    "float64[] positions\nfloat64[] velocities\nfloat64[] accelerations\nfloat64[] effort\nbuiltin_interfaces/Duration time_from_start\n",
    [Duration]
);

/// `trajectory_msgs/msg/JointTrajectory`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct JointTrajectory {
    /// When to start (zero: now).
    pub header: Header,
    /// The joints, in the order of every point's values.
    pub joint_names: Vec<String>,
    /// The waypoints.
    pub points: Vec<JointTrajectoryPoint>,
}
ros_message!(
    JointTrajectory,
    "trajectory_msgs",
    "JointTrajectory",
    "std_msgs/Header header\nstring[] joint_names\ntrajectory_msgs/JointTrajectoryPoint[] points\n",
    [Header, JointTrajectoryPoint]
);

/// `trajectory_msgs/msg/MultiDOFJointTrajectoryPoint` (godhs sends none).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct MultiDofJointTrajectoryPoint {
    /// Poses.
    pub transforms: Vec<Transform>,
    /// Velocities.
    pub velocities: Vec<Twist>,
    /// Accelerations.
    pub accelerations: Vec<Twist>,
    /// When.
    pub time_from_start: Duration,
}
ros_message!(
    MultiDofJointTrajectoryPoint,
    "trajectory_msgs",
    "MultiDOFJointTrajectoryPoint",
    "geometry_msgs/Transform[] transforms\ngeometry_msgs/Twist[] velocities\ngeometry_msgs/Twist[] accelerations\nbuiltin_interfaces/Duration time_from_start\n",
    [Transform, Twist, Duration]
);

/// `trajectory_msgs/msg/MultiDOFJointTrajectory` (godhs sends an empty one).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct MultiDofJointTrajectory {
    /// When.
    pub header: Header,
    /// Joints.
    pub joint_names: Vec<String>,
    /// Waypoints.
    pub points: Vec<MultiDofJointTrajectoryPoint>,
}
ros_message!(
    MultiDofJointTrajectory,
    "trajectory_msgs",
    "MultiDOFJointTrajectory",
    "std_msgs/Header header\nstring[] joint_names\ntrajectory_msgs/MultiDOFJointTrajectoryPoint[] points\n",
    [Header, MultiDofJointTrajectoryPoint]
);

/// `control_msgs/msg/JointTolerance` (0: the controller's default; -1: none).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct JointTolerance {
    /// Joint.
    pub name: String,
    /// Position tolerance.
    pub position: f64,
    /// Velocity tolerance.
    pub velocity: f64,
    /// Acceleration tolerance.
    pub acceleration: f64,
}
ros_message!(
    JointTolerance,
    "control_msgs",
    "JointTolerance",
    "string name\nfloat64 position\nfloat64 velocity\nfloat64 acceleration\n",
    []
);

/// `control_msgs/msg/JointComponentTolerance` (multi-DOF joints; godhs sends none).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct JointComponentTolerance {
    /// Joint.
    pub joint_name: String,
    /// Which component (1..5: x, y, z, translation, rotation).
    pub component: u16,
    /// Position tolerance.
    pub position: f64,
    /// Velocity tolerance.
    pub velocity: f64,
    /// Acceleration tolerance.
    pub acceleration: f64,
}
ros_message!(
    JointComponentTolerance,
    "control_msgs",
    "JointComponentTolerance",
    "uint16 X_AXIS=1\nuint16 Y_AXIS=2\nuint16 Z_AXIS=3\nuint16 TRANSLATION=4\nuint16 ROTATION=5\nstring joint_name\nuint16 component\nfloat64 position\nfloat64 velocity\nfloat64 acceleration\n",
    []
);

/// The goal of `control_msgs/action/FollowJointTrajectory`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FollowJointTrajectoryGoal {
    /// The trajectory of the single-DOF joints.
    pub trajectory: JointTrajectory,
    /// The trajectory of multi-DOF joints (empty).
    pub multi_dof_trajectory: MultiDofJointTrajectory,
    /// Tolerances along the way.
    pub path_tolerance: Vec<JointTolerance>,
    /// Component tolerances along the way.
    pub component_path_tolerance: Vec<JointComponentTolerance>,
    /// Tolerances at the end.
    pub goal_tolerance: Vec<JointTolerance>,
    /// Component tolerances at the end.
    pub component_goal_tolerance: Vec<JointComponentTolerance>,
    /// How late the end may be reached.
    pub goal_time_tolerance: Duration,
}

/// The result of `control_msgs/action/FollowJointTrajectory`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FollowJointTrajectoryResult {
    /// One of the `FJT_*` codes.
    pub error_code: i32,
    /// What went wrong, in words.
    pub error_string: String,
}

/// `FollowJointTrajectory` result: the trajectory was followed.
pub const FJT_SUCCESSFUL: i32 = 0;
/// `FollowJointTrajectory` result: the goal is malformed or refused.
pub const FJT_INVALID_GOAL: i32 = -1;
/// `FollowJointTrajectory` result: the joint names do not match the controller's.
pub const FJT_INVALID_JOINTS: i32 = -2;
/// `FollowJointTrajectory` result: the header stamp lies in the past.
pub const FJT_OLD_HEADER_TIMESTAMP: i32 = -3;
/// `FollowJointTrajectory` result: a path tolerance was violated.
pub const FJT_PATH_TOLERANCE_VIOLATED: i32 = -4;
/// `FollowJointTrajectory` result: a goal tolerance was violated.
pub const FJT_GOAL_TOLERANCE_VIOLATED: i32 = -5;

/// The feedback of `control_msgs/action/FollowJointTrajectory`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FollowJointTrajectoryFeedback {
    /// When.
    pub header: Header,
    /// The joints.
    pub joint_names: Vec<String>,
    /// Where they should be.
    pub desired: JointTrajectoryPoint,
    /// Where they are.
    pub actual: JointTrajectoryPoint,
    /// The difference.
    pub error: JointTrajectoryPoint,
    /// Multi-DOF joints (none).
    pub multi_dof_joint_names: Vec<String>,
    /// Multi-DOF desired.
    pub multi_dof_desired: MultiDofJointTrajectoryPoint,
    /// Multi-DOF actual.
    pub multi_dof_actual: MultiDofJointTrajectoryPoint,
    /// Multi-DOF error.
    pub multi_dof_error: MultiDofJointTrajectoryPoint,
}

/// The goal of `nav2_msgs/action/NavigateToPose`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct NavigateToPoseGoal {
    /// Where to go.
    pub pose: PoseStamped,
    /// A behaviour tree to use (empty: the navigator's default).
    pub behavior_tree: String,
}

/// The result of `nav2_msgs/action/NavigateToPose` (Jazzy: an error code and message).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct NavigateToPoseResult {
    /// 0 when there was no error.
    pub error_code: u16,
    /// What went wrong, in words.
    pub error_msg: String,
}

/// `NavigateToPose` result code: no error.
pub const NAV_NONE: u16 = 0;
/// `NavigateToPose` result code: unknown error.
pub const NAV_UNKNOWN: u16 = 9000;

/// The feedback of `nav2_msgs/action/NavigateToPose`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct NavigateToPoseFeedback {
    /// Where the base is.
    pub current_pose: PoseStamped,
    /// Time since the goal was accepted.
    pub navigation_time: Duration,
    /// Estimated time left.
    pub estimated_time_remaining: Duration,
    /// Recoveries so far.
    pub number_of_recoveries: i16,
    /// Path length left, metres.
    pub distance_remaining: f32,
}

/// The request of `godhs_interfaces/srv/SetCarrierOpen`: open or close the doors or drawers of
/// a recognised carrier (no standard ROS 2 interface names a piece of furniture to open; a robot
/// maps this service to its own manipulation skill).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SetCarrierOpenRequest {
    /// The carrier's tracking id, as its detections give it.
    pub carrier: String,
    /// Open (true) or close.
    pub open: bool,
}

/// The response of `godhs_interfaces/srv/SetCarrierOpen`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SetCarrierOpenResponse {
    /// Whether the carrier is now as asked.
    pub success: bool,
    /// Why not, in words.
    pub message: String,
}

/// The goal of `godhs_interfaces/action/FindObject` (`ros2/godhs_interfaces`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FindObjectGoal {
    /// What to find (a label).
    pub target: String,
    /// The strategy (empty: godhs).
    pub strategy: String,
}

/// The result of `godhs_interfaces/action/FindObject`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FindObjectResult {
    /// Whether the target was seen.
    pub found: bool,
    /// The outcome's name.
    pub outcome: String,
    /// Why the search ended, when it did not find the target.
    pub reason: String,
    /// The carrier it was seen on or in.
    pub carrier: String,
    /// The feature.
    pub feature: String,
    /// Where it was seen, map frame.
    pub position: crate::messages::Point,
    /// Search time, seconds.
    pub search_time_s: f64,
    /// Base path, metres.
    pub base_path_m: f64,
    /// Camera views.
    pub views: u32,
    /// Reasoner calls.
    pub reasoner_calls: u32,
    /// Overall search rate.
    pub osr: f64,
    /// Every metric, as JSON.
    pub metrics_json: String,
}

/// The feedback of `godhs_interfaces/action/FindObject`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FindObjectFeedback {
    /// room, carrier, feature or item.
    pub level: String,
    /// The room.
    pub room: String,
    /// The carrier.
    pub carrier: String,
    /// The feature.
    pub feature: String,
    /// The robot's clock, seconds.
    pub t_s: f64,
    /// What happened, in words.
    pub event: String,
}

/// Implements `ros2_client::Message` for the message and action-part structs (feature `ros2`).
#[cfg(feature = "ros2")]
mod ros2_impls {
    use super::*;
    use crate::messages::*;
    macro_rules! message {
        ($($t:ty),* $(,)?) => { $(impl ros2_client::Message for $t {})* };
    }
    message!(
        Time,
        Duration,
        Header,
        StringMsg,
        Point,
        Vector3,
        Quaternion,
        Pose,
        Transform,
        TransformStamped,
        TfMessage,
        MapMetaData,
        OccupancyGrid,
        ObjectHypothesis,
        ObjectHypothesisWithPose,
        PoseWithCovariance,
        BoundingBox3D,
        Detection3D,
        Detection3DArray,
        ColorRgba,
        Marker,
        MarkerArray,
        PoseStamped,
        PathMsg,
        Twist,
        Clock,
        JointState,
        PointField,
        PointCloud2,
        JointTrajectoryPoint,
        JointTrajectory,
        MultiDofJointTrajectoryPoint,
        MultiDofJointTrajectory,
        JointTolerance,
        JointComponentTolerance,
        FollowJointTrajectoryGoal,
        FollowJointTrajectoryResult,
        FollowJointTrajectoryFeedback,
        NavigateToPoseGoal,
        NavigateToPoseResult,
        NavigateToPoseFeedback,
        SetCarrierOpenRequest,
        SetCarrierOpenResponse,
        FindObjectGoal,
        FindObjectResult,
        FindObjectFeedback,
    );
}

//! # godhs-ros2: the search on any ROS 2 robot, and the simulator as one
//!
//! Two sides of one set of standard interfaces (names in `[ros2]` of `godhs.toml`, defaults
//! Nav2's and ros2_control's):
//!
//! | what | interface | default name |
//! |---|---|---|
//! | map | `nav_msgs/msg/OccupancyGrid`, transient local | `/map` |
//! | base pose | `tf2_msgs/msg/TFMessage`, map -> base frame | `/tf` |
//! | arm state | `sensor_msgs/msg/JointState` | `/joint_states` |
//! | base motion | `nav2_msgs/action/NavigateToPose` | `/navigate_to_pose` |
//! | arm motion | `control_msgs/action/FollowJointTrajectory` | `/panda_arm_controller/follow_joint_trajectory` |
//! | camera views | `vision_msgs/msg/Detection3DArray` | `/detections` |
//! | tracked carriers and doors | `vision_msgs/msg/Detection3DArray`, transient local | `/godhs/carriers` |
//! | carrier surfaces | `sensor_msgs/msg/PointCloud2` | `/godhs/carrier_clouds` |
//! | opening a carrier | `godhs_interfaces/srv/SetCarrierOpen` (or none) | `/godhs/set_carrier_open` |
//! | clock | `rosgraph_msgs/msg/Clock` | `/clock` |
//!
//! - [`settings`]: the `[ros2]` table, checked; [`convert`]: messages to godhs's types and
//!   back, every message from a robot checked (built by default, no DDS).
//! - With feature `dds` (ros2-client on RustDDS, pure Rust, no ROS installation): `Ros2Robot`
//!   implements [`godhs_robot::Robot`] over those interfaces, every wait bounded by a timeout of
//!   the settings and every failure a typed error of the trait (the search goes on with its next
//!   unit); `SimServer` serves the built-in simulator behind the same interfaces.
//!
//! What this first version does not do yet (said where it matters): it takes the map as given
//! (the simulator explores before it serves; frontier goals over `navigate_to_pose` come
//! later), it needs the scene file to score the search (a real robot has no ground truth), and
//! `find_object` as a ROS 2 action is not offered yet.

pub mod convert;
pub mod settings;

#[cfg(feature = "dds")]
mod dds;
#[cfg(feature = "dds")]
pub use dds::{
    feedback_of, find_object, result_of, Faults, FindDone, FindObjectServer, FindReport,
    GoalCounts, MarkerObserver, Ros2Error, Ros2Robot, ServeReport, SimServer, ARRIVED_M,
    CLOUD_RADIUS_M, JOINTS_REACHED_RAD, LOST_SILENCE_S, SETTLE_S, TICK_S, TRAIL_WAIT_S,
};

pub use settings::{Mapping, Ros2Settings};

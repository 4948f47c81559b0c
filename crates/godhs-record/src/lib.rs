//! # godhs-record: a search as an MCAP file of ROS 2 messages
//!
//! A recording holds what the robot sensed and what the search decided, on the robot's own
//! simulated clock (log time = the robot's `time_s`, in nanoseconds, from the start of the
//! episode, exploration included), in MCAP's ROS 2 profile: `ros2msg` schemas
//! ([`godhs_msgs::schema_text`]) and CDR messages, so Foxglove opens it and `ros2 bag` plays it.
//!
//! Two taps feed one [`Recorder`]:
//! - [`RecordingRobot`] wraps any [`godhs_robot::Robot`] and writes what the robot reports as
//!   it acts: `/tf` (map -> base_link along the route, base_link -> camera), `/map` (the
//!   occupancy grid as it was built: every [`MAP_PERIOD_S`] of exploration, when exploration
//!   ends and when the recording closes), `/godhs/detections` (every view and every focused
//!   scan: the carrier's box).
//! - the recorder as a [`godhs_search::SearchObserver`] writes each trace event as the search
//!   makes it: `/godhs/trace` (the event as one JSON line, `std_msgs/msg/String`: what
//!   `godhs render --record` draws from), `/godhs/decisions` (the reasoner decisions alone,
//!   the same JSON) and `/godhs/markers` (`visualization_msgs/msg/MarkerArray`: segmented rooms
//!   with inferred types, carriers with their rank, the chassis and camera pose of every view,
//!   the units searched, the find, the route; and, under the namespace `evaluation/`, the true
//!   rooms and their types, drawn only where the caller hands over the referee).
//!
//! The file is written as the search goes (zstd-compressed chunks), so a process killed
//! mid-search leaves a file that [`read_recording`] reads up to its last whole chunk and
//! reports as truncated. The same inputs give the same bytes: nothing depends on a wall clock
//! or on hash-map order.
//!
//! ```no_run
//! use godhs_record::{read_recording, Recorder, RecordingRobot};
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let text = std::fs::read_to_string("examples/flat.json")?;
//! let scene = godhs_scene::scene_from_str(&text, "flat.json")?;
//! let sim = godhs_sim::Simulator::new(scene, godhs_sim::SimConfig::default(), 0)?;
//! let referee = sim.referee();
//! let rec = Recorder::create("run.mcap".as_ref(), &Default::default())?;
//! rec.draw_truth(&referee, 0.0);
//! let explored = godhs_search::explore_robot(RecordingRobot::new(sim, &rec), referee, 0);
//! let mut robot = explored.robot.clone();
//! let report = godhs_search::search_robot_observed(&mut robot, &explored,
//!     &godhs_reason::EmbeddedReasoner, "orange", &Default::default(), Some(&mut &rec))?;
//! drop(robot);
//! rec.finish(&explored.robot)?;
//! let contents = read_recording(&std::fs::read("run.mcap")?)?;
//! assert!(contents.truncated.is_none());
//! # Ok(()) }
//! ```

mod convert;
mod markers;
mod read;
mod recorder;
mod robot;

pub use convert::{camera_transform, carrier_box, detections_message, grid_message, tf_message};
pub use markers::Markers;
pub use read::{read_recording, ReadError, Recording, TopicSummary};
pub use recorder::{RecordError, Recorder, MAP_PERIOD_S};
pub use robot::{RecordingRobot, TF_SPACING_M};

/// The topics a recording holds, with their message types.
pub const TOPICS: [(&str, &str); 6] = [
    ("/map", "nav_msgs/msg/OccupancyGrid"),
    ("/tf", "tf2_msgs/msg/TFMessage"),
    ("/godhs/detections", "vision_msgs/msg/Detection3DArray"),
    ("/godhs/markers", "visualization_msgs/msg/MarkerArray"),
    ("/godhs/decisions", "std_msgs/msg/String"),
    ("/godhs/trace", "std_msgs/msg/String"),
];

/// The frame everything is given in.
pub const MAP_FRAME: &str = "map";
/// The base's frame.
pub const BASE_FRAME: &str = "base_link";
/// The hand camera's frame (x forward, z up, as REP 103's body frames).
pub const CAMERA_FRAME: &str = "camera";

//! What the searcher knows of its own robot: the base's footprint and speeds, the hand camera's
//! field of view and range, and how long actions take, with documented defaults close to the
//! paper's DARKO robot (an omnidirectional RB-KAIROS base, a Franka Panda, a RealSense D435 on
//! the hand; Sec. IV-A). The planner estimates costs with it; a simulator runs with it.

use serde::{Deserialize, Serialize};

/// The omnidirectional base.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BaseConfig {
    /// Footprint length along the base's x axis, metres (RB-KAIROS: about 0.76 m).
    pub length_m: f64,
    /// Footprint width, metres (RB-KAIROS: about 0.66 m).
    pub width_m: f64,
    /// Radius by which obstacles are inflated for navigation, metres. An omnidirectional base
    /// can pass a gap with its narrow side first, so this is half the width, not the
    /// circumscribed radius (a documented simplification: rotation in tight spots is free).
    /// Default 0.33 m.
    pub inflation_radius_m: f64,
    /// Height of the base's body, metres: carriers whose underside is higher do not block it.
    pub body_height_m: f64,
    /// Cruise speed, m/s.
    pub linear_speed_mps: f64,
    /// Turning speed, rad/s.
    pub angular_speed_radps: f64,
}

impl Default for BaseConfig {
    fn default() -> Self {
        Self {
            length_m: 0.76,
            width_m: 0.66,
            inflation_radius_m: 0.33,
            body_height_m: 0.6,
            linear_speed_mps: 0.5,
            angular_speed_radps: 1.0,
        }
    }
}

/// The hand camera (a RealSense D435 as in the paper).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CameraConfig {
    /// Horizontal field of view, radians (60 degrees, as in the paper's code).
    pub hfov_rad: f64,
    /// Vertical field of view, radians (60 x 9/16 = 33.75 degrees).
    pub vfov_rad: f64,
    /// Nearest distance at which things are recognised, metres.
    pub near_m: f64,
    /// Farthest distance at which small items are recognised, metres.
    pub far_m: f64,
}

impl Default for CameraConfig {
    fn default() -> Self {
        Self {
            hfov_rad: 60f64.to_radians(),
            vfov_rad: 33.75f64.to_radians(),
            near_m: 0.2,
            far_m: 3.0,
        }
    }
}

/// Durations of actions that are not travel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TimeModel {
    /// Opening or closing a carrier, seconds.
    pub open_close_s: f64,
    /// Capturing and segmenting one camera view, seconds.
    pub look_s: f64,
    /// Focused scan of one carrier (Algorithm 1, line 12), seconds.
    pub focused_scan_s: f64,
    /// One LiDAR scan during exploration, seconds (the robot keeps moving while it scans).
    pub lidar_scan_s: f64,
    /// Share of the Panda's rated joint speeds used for arm moves (MoveIt's velocity scaling).
    pub arm_speed_scale: f64,
}

impl Default for TimeModel {
    fn default() -> Self {
        Self {
            open_close_s: 3.0,
            look_s: 0.5,
            focused_scan_s: 2.0,
            lidar_scan_s: 0.1,
            arm_speed_scale: 0.5,
        }
    }
}

/// The robot's description as the planner and the search use it.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct RobotSpec {
    /// The base.
    pub base: BaseConfig,
    /// The hand camera.
    pub camera: CameraConfig,
    /// Action durations.
    pub time: TimeModel,
    /// The hand camera's detector: how likely it is to miss, invent or confuse an item (a
    /// datasheet the search judges its looks by; perfect by default).
    #[serde(default)]
    pub detector: crate::detector::DetectorModel,
}

impl RobotSpec {
    /// Time to drive a path of `length_m` and then turn by `turn_rad` (either sign): path length
    /// over the cruise speed plus the turn over the turning speed.
    pub fn drive_time_s(&self, length_m: f64, turn_rad: f64) -> f64 {
        length_m / self.base.linear_speed_mps + turn_rad.abs() / self.base.angular_speed_radps
    }

    /// Time of an arm move from `from` to `to`: the largest joint change over that joint's rated
    /// speed (`speeds_radps`) times [`TimeModel::arm_speed_scale`].
    pub fn arm_time_s(&self, speeds_radps: &[f64], from: &[f64; 7], to: &[f64; 7]) -> f64 {
        let scale = self.time.arm_speed_scale.max(1e-3);
        to.iter()
            .zip(from)
            .zip(speeds_radps)
            .map(|((a, b), s)| (a - b).abs() / (s * scale))
            .fold(0.0, f64::max)
    }
}

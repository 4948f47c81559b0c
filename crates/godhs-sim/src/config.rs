//! Simulator settings with documented defaults (close to the paper's DARKO robot: an
//! omnidirectional RB-KAIROS base, a Franka Panda, an Ouster OS1 LiDAR, a RealSense D435 on the
//! hand; Sec. IV-A).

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

/// The 2D LiDAR.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LidarConfig {
    /// Height of the scan plane above the floor, metres.
    pub height_m: f64,
    /// Maximum range, metres.
    pub range_m: f64,
    /// Angle between beams, radians (default 1 degree, 360 beams).
    pub resolution_rad: f64,
    /// Standard deviation of range noise, metres (0: exact).
    pub range_noise_m: f64,
}

impl Default for LidarConfig {
    fn default() -> Self {
        Self { height_m: 0.3, range_m: 12.0, resolution_rad: 1f64.to_radians(), range_noise_m: 0.0 }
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

/// Detection noise; every rate is zero by default, and draws come from the simulator's seed.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct NoiseConfig {
    /// Probability of missing a visible object.
    pub miss_probability: f64,
    /// Extra miss probability per metre of distance.
    pub miss_per_m: f64,
    /// Probability that a detection carries another label of the scene.
    pub confusion_probability: f64,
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

impl SimConfig {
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

/// Frontier exploration.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ExploreConfig {
    /// Distance between LiDAR scans along a driven path, metres.
    pub scan_spacing_m: f64,
    /// Smallest frontier cluster worth driving to, cells.
    pub min_frontier_cells: usize,
    /// Most frontier goals before exploration stops (a guard, never reached in practice).
    pub max_goals: usize,
    /// Range within which doors and carriers are recognised during exploration, metres.
    pub detect_range_m: f64,
}

impl Default for ExploreConfig {
    fn default() -> Self {
        Self { scan_spacing_m: 0.5, min_frontier_cells: 3, max_goals: 400, detect_range_m: 6.0 }
    }
}

/// All simulator settings.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SimConfig {
    /// Side of an occupancy-grid cell, metres (default 0.05).
    pub grid_resolution_m: Resolution,
    /// The base.
    pub base: BaseConfig,
    /// The LiDAR.
    pub lidar: LidarConfig,
    /// The hand camera.
    pub camera: CameraConfig,
    /// Detection noise.
    pub noise: NoiseConfig,
    /// Action durations.
    pub time: TimeModel,
    /// Exploration.
    pub explore: ExploreConfig,
    /// Whether small items are detected only in inspection views (camera `look`s) and never by
    /// the coarse detector during exploration (the documented simplification, on by default).
    pub items_only_in_inspection: ItemsOnlyInInspection,
}

/// Grid resolution in metres (default 0.05).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Resolution(pub f64);

impl Default for Resolution {
    fn default() -> Self {
        Self(0.05)
    }
}

/// Whether items are detected only in inspection views (default true).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ItemsOnlyInInspection(pub bool);

impl Default for ItemsOnlyInInspection {
    fn default() -> Self {
        Self(true)
    }
}

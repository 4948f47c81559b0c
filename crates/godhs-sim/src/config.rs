//! Simulator settings with documented defaults (close to the paper's DARKO robot: an
//! omnidirectional RB-KAIROS base, a Franka Panda, an Ouster OS1 LiDAR, a RealSense D435 on the
//! hand; Sec. IV-A).

use godhs_robot::RobotSpec;
pub use godhs_robot::{BaseConfig, CameraConfig, TimeModel};
use serde::{Deserialize, Serialize};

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

/// Detection noise: the detector model (every rate zero by default; draws come from the
/// simulator's seed). See [`godhs_robot::DetectorModel`] and its presets.
pub type NoiseConfig = godhs_robot::DetectorModel;

impl SimConfig {
    /// What the robot's search and planner know of the robot: base, camera, time model.
    pub fn spec(&self) -> RobotSpec {
        RobotSpec { base: self.base, camera: self.camera, time: self.time, detector: self.noise }
    }

    /// See [`RobotSpec::drive_time_s`].
    pub fn drive_time_s(&self, length_m: f64, turn_rad: f64) -> f64 {
        self.spec().drive_time_s(length_m, turn_rad)
    }

    /// See [`RobotSpec::arm_time_s`].
    pub fn arm_time_s(&self, speeds_radps: &[f64], from: &[f64; 7], to: &[f64; 7]) -> f64 {
        self.spec().arm_time_s(speeds_radps, from, to)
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

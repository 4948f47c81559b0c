//! # godhs-sim: the household simulator
//!
//! The paper ran GODHS in Isaac Sim on a DARKO robot (omnidirectional RB-KAIROS base, 7-DOF
//! Franka Panda, Ouster OS1 LiDAR, RealSense D435 hand camera; Sec. IV-A). This crate runs the
//! same loop on an ordinary machine. A [`Simulator`] owns a [`godhs_scene::Scene`], ground truth
//! included, and gives a searcher only what sensors and actions give:
//!
//! - `world`: walls with door gaps and carriers as boxes (shells when open), ray casts by
//!   parry3d over a bounding-volume hierarchy;
//! - `maps`: the true occupancy grid (5 cm cells, inflated by the base's radius) and the
//!   log-odds map built from 2D LiDAR scans;
//! - `explore`: frontier exploration until no reachable frontier is left;
//! - `segment`: rooms from the explored map and the doors seen, with the carriers seen in each;
//! - `camera`: hand-camera detections with frustum, range and occlusion, and a seeded noise
//!   model (all rates zero by default);
//! - `robot`: the Panda's kinematics from its URDF, mounted on the base, and the camera;
//! - actions on [`Simulator`]: navigate, move the arm, open and close carriers, look, focused
//!   scan; each advances the simulated clock and is written to the episode log.
//!
//! ```
//! use godhs_sim::{Simulator, SimConfig};
//! let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/flat.json")).unwrap();
//! let scene = godhs_scene::scene_from_str(&text, "flat.json").unwrap();
//! let mut sim = Simulator::new(scene, SimConfig::default(), 7).unwrap();
//! let report = sim.explore();
//! assert!(report.coverage > 0.95);
//! let rooms = godhs_robot::segment_robot(&sim);
//! assert_eq!(rooms.rooms.len(), 7);
//! ```

mod config;
mod explore;
mod maps;
mod robot_impl;
mod sim;
mod svg;
mod world;

pub use config::SimConfig;
pub use explore::{ExplorationReport, ExploreOutcome};
pub use sim::{ActionError, NavError, SimError, Simulator};

pub use config::{
    BaseConfig, CameraConfig, ExploreConfig, ItemsOnlyInInspection, LidarConfig, NoiseConfig,
    Resolution, TimeModel,
};
pub use maps::{count, true_map, CellState, OccupancyMap, TrueMap};
pub use sim::splitmix64;
pub use sim::{
    CarrierObservation, CarrierSighting, DoorSighting, LogEntry, ARM_CHECKS_MAX,
    LANDMARK_SENSOR_HEIGHT_M, OPEN_REACH_M, ROUTES_MAX, START_SNAP_M,
};
pub use svg::{map_layers, map_svg, to_px, xml, SCALE};
pub use world::{
    carrier_optical_shape, shape_of, wall_pieces, Owner, Solid, SolidSet, WallPiece, World,
};

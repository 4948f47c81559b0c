//! # godhs-sim: the household simulator (to be built; see the simulator issue)
//!
//! The paper ran GODHS in Isaac Sim on a DARKO robot (omnidirectional base, Franka Panda, 2D
//! LiDAR, hand camera). This crate will run the same loop on an ordinary machine: it owns a
//! [`godhs_scene::Scene`], including its ground truth, and lets a searcher learn the world only
//! through sensors and actions (LiDAR scans and frontier exploration, room segmentation, camera
//! detections with occlusion, navigation, arm motion, opening carriers) on an injected clock.
//!
//! It may depend on `godhs-scene` only. Nothing is implemented yet.

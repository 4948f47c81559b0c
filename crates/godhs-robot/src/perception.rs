//! What perception reports: carriers and doors recognised while exploring, a carrier's focused
//! scan, and the robot's log of its own actions.

use godhs_scene::Feature;
use serde::Serialize;

/// One entry of the episode log.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LogEntry {
    /// Simulated time when the action started, seconds.
    pub t_s: f64,
    /// What was done.
    pub action: String,
    /// Its duration, seconds.
    pub cost_s: f64,
    /// Distance the base travelled, metres.
    pub base_m: f64,
    /// Details (target, outcome).
    pub detail: String,
}

/// A carrier recognised during exploration.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CarrierSighting {
    /// Track id (the carrier's scene id: carriers are visible furniture).
    pub track: String,
    /// The detector's label.
    pub label: String,
    /// Estimated footprint centre.
    pub position: [f64; 2],
    /// Estimated heading of its front (the detector's oriented box).
    pub yaw_rad: f64,
    /// Estimated `[depth, width, height]`, metres.
    pub size_m: [f64; 3],
    /// Estimated height of its underside above the floor, metres.
    pub elevation_m: f64,
    /// Whether it has doors or drawers (a detector that reports articulation says so; the
    /// simulated one reports the scene's flag).
    pub openable: bool,
    /// The parts of it that can hold things, from its structure: the simulated detector reports
    /// the scene's features of the carrier (see the crate docs for what that rests on).
    pub features: Vec<Feature>,
}

/// A doorway or open passage recognised during exploration.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DoorSighting {
    /// Index of the door in the layout.
    pub index: usize,
    /// Centre of the opening.
    pub center: [f64; 2],
    /// Direction of the wall it is in (unit vector).
    pub along: [f64; 2],
    /// Width, metres.
    pub width_m: f64,
    /// Whether it is an open passage rather than a doorway.
    pub open_passage: bool,
}

/// A carrier's observed surface (M_C) and its occupied grid (M_C*).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CarrierObservation {
    /// The carrier's track id.
    pub track: String,
    /// Visible surface points, metres.
    pub points: Vec<[f64; 3]>,
    /// Occupied cells `(i, j)` of the floor grid under it.
    pub footprint_cells: Vec<(i32, i32)>,
    /// The grid's cell side, metres.
    pub resolution_m: f64,
}

//! What perception reports: carriers and doors recognised while exploring, a carrier's focused
//! scan, and the robot's log of its own actions.

use godhs_scene::{Feature, Point2, Pose2};
use serde::Serialize;

use crate::grid::GridGeometry;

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

impl CarrierSighting {
    /// The cells of `g` whose centres lie in the reported box grown by `pad_m` on every side.
    pub fn footprint_cells(&self, g: &GridGeometry, pad_m: f64) -> Vec<usize> {
        let pose = Pose2::new(self.position[0], self.position[1], self.yaw_rad);
        let (hx, hy) = (self.size_m[0] / 2.0 + pad_m, self.size_m[1] / 2.0 + pad_m);
        let reach = hx.hypot(hy);
        let lo = g.cell_of(Point2::new(self.position[0] - reach, self.position[1] - reach));
        let hi = g.cell_of(Point2::new(self.position[0] + reach, self.position[1] + reach));
        let mut out = Vec::new();
        for j in lo.1..=hi.1 {
            for i in lo.0..=hi.0 {
                let Some(k) = g.index((i, j)) else { continue };
                let l = pose.inverse_transform(g.center((i, j)));
                if l.x.abs() <= hx && l.y.abs() <= hy {
                    out.push(k);
                }
            }
        }
        out
    }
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

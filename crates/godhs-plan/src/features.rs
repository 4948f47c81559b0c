//! Feature extraction (paper Sec. III-B, stage 1): from a carrier's point cloud M_C and its
//! occupied grid M_C*, the surface points of one feature, each with an outward normal.
//!
//! - **top** (eq. 4): for every cell of M_C* holding points, the highest point (at the mean
//!   x, y of the cell's points, so it lies on the scanned surface); normal +z.
//! - **sides** (eq. 5): the boundary cells of M_C* (a cell with a 4-neighbour outside M_C*)
//!   whose points lie on a face of the carrier's box, sampled from the cell's lowest point (z = 0
//!   for a carrier standing on the floor, as in eq. 5; the underside for a wall cabinet) up to its
//!   highest; normal: the box face the points lie on.
//! - **bottom** (eq. 6): every cell of M_C* at the fixed height `z_F0`
//!   ([`FeatureConfig::bottom_height_m`]); normal +z (the floor under a table).
//! - **inside**: the carrier's interior, found from its box and the openings the detector
//!   recognises (a door or drawer: `openable`; an open compartment such as a shelf or a basin).
//!   The interior is the box inset by a panel thickness; its opening is the box's front face
//!   (local +x), and the top as well for an open compartment. Its points are the interior floor
//!   and the back panel, where items rest or lean; normals point into the interior. A carrier
//!   with neither a door nor an open compartment has no inside ([`FeatureError::NoInterior`]).
//!
//! Points are thinned to one per [`FeatureConfig::spacing_m`] cell (and height step), and the
//! spacing doubles until at most [`FeatureConfig::max_points`] remain, so that planning time
//! stays bounded on large carriers. An empty or non-finite cloud is a typed error.

use std::collections::BTreeMap;

use godhs_robot::CarrierObservation;
use godhs_robot::GridGeometry;
use godhs_scene::{Carrier, Feature, Point2, Pose2};
use serde::Serialize;

/// Panel thickness assumed for interiors, metres (the simulator's shells use the same).
pub const PANEL_M: f64 = 0.02;

/// What the planner knows of a carrier: the detector's oriented box and the openings it saw.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CarrierModel {
    /// Track id.
    pub id: String,
    /// Index of the carrier in the layout (the solid owner the planner's own-shape model uses).
    pub index: usize,
    /// Footprint centre and heading of the front.
    pub pose: Pose2,
    /// `[depth, width, height]`, metres.
    pub size_m: [f64; 3],
    /// Underside height, metres.
    pub elevation_m: f64,
    /// Has doors or drawers.
    pub openable: bool,
    /// Has an open compartment (shelves, a basin): an inside seen without opening anything.
    pub open_interior: bool,
}

impl CarrierModel {
    /// The shape of its box with doors or drawers as reported (for its open doors and its
    /// optical shape; the feature flags the optical shape needs beyond these stay off).
    pub fn shape(&self) -> godhs_robot::CarrierShape {
        godhs_robot::CarrierShape {
            pose: self.pose,
            size_m: self.size_m,
            elevation_m: self.elevation_m,
            openable: self.openable,
            inside: self.openable,
            bottom: false,
        }
    }

    /// The model of a carrier perception recognised (`index`: its place in the robot's list of
    /// carriers, the owner of its solids among the sensed occluders).
    pub fn from_sighting(index: usize, s: &godhs_robot::CarrierSighting) -> Self {
        Self {
            id: s.track.clone(),
            index,
            pose: Pose2::new(s.position[0], s.position[1], s.yaw_rad),
            size_m: s.size_m,
            elevation_m: s.elevation_m,
            openable: s.openable,
            open_interior: !s.openable && s.features.contains(&Feature::Inside),
        }
    }

    /// The model of a layout carrier (carriers are visible furniture; see `godhs-scene`).
    pub fn from_layout(index: usize, c: &Carrier) -> Self {
        Self {
            id: c.id.to_string(),
            index,
            pose: c.pose,
            size_m: c.size_m,
            elevation_m: c.elevation_m,
            openable: c.openable,
            open_interior: !c.openable && c.features.contains(Feature::Inside),
        }
    }

    /// Top of the box, metres.
    pub fn top_z_m(&self) -> f64 {
        self.elevation_m + self.size_m[2]
    }

    /// A point in the carrier's frame (local x, y; absolute z) to the world.
    pub fn to_world(&self, local: [f64; 3]) -> [f64; 3] {
        let p = self.pose.transform(Point2::new(local[0], local[1]));
        [p.x, p.y, local[2]]
    }

    /// A direction in the carrier's frame to the world.
    pub fn dir_to_world(&self, d: [f64; 3]) -> [f64; 3] {
        let (s, c) = self.pose.yaw_rad.sin_cos();
        [c * d[0] - s * d[1], s * d[0] + c * d[1], d[2]]
    }

    /// A world point in the carrier's frame.
    pub fn to_local(&self, p: [f64; 3]) -> [f64; 3] {
        let (s, c) = self.pose.yaw_rad.sin_cos();
        let (dx, dy) = (p[0] - self.pose.x, p[1] - self.pose.y);
        [c * dx + s * dy, -s * dx + c * dy, p[2]]
    }
}

/// Extraction settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FeatureConfig {
    /// Spacing of the thinned feature points, metres.
    pub spacing_m: f64,
    /// Most points kept per feature.
    pub max_points: usize,
    /// The fixed height `z_F0` of the bottom area (eq. 6), metres.
    pub bottom_height_m: f64,
}

impl Default for FeatureConfig {
    fn default() -> Self {
        Self { spacing_m: 0.1, max_points: 160, bottom_height_m: 0.05 }
    }
}

/// A point of a feature with its outward surface normal.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SurfacePoint {
    /// Position, metres.
    pub p: [f64; 3],
    /// Unit normal: the side it is seen from.
    pub n: [f64; 3],
}

/// The points of one feature of one carrier (M_F).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FeatureRegion {
    /// Which feature.
    pub feature: Feature,
    /// Its points.
    pub points: Vec<SurfacePoint>,
    /// The centroid of M_C in the plane (eq. 7's centre).
    pub centroid: [f64; 2],
    /// The spacing the points were thinned to, metres.
    pub spacing_m: f64,
}

/// Why a feature could not be extracted.
#[derive(Debug, Clone, PartialEq, thiserror::Error, Serialize)]
#[serde(tag = "error", rename_all = "snake_case")]
pub enum FeatureError {
    /// The focused scan returned no points.
    #[error(
        "carrier {carrier}: the point cloud is empty (focus-scan it from where it can be seen)"
    )]
    EmptyCloud {
        /// The carrier.
        carrier: String,
    },
    /// The cloud has non-finite coordinates or no occupied cells.
    #[error("carrier {carrier}: degenerate point cloud ({why})")]
    Degenerate {
        /// The carrier.
        carrier: String,
        /// What is wrong.
        why: String,
    },
    /// The carrier has no door, drawer or open compartment.
    #[error("carrier {carrier} has no inside: no door, drawer or open compartment was seen")]
    NoInterior {
        /// The carrier.
        carrier: String,
    },
    /// The feature has no points (for example, no side of the carrier was scanned).
    #[error("carrier {carrier}: feature {feature} has no points in the scan")]
    NoPoints {
        /// The carrier.
        carrier: String,
        /// The feature.
        feature: Feature,
    },
}

/// Extracts one feature.
pub fn extract(
    feature: Feature,
    carrier: &CarrierModel,
    obs: &CarrierObservation,
    grid: &GridGeometry,
    cfg: &FeatureConfig,
) -> Result<FeatureRegion, FeatureError> {
    let id = || carrier.id.clone();
    if obs.points.is_empty() {
        return Err(FeatureError::EmptyCloud { carrier: id() });
    }
    if obs.points.iter().flatten().any(|v| !v.is_finite()) {
        return Err(FeatureError::Degenerate { carrier: id(), why: "non-finite point".into() });
    }
    if obs.footprint_cells.is_empty() {
        return Err(FeatureError::Degenerate { carrier: id(), why: "no occupied cells".into() });
    }
    let n = obs.points.len() as f64;
    let centroid = [
        obs.points.iter().map(|p| p[0]).sum::<f64>() / n,
        obs.points.iter().map(|p| p[1]).sum::<f64>() / n,
    ];
    // Points of each occupied cell.
    let footprint: std::collections::BTreeSet<(i32, i32)> =
        obs.footprint_cells.iter().copied().collect();
    let mut by_cell: BTreeMap<(i32, i32), Vec<[f64; 3]>> = BTreeMap::new();
    for p in &obs.points {
        let c = grid.cell_of(Point2::new(p[0], p[1]));
        if footprint.contains(&c) {
            by_cell.entry(c).or_default().push(*p);
        }
    }
    let raw: Vec<SurfacePoint> = match feature {
        Feature::Top => by_cell
            .values()
            .map(|pts| {
                let (x, y) = mean_xy(pts);
                let z = pts.iter().map(|p| p[2]).fold(f64::MIN, f64::max);
                SurfacePoint { p: [x, y, z], n: [0.0, 0.0, 1.0] }
            })
            .collect(),
        Feature::Sides => sides(carrier, &footprint, &by_cell, grid, cfg.spacing_m),
        Feature::Bottom => footprint
            .iter()
            .map(|&c| {
                let q = grid.center(c);
                SurfacePoint { p: [q.x, q.y, cfg.bottom_height_m], n: [0.0, 0.0, 1.0] }
            })
            .collect(),
        Feature::Inside => inside(carrier, cfg.spacing_m / 2.0)?,
    };
    if raw.is_empty() {
        return Err(FeatureError::NoPoints { carrier: id(), feature });
    }
    let (points, spacing_m) = thin(raw, cfg.spacing_m, cfg.max_points);
    Ok(FeatureRegion { feature, points, centroid, spacing_m })
}

fn mean_xy(pts: &[[f64; 3]]) -> (f64, f64) {
    let n = pts.len().max(1) as f64;
    (pts.iter().map(|p| p[0]).sum::<f64>() / n, pts.iter().map(|p| p[1]).sum::<f64>() / n)
}

fn sides(
    carrier: &CarrierModel,
    footprint: &std::collections::BTreeSet<(i32, i32)>,
    by_cell: &BTreeMap<(i32, i32), Vec<[f64; 3]>>,
    grid: &GridGeometry,
    step: f64,
) -> Vec<SurfacePoint> {
    let (hx, hy) = (carrier.size_m[0] / 2.0, carrier.size_m[1] / 2.0);
    let tol = 1.5 * grid.resolution_m;
    let mut out = Vec::new();
    for (&c, pts) in by_cell {
        let boundary = [(1, 0), (-1, 0), (0, 1), (0, -1)]
            .iter()
            .any(|(dx, dy)| !footprint.contains(&(c.0 + dx, c.1 + dy)));
        if !boundary {
            continue;
        }
        // The points of the cell that lie on a face of the box, by face.
        let mut faces: BTreeMap<u8, Vec<[f64; 3]>> = BTreeMap::new();
        for p in pts {
            let l = carrier.to_local(*p);
            let face = if (l[0] - hx).abs() < tol {
                0
            } else if (l[0] + hx).abs() < tol {
                1
            } else if (l[1] - hy).abs() < tol {
                2
            } else if (l[1] + hy).abs() < tol {
                3
            } else {
                continue;
            };
            faces.entry(face).or_default().push(*p);
        }
        for (face, fp) in faces {
            let normal_local = match face {
                0 => [1.0, 0.0, 0.0],
                1 => [-1.0, 0.0, 0.0],
                2 => [0.0, 1.0, 0.0],
                _ => [0.0, -1.0, 0.0],
            };
            let n = carrier.dir_to_world(normal_local);
            let (x, y) = mean_xy(&fp);
            let lo = fp.iter().map(|p| p[2]).fold(f64::MAX, f64::min);
            let lo = if lo < 0.1 { 0.0 } else { lo };
            let hi = fp.iter().map(|p| p[2]).fold(f64::MIN, f64::max);
            let levels = (((hi - lo) / step).round() as usize).max(1);
            for k in 0..=levels {
                let z = lo + (hi - lo) * k as f64 / levels as f64;
                out.push(SurfacePoint { p: [x, y, z], n });
            }
        }
    }
    out
}

fn inside(carrier: &CarrierModel, step: f64) -> Result<Vec<SurfacePoint>, FeatureError> {
    if !carrier.openable && !carrier.open_interior {
        return Err(FeatureError::NoInterior { carrier: carrier.id.clone() });
    }
    let (hx, hy) = (carrier.size_m[0] / 2.0, carrier.size_m[1] / 2.0);
    let (z0, z1) = (carrier.elevation_m + PANEL_M, carrier.top_z_m() - PANEL_M);
    let (x0, x1) = (-hx + PANEL_M, hx - PANEL_M);
    let (y0, y1) = (-hy + PANEL_M, hy - PANEL_M);
    if x1 - x0 < 0.08 || y1 - y0 < 0.08 || z1 - z0 < 0.06 {
        return Err(FeatureError::NoInterior { carrier: carrier.id.clone() });
    }
    let margin = 0.03;
    let steps = |a: f64, b: f64| (((b - a) / step).ceil() as usize).max(1);
    let mut out = Vec::new();
    let floor_n = [0.0, 0.0, 1.0];
    let back_n = carrier.dir_to_world([1.0, 0.0, 0.0]);
    let (nx, ny) = (steps(x0, x1), steps(y0, y1));
    for a in 0..=nx {
        for b in 0..=ny {
            let x = x0 + margin + (x1 - x0 - 2.0 * margin) * a as f64 / nx as f64;
            let y = y0 + margin + (y1 - y0 - 2.0 * margin) * b as f64 / ny as f64;
            out.push(SurfacePoint { p: carrier.to_world([x, y, z0 + 0.01]), n: floor_n });
        }
    }
    let nz = steps(z0, z1);
    for b in 0..=ny {
        for k in 1..=nz {
            let y = y0 + margin + (y1 - y0 - 2.0 * margin) * b as f64 / ny as f64;
            let z = z0 + (z1 - z0 - margin) * k as f64 / nz as f64;
            out.push(SurfacePoint { p: carrier.to_world([x0 + 0.01, y, z]), n: back_n });
        }
    }
    Ok(out)
}

/// One point per `spacing` cell (3D), doubling the spacing until at most `max` remain.
fn thin(points: Vec<SurfacePoint>, spacing: f64, max: usize) -> (Vec<SurfacePoint>, f64) {
    let mut s = spacing.max(1e-3);
    loop {
        let mut seen = std::collections::BTreeSet::new();
        let kept: Vec<SurfacePoint> = points
            .iter()
            .filter(|sp| {
                let key = (
                    (sp.p[0] / s).floor() as i64,
                    (sp.p[1] / s).floor() as i64,
                    (sp.p[2] / s).floor() as i64,
                );
                seen.insert(key)
            })
            .copied()
            .collect();
        if kept.len() <= max.max(1) || s > 10.0 {
            return (kept, s);
        }
        s *= 1.5;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(openable: bool) -> CarrierModel {
        CarrierModel {
            id: "c".into(),
            index: 0,
            pose: Pose2::new(1.0, 1.0, 0.0),
            size_m: [0.6, 1.0, 0.8],
            elevation_m: 0.0,
            openable,
            open_interior: false,
        }
    }

    fn grid() -> GridGeometry {
        GridGeometry::covering(Point2::new(0.0, 0.0), Point2::new(3.0, 3.0), 0.05)
    }

    /// A synthetic scan: the box's top and its four faces, every 5 cm.
    fn scan(m: &CarrierModel) -> CarrierObservation {
        scan_on(m, &grid())
    }

    fn scan_on(m: &CarrierModel, g: &GridGeometry) -> CarrierObservation {
        let mut points = Vec::new();
        let (hx, hy, h) = (m.size_m[0] / 2.0, m.size_m[1] / 2.0, m.size_m[2]);
        let mut x = -hx;
        while x <= hx + 1e-9 {
            let mut y = -hy;
            while y <= hy + 1e-9 {
                points.push(m.to_world([x, y, h]));
                if (x.abs() - hx).abs() < 1e-9 || (y.abs() - hy).abs() < 1e-9 {
                    let mut z = 0.0;
                    while z < h {
                        points.push(m.to_world([x, y, z]));
                        z += 0.05;
                    }
                }
                y += 0.05;
            }
            x += 0.05;
        }
        let mut cells: Vec<(i32, i32)> =
            points.iter().map(|p| g.cell_of(Point2::new(p[0], p[1]))).collect();
        cells.sort();
        cells.dedup();
        CarrierObservation { track: "c".into(), points, footprint_cells: cells, resolution_m: 0.05 }
    }

    #[test]
    fn top_points_are_the_highest_per_cell() {
        let m = model(false);
        let r = extract(Feature::Top, &m, &scan(&m), &grid(), &FeatureConfig::default()).unwrap();
        assert!(!r.points.is_empty());
        assert!(r.points.iter().all(|p| (p.p[2] - 0.8).abs() < 1e-9));
        assert!((r.centroid[0] - 1.0).abs() < 0.05 && (r.centroid[1] - 1.0).abs() < 0.05);
    }

    #[test]
    fn side_points_span_floor_to_top_with_outward_normals() {
        let m = model(false);
        let r = extract(Feature::Sides, &m, &scan(&m), &grid(), &FeatureConfig::default()).unwrap();
        let zmin = r.points.iter().map(|p| p.p[2]).fold(f64::MAX, f64::min);
        let zmax = r.points.iter().map(|p| p.p[2]).fold(f64::MIN, f64::max);
        assert!(zmin < 0.01 && zmax > 0.7, "{zmin} {zmax}");
        for sp in &r.points {
            let out = [sp.p[0] - 1.0, sp.p[1] - 1.0];
            assert!(out[0] * sp.n[0] + out[1] * sp.n[1] > 0.0, "{sp:?}");
        }
    }

    #[test]
    fn inside_needs_an_opening() {
        let m = model(false);
        let e = extract(Feature::Inside, &m, &scan(&m), &grid(), &FeatureConfig::default());
        assert!(matches!(e, Err(FeatureError::NoInterior { .. })));
        let m = model(true);
        let r =
            extract(Feature::Inside, &m, &scan(&m), &grid(), &FeatureConfig::default()).unwrap();
        for sp in &r.points {
            let l = m.to_local(sp.p);
            assert!(l[0].abs() < 0.3 && l[1].abs() < 0.5 && sp.p[2] > 0.0 && sp.p[2] < 0.8);
        }
    }

    #[test]
    fn empty_and_non_finite_clouds_are_typed_errors() {
        let m = model(false);
        let mut obs = scan(&m);
        obs.points.clear();
        let e = extract(Feature::Top, &m, &obs, &grid(), &FeatureConfig::default());
        assert!(matches!(e, Err(FeatureError::EmptyCloud { .. })));
        let mut obs = scan(&m);
        obs.points[3][1] = f64::NAN;
        let e = extract(Feature::Top, &m, &obs, &grid(), &FeatureConfig::default());
        assert!(matches!(e, Err(FeatureError::Degenerate { .. })));
    }

    #[test]
    fn thinning_respects_the_cap() {
        let m = CarrierModel { size_m: [2.0, 2.0, 0.5], ..model(false) };
        let cfg = FeatureConfig { max_points: 50, ..FeatureConfig::default() };
        let g = GridGeometry::covering(Point2::new(-1.0, -1.0), Point2::new(3.0, 3.0), 0.05);
        let r = extract(Feature::Top, &m, &scan_on(&m, &g), &g, &cfg).unwrap();
        assert!(r.points.len() <= 50 && r.points.len() > 10, "{}", r.points.len());
    }
}

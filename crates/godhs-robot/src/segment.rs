//! Room segmentation from the explored map and the doors seen (Algorithm 1, line 7), and its
//! evaluation against the true room polygons.
//!
//! 1. Cut the known free floor at every recognised doorway and open passage: a band 0.24 m thick
//!    across the opening, 0.15 m longer than it on each side.
//! 2. The 4-connected components of what is left, of at least [`MIN_ROOM_M2`], are the rooms'
//!    cores.
//! 3. A room is more than its free floor: the house's interior (the known cells and the
//!    footprints of the floor-standing carriers recognised, closed by [`CLOSING_RADIUS_M`] and with holes
//!    filled, so that furniture and the wall halves are inside) is shared out among the cores, each
//!    cell to the core it reaches first (breadth first). The closing's erosion counts what lies
//!    beyond the grid as outside the house, so the interior ends at the outer walls seen rather
//!    than at the grid's edge.
//! 4. Each carrier recognised during exploration belongs to the room of the floor just in front
//!    of it (its centre's room when that floor is outside every room); these objects are the
//!    input of InferRoom (eq. 1).
//!
//! The detector reports open passages (wall-less boundaries of open floor plans) as well as
//! doorways: a documented simplification standing for the change of floor that marks them.

use std::collections::VecDeque;

use godhs_scene::point_in_polygon;
use godhs_scene::Point2;
use serde::Serialize;

use crate::grid::{components, dilate, erode, fill_holes, neighbours4, GridGeometry};
use crate::map::{CellState, OccupancyMap};
use crate::perception::{CarrierSighting, DoorSighting};
use crate::robot::Robot;

/// Smallest free area that makes a room, square metres.
pub const MIN_ROOM_M2: f64 = 1.0;

/// Closing radius that takes furniture and walls into the interior, metres.
pub const CLOSING_RADIUS_M: f64 = 1.0;

/// A room found by segmentation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SegmentedRoom {
    /// Index of the room in the segmentation.
    pub id: usize,
    /// Area of its region, square metres.
    pub area_m2: f64,
    /// Centroid of its region.
    pub centroid: [f64; 2],
    /// A point of its free floor near the centroid (where the base can stand to enter it).
    pub entry: [f64; 2],
    /// Carriers recognised in it (InferRoom's observed objects).
    pub objects: Vec<CarrierSighting>,
}

/// The rooms found and the cells of each.
#[derive(Debug, Clone, PartialEq)]
pub struct Segmentation {
    /// The grid.
    pub geometry: GridGeometry,
    /// Room index of every cell, or `u32::MAX`.
    pub labels: Vec<u32>,
    /// The rooms.
    pub rooms: Vec<SegmentedRoom>,
}

impl Segmentation {
    /// The room containing a point, if any.
    pub fn room_at(&self, p: Point2) -> Option<usize> {
        let l = *self.labels.get(self.geometry.index(self.geometry.cell_of(p))?)?;
        (l != u32::MAX).then_some(l as usize)
    }
}

/// Segments a robot's map into rooms, with the carriers and doors it recognised (entries on
/// the floor where the robot's base may stand, [`crate::sensed::navigable`]).
pub fn segment_robot<R: Robot + ?Sized>(robot: &R) -> Segmentation {
    let map = robot.map();
    let carriers = robot.carriers();
    let navigable = crate::sensed::navigable(map, &carriers, &robot.spec().base, robot.trail());
    segment_rooms(map, &navigable, &carriers, &robot.doors())
}

/// Segments the map `map` into rooms: `navigable` is where the base may stand on it (the
/// entries lie there), `carriers` and `doors` what perception recognised.
pub fn segment_rooms(
    map: &OccupancyMap,
    navigable: &[bool],
    carriers: &[CarrierSighting],
    doors: &[DoorSighting],
) -> Segmentation {
    let g = map.geometry;
    let states = map.states();
    let free: Vec<bool> = states.iter().map(|s| *s == CellState::Free).collect();
    let mut known: Vec<bool> = states.iter().map(|s| *s != CellState::Unknown).collect();
    // The detector reports each carrier's oriented box: the floor under a carrier standing on it
    // is part of the house, though the LiDAR never sees it.
    for s in carriers.iter().filter(|s| s.elevation_m < 0.05) {
        for k in s.footprint_cells(&g, 0.0) {
            known[k] = true;
        }
    }

    let mut cut = vec![false; g.len()];
    for d in doors {
        let (ax, ay) = (d.along[0], d.along[1]);
        let half_len = d.width_m / 2.0 + 0.15;
        let half_thick = 0.12;
        let reach = half_len.max(half_thick) + g.resolution_m;
        let lo = g.cell_of(Point2::new(d.center[0] - reach, d.center[1] - reach));
        let hi = g.cell_of(Point2::new(d.center[0] + reach, d.center[1] + reach));
        for j in lo.1..=hi.1 {
            for i in lo.0..=hi.0 {
                let Some(idx) = g.index((i, j)) else { continue };
                let c = g.center((i, j));
                let (dx, dy) = (c.x - d.center[0], c.y - d.center[1]);
                let along = dx * ax + dy * ay;
                let across = -dx * ay + dy * ax;
                if along.abs() <= half_len && across.abs() <= half_thick {
                    cut[idx] = true;
                }
            }
        }
    }
    let core_mask: Vec<bool> = free.iter().zip(&cut).map(|(f, c)| *f && !*c).collect();
    let (comp, sizes) = components(&g, &core_mask);
    let min_cells = (MIN_ROOM_M2 / g.cell_area_m2()).ceil() as usize;
    let mut remap = vec![u32::MAX; sizes.len()];
    let mut n_rooms = 0u32;
    for (k, &s) in sizes.iter().enumerate() {
        if s >= min_cells {
            remap[k] = n_rooms;
            n_rooms += 1;
        }
    }

    let closed = erode(&g, &dilate(&g, &known, CLOSING_RADIUS_M), CLOSING_RADIUS_M);
    let closed_or_known: Vec<bool> = closed.iter().zip(&known).map(|(a, b)| *a || *b).collect();
    let interior = fill_holes(&g, &closed_or_known);

    let mut labels = vec![u32::MAX; g.len()];
    let mut queue = VecDeque::new();
    for idx in 0..g.len() {
        if comp[idx] != u32::MAX && remap[comp[idx] as usize] != u32::MAX {
            labels[idx] = remap[comp[idx] as usize];
            queue.push_back(idx);
        }
    }
    while let Some(idx) = queue.pop_front() {
        for n in neighbours4(&g, idx) {
            if interior[n] && labels[n] == u32::MAX {
                labels[n] = labels[idx];
                queue.push_back(n);
            }
        }
    }

    let mut rooms: Vec<SegmentedRoom> = (0..n_rooms as usize)
        .map(|id| SegmentedRoom {
            id,
            area_m2: 0.0,
            centroid: [0.0, 0.0],
            entry: [0.0, 0.0],
            objects: Vec::new(),
        })
        .collect();
    let mut sums = vec![(0.0f64, 0.0f64, 0usize); n_rooms as usize];
    for (idx, &l) in labels.iter().enumerate() {
        if l == u32::MAX {
            continue;
        }
        let c = g.center(g.cell(idx));
        let s = &mut sums[l as usize];
        s.0 += c.x;
        s.1 += c.y;
        s.2 += 1;
    }
    for (r, (sx, sy, n)) in rooms.iter_mut().zip(sums) {
        r.area_m2 = n as f64 * g.cell_area_m2();
        if n > 0 {
            r.centroid = [sx / n as f64, sy / n as f64];
        }
        let target = Point2::new(r.centroid[0], r.centroid[1]);
        let entry = (0..g.len())
            .filter(|&k| labels[k] == r.id as u32 && free[k] && navigable[k])
            .map(|k| g.center(g.cell(k)))
            .min_by(|a, b| {
                a.distance(target)
                    .total_cmp(&b.distance(target))
                    .then(a.x.total_cmp(&b.x))
                    .then(a.y.total_cmp(&b.y))
            });
        if let Some(e) = entry {
            r.entry = [e.x, e.y];
        } else {
            r.entry = r.centroid;
        }
    }
    let seg = Segmentation { geometry: g, labels, rooms };
    let mut out = seg.clone();
    for s in carriers.iter().cloned() {
        // A carrier belongs to the room its front faces: the floor just in front of it.
        let reach = s.size_m[0] / 2.0 + 0.3;
        let front = Point2::new(
            s.position[0] + reach * s.yaw_rad.cos(),
            s.position[1] + reach * s.yaw_rad.sin(),
        );
        let centre = Point2::new(s.position[0], s.position[1]);
        let room = seg
            .room_at(front)
            .or_else(|| seg.room_at(centre))
            .or_else(|| nearest_label(&seg, centre, 1.5));
        if let Some(r) = room {
            out.rooms[r].objects.push(s);
        }
    }
    out
}

fn nearest_label(seg: &Segmentation, p: Point2, within_m: f64) -> Option<usize> {
    let g = seg.geometry;
    let c = g.cell_of(p);
    let r = (within_m / g.resolution_m).ceil() as i32;
    let mut best: Option<(f64, usize)> = None;
    for dj in -r..=r {
        for di in -r..=r {
            let Some(idx) = g.index((c.0 + di, c.1 + dj)) else { continue };
            let l = seg.labels[idx];
            if l == u32::MAX {
                continue;
            }
            let d = g.center((c.0 + di, c.1 + dj)).distance(p);
            if d <= within_m && best.is_none_or(|(bd, _)| d < bd) {
                best = Some((d, l as usize));
            }
        }
    }
    best.map(|(_, l)| l)
}

/// How well a segmentation matches the true rooms.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SegmentationScore {
    /// Rooms in the scene.
    pub true_rooms: usize,
    /// Rooms found.
    pub found_rooms: usize,
    /// Mean over true rooms of the IoU with their matched segmented room (0 when unmatched);
    /// rooms are matched one to one, greedily by IoU.
    pub mean_iou: f64,
    /// IoU of each true room, in layout order.
    pub iou_per_room: Vec<f64>,
}

/// Scores a segmentation against the scene's room polygons (ground truth; evaluation only).
pub fn score_segmentation(rooms: &[godhs_scene::Room], seg: &Segmentation) -> SegmentationScore {
    let g = seg.geometry;
    let nt = rooms.len();
    let ns = seg.rooms.len();
    let mut inter = vec![vec![0usize; ns]; nt];
    let mut t_size = vec![0usize; nt];
    let mut s_size = vec![0usize; ns];
    for idx in 0..g.len() {
        let c = g.center(g.cell(idx));
        let t = rooms.iter().position(|r| point_in_polygon(c, &r.polygon));
        let s = seg.labels[idx];
        if let Some(t) = t {
            t_size[t] += 1;
        }
        if s != u32::MAX {
            s_size[s as usize] += 1;
        }
        if let (Some(t), true) = (t, s != u32::MAX) {
            inter[t][s as usize] += 1;
        }
    }
    let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
    for t in 0..nt {
        for s in 0..ns {
            let i = inter[t][s];
            if i > 0 {
                let u = t_size[t] + s_size[s] - i;
                pairs.push((i as f64 / u as f64, t, s));
            }
        }
    }
    pairs.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    let mut iou = vec![0.0; nt];
    let (mut used_t, mut used_s) = (vec![false; nt], vec![false; ns]);
    for (v, t, s) in pairs {
        if !used_t[t] && !used_s[s] {
            used_t[t] = true;
            used_s[s] = true;
            iou[t] = v;
        }
    }
    let mean = if nt == 0 { 1.0 } else { iou.iter().sum::<f64>() / nt as f64 };
    SegmentationScore { true_rooms: nt, found_rooms: ns, mean_iou: mean, iou_per_room: iou }
}

//! Occupancy grids: the true one the simulator rasterises from the world (for navigation and
//! for scoring exploration), and the log-odds map the robot builds from LiDAR scans.

use godhs_scene::geom::point_in_polygon;
use godhs_scene::{Point2, Scene};

use crate::grid::{dilate, distance_field, line_cells, Cell, GridGeometry};
use crate::world::{Owner, World};

/// Cell states of a map.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CellState {
    /// Never observed.
    Unknown,
    /// Observed empty.
    Free,
    /// Observed blocked.
    Occupied,
}

/// The true occupancy of the floor at the base's height, rasterised from the world.
#[derive(Debug, Clone)]
pub struct TrueMap {
    /// Where the grid lies.
    pub geometry: GridGeometry,
    /// Blocked for the base's body (walls, and carriers whose underside is below its height).
    pub occupied: Vec<bool>,
    /// Inside some room's floor polygon.
    pub inside: Vec<bool>,
    /// Where the base's centre may be: inside, and farther than the inflation radius from every
    /// blocked cell.
    pub navigable: Vec<bool>,
}

impl TrueMap {
    /// Rasterises the world of `scene`.
    pub fn new(
        scene: &Scene,
        world: &World,
        resolution_m: f64,
        body_height_m: f64,
        inflation_m: f64,
    ) -> Self {
        let rooms = &scene.layout().rooms;
        let (mut min, mut max) = (Point2::new(f64::MAX, f64::MAX), Point2::new(f64::MIN, f64::MIN));
        for p in rooms.iter().flat_map(|r| r.polygon.iter()) {
            min = Point2::new(min.x.min(p.x), min.y.min(p.y));
            max = Point2::new(max.x.max(p.x), max.y.max(p.y));
        }
        let margin = 1.0;
        let geometry = GridGeometry::covering(
            Point2::new(min.x - margin, min.y - margin),
            Point2::new(max.x + margin, max.y + margin),
            resolution_m,
        );
        let mut inside = vec![false; geometry.len()];
        for (idx, cell) in inside.iter_mut().enumerate() {
            let c = geometry.center(geometry.cell(idx));
            *cell = rooms.iter().any(|r| point_in_polygon(c, &r.polygon));
        }
        let mut occupied = vec![false; geometry.len()];
        for s in world.body().solids() {
            let blocks = match s.owner {
                Owner::Wall(_) => true,
                Owner::Carrier(_) => (s.aabb.mins.z as f64) < body_height_m,
            };
            if !blocks {
                continue;
            }
            let pad = geometry.resolution_m;
            let lo = geometry
                .cell_of(Point2::new(s.aabb.mins.x as f64 - pad, s.aabb.mins.y as f64 - pad));
            let hi = geometry
                .cell_of(Point2::new(s.aabb.maxs.x as f64 + pad, s.aabb.maxs.y as f64 + pad));
            let he = s.shape.half_extents;
            for j in lo.1..=hi.1 {
                for i in lo.0..=hi.0 {
                    let Some(idx) = geometry.index((i, j)) else { continue };
                    let c = geometry.center((i, j));
                    let local = s.pose.inverse_transform_point(parry3d::math::Vector::new(
                        c.x as f32,
                        c.y as f32,
                        s.pose.translation.z,
                    ));
                    // A cell is blocked when any part of it touches the box (the box grown by half
                    // a cell), so that a LiDAR hit never lands in a cell the truth calls free.
                    let half_cell = (geometry.resolution_m / 2.0) as f32;
                    if local.x.abs() < he.x + half_cell && local.y.abs() < he.y + half_cell {
                        occupied[idx] = true;
                    }
                }
            }
        }
        let blocked: Vec<bool> = occupied.iter().zip(&inside).map(|(o, i)| *o || !*i).collect();
        let grown = dilate(&geometry, &blocked, inflation_m);
        let navigable = grown.iter().map(|g| !g).collect();
        Self { geometry, occupied, inside, navigable }
    }

    /// Free cells the robot's footprint can reach from `start`: cells within the inflation radius
    /// of a navigable cell connected to the start, that are inside and not blocked. This is the
    /// area exploration is scored against.
    pub fn reachable_free(&self, start: Point2, inflation_m: f64) -> Vec<bool> {
        let g = &self.geometry;
        let Some(s) = g.index(g.cell_of(start)) else { return vec![false; g.len()] };
        let dist = distance_field(g, &self.navigable, &[s]);
        let centres: Vec<bool> = dist.iter().map(|d| d.is_finite()).collect();
        let swept = dilate(g, &centres, inflation_m + g.resolution_m);
        swept
            .iter()
            .zip(&self.occupied)
            .zip(&self.inside)
            .map(|((sw, o), i)| *sw && !*o && *i)
            .collect()
    }

    /// Whether the base may stand with its centre at `p`.
    pub fn is_navigable(&self, p: Point2) -> bool {
        self.geometry.index(self.geometry.cell_of(p)).is_some_and(|i| self.navigable[i])
    }
}

/// Log-odds occupancy map built from LiDAR scans (M_S of Algorithm 1).
#[derive(Debug, Clone)]
pub struct OccupancyMap {
    /// Where the grid lies (the same as the true map's).
    pub geometry: GridGeometry,
    log_odds: Vec<f32>,
}

const L_HIT: f32 = 0.85;
const L_MISS: f32 = -0.4;
const L_MAX: f32 = 5.0;
const L_OCCUPIED: f32 = 0.6;
const L_FREE: f32 = -0.2;

impl OccupancyMap {
    /// An empty (all unknown) map.
    pub fn new(geometry: GridGeometry) -> Self {
        Self { geometry, log_odds: vec![0.0; geometry.len()] }
    }

    /// The state of a cell by flat index.
    pub fn state(&self, idx: usize) -> CellState {
        let l = self.log_odds[idx];
        if l >= L_OCCUPIED {
            CellState::Occupied
        } else if l <= L_FREE {
            CellState::Free
        } else {
            CellState::Unknown
        }
    }

    /// Integrates one beam from `from` that ended at `to`; `hit` when it struck something there.
    /// The local map of the beam (M_R) is merged as M_S <- M_S u (M_R \ M_S): evidence adds up in
    /// log-odds, and cells the beam never touched keep their state.
    pub fn integrate_beam(&mut self, from: Point2, to: Point2, hit: bool) {
        let g = self.geometry;
        let cells = line_cells(g.cell_of(from), g.cell_of(to));
        let n = cells.len();
        for (k, c) in cells.into_iter().enumerate() {
            let Some(idx) = g.index(c) else { continue };
            let delta = if hit && k + 1 == n { L_HIT } else { L_MISS };
            self.log_odds[idx] = (self.log_odds[idx] + delta).clamp(-L_MAX, L_MAX);
        }
    }

    /// Marks cells as seen occupied (by the base's depth sensing when a plan is blocked).
    pub fn observe_obstacles(&mut self, cells: &[usize]) {
        for &k in cells {
            if let Some(l) = self.log_odds.get_mut(k) {
                *l = L_MAX;
            }
        }
    }

    /// Cells in each state.
    pub fn states(&self) -> Vec<CellState> {
        (0..self.geometry.len()).map(|i| self.state(i)).collect()
    }

    /// Where the base may go on this map: known free, inside the grid, farther than the
    /// inflation radius from occupied and unknown cells.
    pub fn navigable(&self, inflation_m: f64) -> Vec<bool> {
        let not_free: Vec<bool> =
            (0..self.geometry.len()).map(|i| self.state(i) != CellState::Free).collect();
        let grown = dilate(&self.geometry, &not_free, inflation_m);
        grown.iter().map(|g| !g).collect()
    }

    /// Where the base may plan to go, optimistically: farther than the inflation radius from
    /// every known occupied cell (unknown cells count as passable).
    pub fn optimistic_navigable(&self, inflation_m: f64) -> Vec<bool> {
        let occupied: Vec<bool> =
            (0..self.geometry.len()).map(|i| self.state(i) == CellState::Occupied).collect();
        dilate(&self.geometry, &occupied, inflation_m).iter().map(|g| !g).collect()
    }

    /// Frontier cells: known free cells next to unknown ones, grouped into 8-connected clusters.
    pub fn frontier_clusters(&self) -> Vec<Vec<usize>> {
        let g = &self.geometry;
        let mut frontier = vec![false; g.len()];
        for (idx, f) in frontier.iter_mut().enumerate() {
            if self.state(idx) != CellState::Free {
                continue;
            }
            let c = g.cell(idx);
            *f = [(1, 0), (-1, 0), (0, 1), (0, -1)].iter().any(|(dx, dy)| {
                g.index((c.0 + dx, c.1 + dy)).is_some_and(|n| self.state(n) == CellState::Unknown)
            });
        }
        // 8-connected clusters by flood fill.
        let mut label = vec![u32::MAX; g.len()];
        let mut clusters = Vec::new();
        for start in 0..g.len() {
            if !frontier[start] || label[start] != u32::MAX {
                continue;
            }
            let id = clusters.len() as u32;
            let mut members = vec![start];
            label[start] = id;
            let mut k = 0;
            while k < members.len() {
                let c: Cell = g.cell(members[k]);
                for dx in -1..=1 {
                    for dy in -1..=1 {
                        if let Some(n) = g.index((c.0 + dx, c.1 + dy)) {
                            if frontier[n] && label[n] == u32::MAX {
                                label[n] = id;
                                members.push(n);
                            }
                        }
                    }
                }
                k += 1;
            }
            clusters.push(members);
        }
        clusters
    }

    /// Known-free cells (for scoring and segmentation).
    pub fn free_mask(&self) -> Vec<bool> {
        (0..self.geometry.len()).map(|i| self.state(i) == CellState::Free).collect()
    }
}

/// Number of cells set in a mask.
pub fn count(mask: &[bool]) -> usize {
    mask.iter().filter(|m| **m).count()
}

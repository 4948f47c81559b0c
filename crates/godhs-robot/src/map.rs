//! The map the robot builds (M_S of Algorithm 1): a log-odds occupancy grid from range scans,
//! its cell states, where the base may go on it, and its frontiers. It works on any robot's map:
//! the simulator's LiDAR and a ROS 2 `/map` fill the same grid.

use godhs_scene::Point2;

use crate::grid::{dilate, line_cells, Cell, GridGeometry};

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

    /// The evidence of every cell (log-odds of occupancy, row by row), for exact comparisons of
    /// two maps.
    pub fn log_odds(&self) -> &[f32] {
        &self.log_odds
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

    /// A map whose cells are in `states` (row-major, as [`OccupancyMap::states`] gives them): a
    /// map received as states (a ROS 2 `/map`), with the evidence of a strong observation behind
    /// each known cell. Missing states count as unknown, extra ones are ignored.
    pub fn from_states(geometry: GridGeometry, states: &[CellState]) -> Self {
        let log_odds = (0..geometry.len())
            .map(|i| match states.get(i) {
                Some(CellState::Occupied) => L_MAX,
                Some(CellState::Free) => -L_MAX,
                _ => 0.0,
            })
            .collect();
        Self { geometry, log_odds }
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

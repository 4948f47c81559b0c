//! Frontier exploration on the robot's own map (Algorithm 1, lines 2-8): which frontier to drive
//! to next, and which frontiers are done with. Driving there is the robot's part: the simulator
//! follows the path on its true floor, a ROS 2 robot hands the goal to its navigation stack.
//!
//! One round: find the frontier cells (known free next to unknown) not yet retired, in clusters
//! of at least [`FrontierSettings::min_frontier_cells`]; grow every cluster over cells the map does
//! not know as occupied, up to the sensing reach (the inflation radius plus
//! [`SENSING_MARGIN_M`]); the goal is the grown cell nearest to the base by path on the map's
//! optimistic floor (farther than the inflation radius from every known occupied cell, unknown
//! cells passable, cells the base bumped into excluded). After the robot drove there, or could
//! not move towards it at all, the frontier cells near the goal are retired, so that a frontier
//! which cannot be seen better is never chased twice; every round then retires at least one cell
//! and exploration ends on a finite grid. A robot stopped on the way keeps the frontier: it
//! replans with what its sensors revealed.

use godhs_scene::Point2;

use crate::grid::{descend, distance_field_until, neighbours4, GridGeometry};
use crate::map::{CellState, OccupancyMap};
use crate::robot::ExploreOutcome;

/// Reach of the sensors beyond the base's inflation radius within which a frontier counts as
/// seen from a goal, metres.
pub const SENSING_MARGIN_M: f64 = 0.25;

/// A base moving less than this towards its goal did not move, metres.
pub const MOVED_M: f64 = 0.1;

/// How frontier exploration chooses its goals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrontierSettings {
    /// Smallest frontier cluster worth driving to, cells.
    pub min_frontier_cells: usize,
    /// Most goals before exploration stops (a guard that a finite grid never needs).
    pub max_goals: usize,
    /// The base's inflation radius, metres.
    pub inflation_radius_m: f64,
}

/// The next place to drive to.
#[derive(Debug, Clone, PartialEq)]
pub struct FrontierGoal {
    /// The goal cell (index into the map's grid).
    pub cell: usize,
    /// Its centre.
    pub position: Point2,
    /// Cells from the base's cell to the goal on the optimistic floor, when a path exists.
    pub path: Option<Vec<usize>>,
    /// The frontier cells of the cluster the goal serves.
    cluster: Vec<usize>,
}

/// The state of one exploration: goals driven to, frontier cells retired, cells found blocked.
#[derive(Debug, Clone)]
pub struct Frontier {
    settings: FrontierSettings,
    geometry: GridGeometry,
    retired: Vec<bool>,
    bumped: Vec<bool>,
    goals: usize,
    reach_cells: u32,
    retire_radius_m: f64,
}

impl Frontier {
    /// A fresh exploration on a map of `geometry`.
    pub fn new(geometry: GridGeometry, settings: FrontierSettings) -> Self {
        let reach_cells = ((settings.inflation_radius_m + SENSING_MARGIN_M) / geometry.resolution_m)
            .ceil() as u32;
        Self {
            settings,
            geometry,
            retired: vec![false; geometry.len()],
            bumped: vec![false; geometry.len()],
            goals: 0,
            reach_cells,
            retire_radius_m: (reach_cells as f64 + 1.0) * geometry.resolution_m,
        }
    }

    /// Goals chosen so far.
    pub fn goals(&self) -> usize {
        self.goals
    }

    /// The next goal from `here` on `map`, or how exploration ends.
    pub fn next_goal(
        &mut self,
        map: &OccupancyMap,
        here: Point2,
    ) -> Result<FrontierGoal, ExploreOutcome> {
        if self.goals >= self.settings.max_goals {
            return Err(ExploreOutcome::GoalLimit);
        }
        let g = self.geometry;
        if map.geometry != g {
            return Err(ExploreOutcome::Complete);
        }
        let mut passable = map.optimistic_navigable(self.settings.inflation_radius_m);
        for (p, b) in passable.iter_mut().zip(&self.bumped) {
            *p &= !*b;
        }
        let hi = g.index(g.cell_of(here)).ok_or(ExploreOutcome::Complete)?;
        passable[hi] = true;

        // Frontier cells, not yet retired, in clusters of a useful size.
        let clusters: Vec<Vec<usize>> = map
            .frontier_clusters()
            .into_iter()
            .map(|c| c.into_iter().filter(|&k| !self.retired[k]).collect::<Vec<_>>())
            .filter(|c: &Vec<usize>| c.len() >= self.settings.min_frontier_cells)
            .collect();
        if clusters.is_empty() {
            return Err(ExploreOutcome::Complete);
        }
        // Multi-source BFS from all frontier cells, up to the sensing reach.
        let mut owner = vec![u32::MAX; g.len()];
        let mut depth = vec![u32::MAX; g.len()];
        let mut queue = std::collections::VecDeque::new();
        for (ci, c) in clusters.iter().enumerate() {
            for &k in c {
                if owner[k] == u32::MAX {
                    owner[k] = ci as u32;
                    depth[k] = 0;
                    queue.push_back(k);
                }
            }
        }
        while let Some(k) = queue.pop_front() {
            if depth[k] >= self.reach_cells {
                continue;
            }
            for n in neighbours4(&g, k) {
                if owner[n] == u32::MAX && map.state(n) != CellState::Occupied {
                    owner[n] = owner[k];
                    depth[n] = depth[k] + 1;
                    queue.push_back(n);
                }
            }
        }
        let (dist, found) = distance_field_until(&g, &passable, &[hi], |k| owner[k] != u32::MAX);
        let goal = found.ok_or(ExploreOutcome::Complete)?;
        self.goals += 1;
        let mut clusters = clusters;
        let cluster = std::mem::take(&mut clusters[owner[goal] as usize]);
        Ok(FrontierGoal {
            cell: goal,
            position: g.center(g.cell(goal)),
            path: descend(&g, &passable, &dist, goal),
            cluster,
        })
    }

    /// The base cannot enter `cell` (it bumped into it, or could not squeeze past it
    /// diagonally): never planned through again.
    pub fn bump(&mut self, cell: usize) {
        if let Some(b) = self.bumped.get_mut(cell) {
            *b = true;
        }
    }

    /// The robot is done driving towards `goal`: whether it arrived, and whether it moved at all
    /// (more than [`MOVED_M`]). An arrival, or no movement, retires the goal's frontier cells
    /// near it; a robot stopped on the way keeps them, to replan with what it sensed.
    pub fn settle(&mut self, goal: &FrontierGoal, arrived: bool, moved: bool) {
        if !arrived && moved {
            return;
        }
        let g = self.geometry;
        for &k in &goal.cluster {
            if g.center(g.cell(k)).distance(goal.position) <= self.retire_radius_m {
                self.retired[k] = true;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 4 m x 2 m grid whose left 1 m is known free (the rest unknown), with a wall along the
    /// bottom edge.
    fn half_known() -> OccupancyMap {
        let g = GridGeometry::covering(Point2::new(0.0, 0.0), Point2::new(4.0, 2.0), 0.1);
        let mut map = OccupancyMap::new(g);
        for j in 0..g.height as i32 {
            let y = g.center((0, j)).y;
            for _ in 0..2 {
                map.integrate_beam(Point2::new(0.05, y), Point2::new(0.95, y), false);
            }
        }
        let wall: Vec<usize> = (0..g.width as i32).filter_map(|i| g.index((i, 0))).collect();
        map.observe_obstacles(&wall);
        map
    }

    fn settings() -> FrontierSettings {
        FrontierSettings { min_frontier_cells: 3, max_goals: 10, inflation_radius_m: 0.2 }
    }

    #[test]
    fn the_goal_serves_the_frontier_and_is_reached_on_the_optimistic_floor() {
        let map = half_known();
        let mut f = Frontier::new(map.geometry, settings());
        let here = Point2::new(0.3, 1.0);
        let goal = f.next_goal(&map, here).unwrap();
        // Within the sensing reach of the frontier (the column of cells centred at x = 0.95 m),
        // at its edge nearest the base.
        let reach = ((0.2 + SENSING_MARGIN_M) / 0.1).ceil() * 0.1;
        assert!((goal.position.x - (0.95 - reach)).abs() < 1e-9, "{:?}", goal.position);
        let path = goal.path.as_ref().unwrap();
        assert_eq!(*path.last().unwrap(), goal.cell);
        assert_eq!(path[0], map.geometry.index(map.geometry.cell_of(here)).unwrap());
        assert_eq!(f.goals(), 1);
    }

    #[test]
    fn a_settled_frontier_is_not_chased_again_and_the_exploration_ends() {
        let map = half_known();
        let mut f = Frontier::new(map.geometry, settings());
        let here = Point2::new(0.3, 1.0);
        let mut seen = Vec::new();
        let end = loop {
            match f.next_goal(&map, here) {
                Ok(goal) => {
                    assert!(!seen.contains(&goal.cell), "goal {} chased twice", goal.cell);
                    seen.push(goal.cell);
                    // The map never changes: the robot arrives and sees nothing new.
                    f.settle(&goal, true, true);
                }
                Err(end) => break end,
            }
        };
        assert_eq!(end, ExploreOutcome::Complete);
        assert!(!seen.is_empty());
    }

    #[test]
    fn a_robot_stopped_on_the_way_keeps_its_frontier() {
        let map = half_known();
        let mut f = Frontier::new(map.geometry, settings());
        let here = Point2::new(0.3, 1.0);
        let first = f.next_goal(&map, here).unwrap();
        f.settle(&first, false, true);
        assert_eq!(f.next_goal(&map, here).unwrap().cell, first.cell);
    }

    #[test]
    fn bumped_cells_are_planned_around_and_the_goal_guard_holds() {
        let map = half_known();
        let mut f = Frontier::new(map.geometry, settings());
        let here = Point2::new(0.3, 1.0);
        let first = f.next_goal(&map, here).unwrap();
        let path = first.path.clone().unwrap();
        let blocked = path[path.len() / 2];
        f.bump(blocked);
        let again = f.next_goal(&map, here).unwrap();
        assert!(!again.path.unwrap().contains(&blocked));
        let mut f = Frontier::new(map.geometry, FrontierSettings { max_goals: 1, ..settings() });
        assert!(f.next_goal(&map, here).is_ok());
        assert_eq!(f.next_goal(&map, here), Err(ExploreOutcome::GoalLimit));
    }

    #[test]
    fn a_map_of_another_grid_or_a_base_off_the_grid_ends_the_exploration() {
        let map = half_known();
        let other = GridGeometry::covering(Point2::new(0.0, 0.0), Point2::new(1.0, 1.0), 0.1);
        let mut f = Frontier::new(other, settings());
        assert_eq!(f.next_goal(&map, Point2::new(0.3, 0.5)), Err(ExploreOutcome::Complete));
        let mut f = Frontier::new(map.geometry, settings());
        assert_eq!(f.next_goal(&map, Point2::new(-5.0, 1.0)), Err(ExploreOutcome::Complete));
    }
}

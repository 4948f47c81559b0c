//! Autonomous frontier exploration (Algorithm 1, lines 2-8), the simulator's part of it.
//!
//! The goals come from [`godhs_robot::Frontier`], on the robot's own map: the nearest
//! frontier by path on the optimistic floor (unknown cells passable). The simulator drives the
//! path until the next cell would collide in the real world (its bumper and 3D sensing stop it
//! there), scanning every `scan_spacing_m` and recognising doors and carriers on the way; the
//! scans reveal what blocked it, the blocked cell is never planned through again, and the next
//! round replans. Exploration ends when no reachable frontier is left (or after `max_goals`).

use godhs_robot::{ExploreStep, Travel};
use godhs_robot::{Frontier, FrontierSettings, MOVED_M};

use crate::maps::count;
use crate::sim::Simulator;

pub use godhs_robot::{ExplorationReport, ExploreOutcome};

impl Simulator {
    /// Explores until no reachable frontier is left.
    pub fn explore(&mut self) -> ExplorationReport {
        let mut report = godhs_robot::explore_to_completion(self);
        let (explored, reachable) = self.exploration_areas();
        report.explored_free_m2 = explored;
        report.reachable_free_m2 = reachable;
        report.coverage = if reachable > 0.0 { explored / reachable } else { 1.0 };
        report
    }

    /// One round of exploration: the next frontier goal, driven towards; the first step of an
    /// exploration scans first.
    pub fn explore_step(&mut self) -> ExploreStep {
        let inflation = self.config().base.inflation_radius_m;
        let g = self.map().geometry;
        let mut frontier = match self.frontier.take() {
            Some(f) => f,
            None => {
                self.lidar_scan();
                self.sense_landmarks();
                let cfg = self.config().explore;
                let settings = FrontierSettings {
                    min_frontier_cells: cfg.min_frontier_cells,
                    max_goals: cfg.max_goals,
                    inflation_radius_m: inflation,
                };
                Frontier::new(g, settings)
            }
        };
        let here = self.state().base.position();
        let goal = match frontier.next_goal(self.map(), here) {
            Ok(goal) => goal,
            // Finished: the next step starts a new exploration.
            Err(outcome) => return ExploreStep::Finished(outcome),
        };
        let (t0, d0) = (self.time_s(), self.base_path_m());
        let mut arrived = true;
        if let Some(path) = &goal.path {
            let truth = &self.true_map().navigable;
            // The first cell the base cannot enter: blocked, or reached by a diagonal step that
            // cuts a blocked corner.
            let stop = (0..path.len())
                .find(|&s| {
                    let k = path[s];
                    if !truth[k] {
                        return true;
                    }
                    if s == 0 {
                        return false;
                    }
                    let (a, b) = (g.cell(path[s - 1]), g.cell(k));
                    let corner1 = g.index((b.0, a.1)).is_none_or(|c| !truth[c]);
                    let corner2 = g.index((a.0, b.1)).is_none_or(|c| !truth[c]);
                    a.0 != b.0 && a.1 != b.1 && (corner1 || corner2)
                })
                .unwrap_or(path.len());
            arrived = stop == path.len();
            self.drive_cells(&path[..stop.max(1)], true);
            if !arrived {
                let truth = &self.true_map().navigable;
                if !truth[path[stop]] {
                    frontier.bump(path[stop]);
                } else if stop > 0 {
                    let (a, b) = (g.cell(path[stop - 1]), g.cell(path[stop]));
                    for c in [(b.0, a.1), (a.0, b.1)] {
                        if let Some(k) = g.index(c).filter(|&k| !truth[k]) {
                            frontier.bump(k);
                        }
                    }
                }
                // The base's depth sensing sees what stopped it: the obstacles that make the
                // next cell unsafe enter the map.
                let blocked = g.center(g.cell(path[stop]));
                let r = inflation + 2.0 * g.resolution_m;
                let cells: Vec<usize> = (0..g.len())
                    .filter(|&k| self.true_map().occupied[k] || !self.true_map().inside[k])
                    .filter(|&k| g.center(g.cell(k)).distance(blocked) <= r)
                    .collect();
                self.map_mut().observe_obstacles(&cells);
            }
        }
        self.lidar_scan();
        self.sense_landmarks();
        let moved = self.state().base.position().distance(here) > MOVED_M;
        frontier.settle(&goal, arrived, moved);
        self.frontier = Some(frontier);
        ExploreStep::Drove {
            goal: goal.position,
            arrived,
            travel: Travel { length_m: self.base_path_m() - d0, time_s: self.time_s() - t0 },
        }
    }

    /// `(explored, reachable)` free floor in square metres: the map's known free cells within the
    /// reachable free area, and that area (ground truth).
    pub fn exploration_areas(&self) -> (f64, f64) {
        let g = self.map().geometry;
        let start = self.start_pose().position();
        let reachable =
            self.true_map().reachable_free(start, self.config().base.inflation_radius_m);
        let free = self.map().free_mask();
        let both: Vec<bool> = reachable.iter().zip(&free).map(|(r, f)| *r && *f).collect();
        (count(&both) as f64 * g.cell_area_m2(), count(&reachable) as f64 * g.cell_area_m2())
    }
}

//! Autonomous frontier exploration (Algorithm 1, lines 2-8).
//!
//! Loop: scan; find frontier cells (known free next to unknown) and group them; for every group
//! find the base position closest by path that is within sensing reach of it (within the
//! inflation radius plus 0.25 m); drive to the nearest such goal, scanning every
//! `scan_spacing_m` and recognising doors and carriers on the way; then retire the frontier cells
//! near the goal, so that a frontier which cannot be seen better is never chased twice. Stop when
//! no reachable frontier is left (or after `max_goals`, a guard that a finite grid never needs:
//! every round retires at least one cell).
//!
//! The base plans on its own map, optimistically: any cell farther than the inflation radius from
//! a known occupied cell may be crossed, unknown ones included. It drives the plan until the next
//! cell would collide in the real world (its bumper and 3D sensing stop it there), scanning on
//! the way; the scans reveal what blocked it, and the next round replans.

use std::collections::VecDeque;

use crate::grid::{descend, distance_field_until, neighbours4};
use crate::maps::{count, CellState};
use crate::sim::Simulator;

pub use godhs_robot::{ExplorationReport, ExploreOutcome};

impl Simulator {
    /// Explores until no reachable frontier is left.
    pub fn explore(&mut self) -> ExplorationReport {
        let t0 = self.time_s();
        let d0 = self.base_path_m();
        let cfg = self.config().explore;
        let inflation = self.config().base.inflation_radius_m;
        let g = self.map().geometry;
        let reach_cells = ((inflation + 0.25) / g.resolution_m).ceil() as u32;
        let retire_radius_m = (reach_cells as f64 + 1.0) * g.resolution_m;
        let mut retired = vec![false; g.len()];
        // Cells the base found it cannot enter (bumped into, or a diagonal squeeze it could not
        // make): never planned through again.
        let mut bumped = vec![false; g.len()];
        self.lidar_scan();
        self.sense_landmarks();
        let mut goals = 0;
        let outcome = loop {
            if goals >= cfg.max_goals {
                break ExploreOutcome::GoalLimit;
            }
            let mut passable = self.map().optimistic_navigable(inflation);
            for (p, b) in passable.iter_mut().zip(&bumped) {
                *p &= !*b;
            }
            let here = self.state().base.position();
            let Some(hi) = g.index(g.cell_of(here)) else { break ExploreOutcome::Complete };
            passable[hi] = true;

            // Frontier cells, not yet retired, in clusters of a useful size.
            let clusters: Vec<Vec<usize>> = self
                .map()
                .frontier_clusters()
                .into_iter()
                .map(|c| c.into_iter().filter(|&k| !retired[k]).collect::<Vec<_>>())
                .filter(|c: &Vec<usize>| c.len() >= cfg.min_frontier_cells)
                .collect();
            if clusters.is_empty() {
                break ExploreOutcome::Complete;
            }
            // Multi-source BFS from all frontier cells, up to the sensing reach.
            let mut owner = vec![u32::MAX; g.len()];
            let mut depth = vec![u32::MAX; g.len()];
            let mut queue = VecDeque::new();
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
                if depth[k] >= reach_cells {
                    continue;
                }
                for n in neighbours4(&g, k) {
                    if owner[n] == u32::MAX && self.map().state(n) != CellState::Occupied {
                        owner[n] = owner[k];
                        depth[n] = depth[k] + 1;
                        queue.push_back(n);
                    }
                }
            }
            let (dist, found) =
                distance_field_until(&g, &passable, &[hi], |k| owner[k] != u32::MAX);
            let best = found.map(|k| (dist[k], k, owner[k] as usize));
            let Some((_, goal, cluster)) = best else { break ExploreOutcome::Complete };
            goals += 1;
            let before = self.state().base.position();
            let mut arrived = true;
            if let Some(path) = descend(&g, &passable, &dist, goal) {
                let truth = &self.true_map().navigable;
                // The first cell the base cannot enter: blocked, or reached by a diagonal step
                // that cuts a blocked corner.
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
                let driven = &path[..stop.max(1)];
                self.drive_cells(driven, true);
                if !arrived {
                    let truth = &self.true_map().navigable;
                    if !truth[path[stop]] {
                        bumped[path[stop]] = true;
                    } else if stop > 0 {
                        let (a, b) = (g.cell(path[stop - 1]), g.cell(path[stop]));
                        for c in [(b.0, a.1), (a.0, b.1)] {
                            if let Some(k) = g.index(c).filter(|&k| !truth[k]) {
                                bumped[k] = true;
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
            // Retire the frontier cells near the goal once the robot has looked from there, or
            // when it could not move towards it at all, so every round makes progress; a robot
            // stopped on the way replans with what its scans revealed.
            let moved = self.state().base.position().distance(before) > 0.1;
            if arrived || !moved {
                let at = g.center(g.cell(goal));
                for &k in &clusters[cluster] {
                    if g.center(g.cell(k)).distance(at) <= retire_radius_m {
                        retired[k] = true;
                    }
                }
            }
        };
        let (explored, reachable) = self.exploration_areas();
        ExplorationReport {
            outcome,
            goals,
            path_m: self.base_path_m() - d0,
            time_s: self.time_s() - t0,
            explored_free_m2: explored,
            reachable_free_m2: reachable,
            coverage: if reachable > 0.0 { explored / reachable } else { 1.0 },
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

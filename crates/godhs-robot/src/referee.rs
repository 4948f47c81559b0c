//! What only an evaluator may see: the scene (ground truth included) and the true floor plan.
//!
//! A [`Referee`] is handed to the search only for metrics, pictures and the Oracle strategy; the
//! planner never receives one, and a real robot has none. Everything a searcher uses to decide
//! comes through [`crate::Robot`].

use godhs_scene::{Point2, Scene};

use crate::grid::{dilate, distance_field, GridGeometry};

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

/// The evaluator's handle on an episode: the scene as it truly is and its true floor plan.
#[derive(Debug, Clone)]
pub struct Referee {
    /// The scene, ground truth included.
    pub scene: Scene,
    /// The true occupancy of the floor.
    pub truth: TrueMap,
}

impl Referee {
    /// The track id under which the robot's perception knows the scene's carrier `id` (the
    /// simulator's tracker uses the scene's ids; a tracker of a real robot would be matched here).
    pub fn track_of(&self, id: &str) -> Option<String> {
        self.scene.layout().carriers.iter().any(|c| c.id.as_str() == id).then(|| id.to_owned())
    }
}

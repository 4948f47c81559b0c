//! Navigation distances for ordering chassis poses: shortest collision-free path lengths on the
//! navigable map (the base's centre, inflated by its footprint), not straight lines.
//!
//! Paths between poses around one carrier stay near it, so the Dijkstra searches run on a window
//! of the map: the carrier's box grown by [`WINDOW_MARGIN_M`], grown further to hold the robot's
//! start. A pose a path cannot reach within the window is at infinite distance.

use godhs_robot::GridGeometry;
use godhs_scene::Point2;

/// How far the window reaches beyond the carrier's box, metres.
pub const WINDOW_MARGIN_M: f64 = 2.0;

/// A window of the navigable map.
#[derive(Debug, Clone)]
pub struct NavWindow {
    /// The window's grid (a sub-grid of the map's).
    pub geometry: GridGeometry,
    /// Navigable cells of the window.
    pub navigable: Vec<bool>,
}

impl NavWindow {
    /// The window of `navigable` (on `map`) covering `[min, max]`, clipped to the map.
    pub fn new(map: &GridGeometry, navigable: &[bool], min: Point2, max: Point2) -> Self {
        let lo = map.cell_of(min);
        let hi = map.cell_of(max);
        let i0 = lo.0.clamp(0, map.width as i32 - 1);
        let j0 = lo.1.clamp(0, map.height as i32 - 1);
        let i1 = hi.0.clamp(i0, map.width as i32 - 1);
        let j1 = hi.1.clamp(j0, map.height as i32 - 1);
        let r = map.resolution_m;
        let geometry = GridGeometry {
            x0: map.x0 + i0 as f64 * r,
            y0: map.y0 + j0 as f64 * r,
            resolution_m: r,
            width: (i1 - i0 + 1) as usize,
            height: (j1 - j0 + 1) as usize,
        };
        let mut nav = vec![false; geometry.len()];
        for j in 0..geometry.height {
            for i in 0..geometry.width {
                let src = map.index((i0 + i as i32, j0 + j as i32));
                nav[j * geometry.width + i] = src.is_some_and(|k| navigable.get(k) == Some(&true));
            }
        }
        Self { geometry, navigable: nav }
    }

    /// The whole map as one window (for ways that leave a smaller one).
    pub fn whole(map: &GridGeometry, navigable: &[bool]) -> Self {
        let navigable = (0..map.len()).map(|k| navigable.get(k) == Some(&true)).collect();
        Self { geometry: *map, navigable }
    }

    /// Whether the base may stand at `p`.
    pub fn is_navigable(&self, p: Point2) -> bool {
        self.geometry.index(self.geometry.cell_of(p)).is_some_and(|k| self.navigable[k])
    }

    /// Path lengths from `from` to every cell of the window (the cells around `from` count as
    /// passable: [`godhs_robot::field_from`]).
    pub fn field_from(&self, from: Point2) -> Vec<f64> {
        godhs_robot::field_from(&self.geometry, &self.navigable, from)
    }

    /// The value of a field at `p`.
    pub fn at(&self, field: &[f64], p: Point2) -> f64 {
        self.geometry
            .index(self.geometry.cell_of(p))
            .and_then(|k| field.get(k).copied())
            .unwrap_or(f64::INFINITY)
    }

    /// The matrix of path lengths between `points` (symmetrised by the smaller direction).
    ///
    /// Each point's search stops once the other points' cells are settled
    /// ([`godhs_robot::distances_from`]): the numbers of [`Self::field_from`] read at them.
    pub fn matrix(&self, points: &[Point2]) -> Vec<Vec<f64>> {
        let g = &self.geometry;
        let cells: Vec<Option<usize>> = points.iter().map(|p| g.index(g.cell_of(*p))).collect();
        let on_grid: Vec<usize> = cells.iter().flatten().copied().collect();
        // from[a][b]: the length from `points[a]` to `points[b]`'s cell.
        let from: Vec<Vec<f64>> = points
            .iter()
            .map(|p| {
                let d = godhs_robot::distances_from(g, &self.navigable, *p, &on_grid);
                let mut at = d.into_iter();
                cells
                    .iter()
                    .map(|c| match c {
                        Some(_) => at.next().unwrap_or(f64::INFINITY),
                        None => f64::INFINITY,
                    })
                    .collect()
            })
            .collect();
        let n = points.len();
        let mut m = vec![vec![0.0; n]; n];
        for a in 0..n {
            for b in 0..n {
                if a != b {
                    m[a][b] = from[a][b].min(from[b][a]);
                }
            }
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;

    /// The matrix read from whole fields, as it was built before the searches stopped early.
    fn from_fields(w: &NavWindow, points: &[Point2]) -> Vec<Vec<f64>> {
        let fields: Vec<Vec<f64>> = points.iter().map(|p| w.field_from(*p)).collect();
        let n = points.len();
        let mut m = vec![vec![0.0; n]; n];
        for a in 0..n {
            for b in 0..n {
                if a != b {
                    m[a][b] = w.at(&fields[a], points[b]).min(w.at(&fields[b], points[a]));
                }
            }
        }
        m
    }

    #[test]
    fn the_matrix_is_the_whole_fields_numbers_to_the_bit() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for trial in 0..60 {
            let r = [0.05, 0.1, 0.25][trial % 3];
            let geometry = GridGeometry {
                x0: -1.0,
                y0: 0.5,
                resolution_m: r,
                width: rng.random_range(5..60),
                height: rng.random_range(5..60),
            };
            let navigable: Vec<bool> = (0..geometry.len()).map(|_| rng.random_bool(0.7)).collect();
            let w = NavWindow { geometry, navigable };
            let (x1, y1) = (-1.0 + geometry.width as f64 * r, 0.5 + geometry.height as f64 * r);
            // Points inside the window, and a few off it.
            let points: Vec<Point2> = (0..rng.random_range(1..9))
                .map(|_| {
                    Point2::new(rng.random_range(-1.5..x1 + 0.5), rng.random_range(0.0..y1 + 0.5))
                })
                .collect();
            let got = w.matrix(&points);
            let want = from_fields(&w, &points);
            let bits = |m: &Vec<Vec<f64>>| -> Vec<Vec<u64>> {
                m.iter().map(|row| row.iter().map(|d| d.to_bits()).collect()).collect()
            };
            assert_eq!(bits(&got), bits(&want), "trial {trial}: {points:?}");
        }
    }
}

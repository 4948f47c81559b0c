//! The planner's picture of the world, from what the robot sensed only: where the base may
//! stand (its map, inflated by the base's radius) and what may hide a carrier's points from the
//! camera (the boxes perception reported for carriers, and the map's occupied cells that lie
//! under no carrier, taken as walls of [`WALL_HEIGHT_M`]).

use godhs_scene::{Feature, Point2};

use crate::grid::{dilate, distance_field_until, GridGeometry};
use crate::map::{CellState, OccupancyMap};
use crate::perception::CarrierSighting;
use crate::solid::{carrier_optical_shape, CarrierShape, Owner, Solid};
use crate::spec::BaseConfig;

/// Where the base's centre may stand: known free cells of `map` outside the boxes perception
/// reported for carriers whose underside is below the base's body (a 2D scan misses a
/// tabletop above its plane; the detector's box does not), farther than the base's inflation
/// radius plus one cell from everything else; and every cell the base's centre passed over along
/// `trail` ([`trail_cells`]; the extra cell of caution would otherwise close doorways it drove
/// through).
pub fn navigable(
    map: &OccupancyMap,
    carriers: &[CarrierSighting],
    base: &BaseConfig,
    trail: &[Point2],
) -> Vec<bool> {
    let g = map.geometry;
    let mut blocked: Vec<bool> = (0..g.len()).map(|k| map.state(k) != CellState::Free).collect();
    // A cell is blocked when it comes within a cell of the box (a reported box is an estimate).
    for s in carriers.iter().filter(|s| s.elevation_m < base.body_height_m) {
        for k in s.footprint_cells(&g, g.resolution_m) {
            blocked[k] = true;
        }
    }
    // A range hit marks the cell it lands in; the surface can lie up to a cell nearer than that
    // cell's free neighbour suggests, so the map is inflated by one cell more than the radius.
    let mut out: Vec<bool> =
        dilate(&g, &blocked, base.inflation_radius_m + g.resolution_m).iter().map(|b| !b).collect();
    for p in trail.iter().filter(|p| p.x.is_finite() && p.y.is_finite()) {
        if let Some(k) = g.index(g.cell_of(*p)) {
            out[k] = true;
        }
    }
    // Between the points, cells a range hit marked stay blocked: the base passed their corner,
    // not their middle.
    for k in trail_cells(&g, trail) {
        if map.state(k) != CellState::Occupied {
            out[k] = true;
        }
    }
    out
}

/// Consecutive points of a trail at most this far apart (metres) are joined by the straight
/// segment between them: the base drove from one to the other. The simulator's trail is a path
/// of neighbouring cells, a robot's a sampled odometry; points farther apart (a relocalisation, a
/// gap in the log) are not joined, so that a jump never opens a way through a wall. Set by that
/// reasoning, not tuned on any split.
pub const TRAIL_JOIN_M: f64 = 0.5;

/// The cells the base's centre crossed between consecutive points of `trail` at most
/// [`TRAIL_JOIN_M`] apart, as a chain of side neighbours: where the segment steps from a cell to
/// a diagonal one (through their common corner), both cells beside the step. Distances on the
/// grid take a diagonal step only where both of those are passable, so a trail of diagonal
/// neighbours alone (a drive at 45 degrees) would leave a base that drove in unable to find its
/// way back out (val house 30: the base in a pocket of 27 cells after driving to a carrier in a
/// nook, every plan from there refused as unreachable). Flat indices, in trail order, repeats
/// kept.
pub fn trail_cells(g: &GridGeometry, trail: &[Point2]) -> Vec<usize> {
    let mut out = Vec::new();
    for w in trail.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = a.distance(b);
        if !len.is_finite() || len > TRAIL_JOIN_M {
            continue;
        }
        // Samples a quarter of a cell apart: consecutive samples lie in the same cell or in
        // neighbours (side or diagonal).
        let n = ((len / (g.resolution_m / 4.0)).ceil() as usize).max(1);
        let mut prev = g.cell_of(a);
        for s in 1..=n {
            let t = s as f64 / n as f64;
            let c = g.cell_of(Point2::new(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)));
            if c != prev {
                if c.0 != prev.0 && c.1 != prev.1 {
                    out.extend(g.index((c.0, prev.1)));
                    out.extend(g.index((prev.0, c.1)));
                }
                out.extend(g.index(c));
            }
            prev = c;
        }
    }
    out
}

/// Height given to occupied map cells that lie under no recognised carrier (walls), metres: a
/// 2D map does not say how tall an obstacle is, and the walls of a house reach the ceiling.
pub const WALL_HEIGHT_M: f64 = 2.5;

/// The optical shape inputs of a recognised carrier: its reported box and structure.
pub fn shape_of(s: &CarrierSighting) -> CarrierShape {
    CarrierShape {
        pose: godhs_scene::Pose2::new(s.position[0], s.position[1], s.yaw_rad),
        size_m: s.size_m,
        elevation_m: s.elevation_m,
        openable: s.openable,
        inside: s.features.contains(&Feature::Inside),
        bottom: s.features.contains(&Feature::Bottom),
    }
}

/// A carrier whose box begins higher than this above the floor stands on no floor cell (a
/// painting or a shelf on a wall): the occupied cells under it are what holds it up.
pub const OFF_FLOOR_M: f64 = 0.1;

/// Solids that may hide things from the camera: every carrier of `carriers` as its closed
/// optical shape (owner `Carrier(k)`, `k` its index in `carriers`), and every row run of
/// occupied cells of `map` outside the boxes (grown by one cell) of the carriers standing on
/// the floor as wall blocks, row runs with the same columns in consecutive rows merged. The
/// cells under a carrier off the floor ([`OFF_FLOOR_M`]) stay walls: a painting does not punch
/// a hole into the wall it hangs on (val house 29: a sofa was approached through one, from the
/// next room, and its focused scan saw nothing).
pub fn occluders(map: &OccupancyMap, carriers: &[CarrierSighting]) -> Vec<Solid> {
    let mut out: Vec<Solid> = Vec::new();
    for (k, s) in carriers.iter().enumerate() {
        out.extend(carrier_optical_shape(k, &shape_of(s), false));
    }
    let g = map.geometry;
    let pad = g.resolution_m;
    let under_carrier = |p: Point2| {
        carriers.iter().filter(|s| s.elevation_m <= OFF_FLOOR_M).any(|s| {
            let pose = godhs_scene::Pose2::new(s.position[0], s.position[1], s.yaw_rad);
            let l = pose.inverse_transform(p);
            l.x.abs() <= s.size_m[0] / 2.0 + pad && l.y.abs() <= s.size_m[1] / 2.0 + pad
        })
    };
    let wall = |i: i32, j: i32| {
        g.index((i, j)).is_some_and(|k| {
            map.state(k) == CellState::Occupied && !under_carrier(g.center((i, j)))
        })
    };
    // Row runs of wall cells, then runs with the same columns in consecutive rows merged into
    // one block (a wall along y is one block, not one per row).
    let (nx, ny) = (g.width as i32, g.height as i32);
    let mut open: std::collections::BTreeMap<(i32, i32), i32> = Default::default();
    let mut blocks: Vec<(i32, i32, i32, i32)> = Vec::new();
    for j in 0..=ny {
        let mut runs: Vec<(i32, i32)> = Vec::new();
        let mut i = 0;
        while j < ny && i < nx {
            if !wall(i, j) {
                i += 1;
                continue;
            }
            let start = i;
            while i < nx && wall(i, j) {
                i += 1;
            }
            runs.push((start, i - 1));
        }
        let ended: Vec<(i32, i32)> = open.keys().filter(|r| !runs.contains(r)).copied().collect();
        for r in ended {
            let j0 = open.remove(&r).unwrap_or(j);
            blocks.push((r.0, r.1, j0, j - 1));
        }
        for r in runs {
            open.entry(r).or_insert(j);
        }
    }
    blocks.sort_unstable();
    for (i0, i1, j0, j1) in blocks {
        let (a, b) = (g.center((i0, j0)), g.center((i1, j1)));
        out.push(Solid::new(
            Owner::Wall(out.len()),
            [(a.x + b.x) / 2.0, (a.y + b.y) / 2.0, WALL_HEIGHT_M / 2.0],
            [
                (b.x - a.x + g.resolution_m) / 2.0,
                (b.y - a.y + g.resolution_m) / 2.0,
                WALL_HEIGHT_M / 2.0,
            ],
            0.0,
        ));
    }
    out
}

/// How far around the base every cell counts as passable when distances are measured from it,
/// metres: the base stands where it stands, and the sensed floor ([`navigable`]) is up to a cell
/// and a half more conservative than the floor it could stand on, so its own cell, and its
/// neighbours, may be marked blocked.
pub const ESCAPE_M: f64 = 0.15;

/// Path lengths on `navigable` from a base at `from` to every cell (cells within [`ESCAPE_M`] of
/// `from` count as passable); infinite everywhere when `from` is off the grid.
pub fn field_from(g: &GridGeometry, navigable: &[bool], from: Point2) -> Vec<f64> {
    field_from_until(g, navigable, from, |_| false)
}

/// [`field_from`]'s lengths at `cells` only (flat indices; infinite for one off the grid), the
/// same numbers: the search stops once every one of them is settled (a cell's distance does
/// not change after it is settled, the steps being longer than the distances' rounding).
pub fn distances_from(
    g: &GridGeometry,
    navigable: &[bool],
    from: Point2,
    cells: &[usize],
) -> Vec<f64> {
    let mut pending = vec![false; g.len()];
    let mut left = 0usize;
    for &k in cells {
        if k < pending.len() && !pending[k] {
            pending[k] = true;
            left += 1;
        }
    }
    let pending = std::cell::RefCell::new(pending);
    let left = std::cell::Cell::new(left);
    let field = field_from_until(g, navigable, from, |k| {
        let mut p = pending.borrow_mut();
        if p[k] {
            p[k] = false;
            left.set(left.get() - 1);
        }
        left.get() == 0
    });
    cells.iter().map(|&k| field.get(k).copied().unwrap_or(f64::INFINITY)).collect()
}

fn field_from_until(
    g: &GridGeometry,
    navigable: &[bool],
    from: Point2,
    goal: impl Fn(usize) -> bool,
) -> Vec<f64> {
    let Some(s) = g.index(g.cell_of(from)) else { return vec![f64::INFINITY; g.len()] };
    let mut passable = navigable.to_vec();
    let c = g.cell_of(from);
    let r = (ESCAPE_M / g.resolution_m).ceil() as i32;
    for j in c.1 - r..=c.1 + r {
        for i in c.0 - r..=c.0 + r {
            if let Some(k) = g.index((i, j)) {
                if g.center((i, j)).distance(from) <= ESCAPE_M {
                    passable[k] = true;
                }
            }
        }
    }
    passable[s] = true;
    distance_field_until(g, &passable, &[s], goal).0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::GridGeometry;
    use crate::solid::SolidSet;

    /// A 3 m x 2 m map, free, with an L of occupied cells: a wall along y and one along x.
    fn map() -> (OccupancyMap, Vec<usize>) {
        let g = GridGeometry::covering(Point2::new(0.0, 0.0), Point2::new(3.0, 2.0), 0.05);
        let mut m = OccupancyMap::new(g);
        for j in 0..g.height as i32 {
            let y = g.center((0, j)).y;
            m.integrate_beam(Point2::new(0.0, y), Point2::new(2.99, y), false);
        }
        let wall: Vec<usize> = (0..g.len())
            .filter(|&k| {
                let c = g.center(g.cell(k));
                (c.x > 1.0 && c.x < 1.1 && c.y > 0.2) || (c.y > 1.8 && c.y < 1.9 && c.x > 1.0)
            })
            .collect();
        m.observe_obstacles(&wall);
        (m, wall)
    }

    #[test]
    fn wall_blocks_cover_exactly_the_occupied_cells_in_few_blocks() {
        let (m, wall) = map();
        let g = m.geometry;
        let solids = occluders(&m, &[]);
        // Two walls: the one along y merges its rows into one block, the one along x has its
        // two rows; the corner splits the y wall where the rows differ.
        assert!(solids.len() <= 4, "{} blocks", solids.len());
        let inside = |s: &Solid, p: Point2| {
            (p.x as f32 - s.aabb.mins.x) >= 0.0
                && (s.aabb.maxs.x - p.x as f32) >= 0.0
                && (p.y as f32 - s.aabb.mins.y) >= 0.0
                && (s.aabb.maxs.y - p.y as f32) >= 0.0
        };
        for k in 0..g.len() {
            let c = g.center(g.cell(k));
            let covered = solids.iter().any(|s| inside(s, c));
            assert_eq!(covered, wall.contains(&k), "cell {:?}", g.cell(k));
        }
    }

    #[test]
    fn a_painting_on_a_wall_leaves_it_a_wall_and_a_cabinet_on_the_floor_takes_its_cells() {
        let (m, _) = map();
        let sighting = |track: &str, x: f64, size: [f64; 3], elevation_m: f64| CarrierSighting {
            track: track.into(),
            label: track.into(),
            position: [x, 1.0],
            yaw_rad: 0.0,
            size_m: size,
            elevation_m,
            openable: false,
            features: Vec::new(),
        };
        // Both boxes over the wall along y (x 1.0 to 1.1) at y 0.6 to 1.4.
        let painting = sighting("painting", 1.05, [0.03, 0.8, 0.6], 1.0);
        let cabinet = sighting("cabinet", 1.05, [0.3, 0.8, 0.9], 0.0);
        // A ray across the wall at 0.5 m, below the painting, through where it hangs.
        let blocked = |carriers: &[CarrierSighting]| {
            let set = SolidSet::new(occluders(&m, carriers));
            !set.line_of_sight([0.5, 1.0, 0.5], [1.6, 1.0, 0.5], 0.0, None)
        };
        assert!(blocked(&[]));
        assert!(blocked(std::slice::from_ref(&painting)), "the wall behind a painting stands");
        // The cabinet's own optical shape stands where its cells were: still blocked, by it.
        let set = SolidSet::new(occluders(&m, std::slice::from_ref(&cabinet)));
        let hit = set.cast([0.5, 1.0, 0.5], [1.0, 0.0, 0.0], 1.1, None).map(|(_, o)| o);
        assert_eq!(hit, Some(Owner::Carrier(0)));
        let set = SolidSet::new(occluders(&m, std::slice::from_ref(&painting)));
        let hit = set.cast([0.5, 1.0, 0.5], [1.0, 0.0, 0.0], 1.1, None).map(|(_, o)| o);
        assert!(matches!(hit, Some(Owner::Wall(_))), "{hit:?}");
    }

    /// A trail of diagonal neighbours (a drive at 45 degrees) across a map the robot has not
    /// seen: the cells it passed, from its start at (0.325, 0.325) to (1.825, 1.825).
    fn diagonal() -> (OccupancyMap, Vec<Point2>) {
        let g = GridGeometry::covering(Point2::new(0.0, 0.0), Point2::new(2.5, 2.5), 0.05);
        let trail = (6..=36).map(|i| g.center((i, i))).collect();
        (OccupancyMap::new(g), trail)
    }

    #[test]
    fn a_base_that_drove_in_diagonally_finds_its_way_back_out() {
        let (m, trail) = diagonal();
        let g = m.geometry;
        let nav = navigable(&m, &[], &crate::BaseConfig::default(), &trail);
        let (start, end) = (trail[0], trail[trail.len() - 1]);
        let at = |field: &[f64], p: Point2| field[g.index(g.cell_of(p)).unwrap()];
        let back = at(&field_from(&g, &nav, end), start);
        // Along the trail's side-neighbour chain: two cell widths a diagonal step.
        assert!(back.is_finite(), "the way back is cut");
        assert!(back <= 30.0 * 2.0 * g.resolution_m + 1e-9, "{back}");
        // The trail's cells alone (its points, without the cells beside its diagonal steps)
        // leave the base in the pocket its escape radius makes.
        let mut points_only = vec![false; g.len()];
        for p in &trail {
            points_only[g.index(g.cell_of(*p)).unwrap()] = true;
        }
        assert!(at(&field_from(&g, &points_only, end), start).is_infinite());
    }

    #[test]
    fn trail_points_far_apart_are_not_joined_and_occupied_cells_stay_blocked() {
        let (mut m, _) = diagonal();
        let g = m.geometry;
        let (a, b) = (g.center((6, 6)), g.center((6, 6 + 20)));
        assert!(a.distance(b) > TRAIL_JOIN_M);
        let nav = navigable(&m, &[], &crate::BaseConfig::default(), &[a, b]);
        assert!(field_from(&g, &nav, a)[g.index(g.cell_of(b)).unwrap()].is_infinite());
        // One diagonal step beside a cell a range hit marked: the other side cell joins them.
        let (c, d) = ((10, 10), (11, 11));
        let hit = g.index((11, 10)).unwrap();
        m.observe_obstacles(&[hit]);
        let cells = trail_cells(&g, &[g.center(c), g.center(d)]);
        assert!(cells.contains(&hit) && cells.contains(&g.index((10, 11)).unwrap()));
        let nav = navigable(&m, &[], &crate::BaseConfig::default(), &[g.center(c), g.center(d)]);
        assert!(!nav[hit]);
        assert!(nav[g.index((10, 11)).unwrap()]);
        // A point that is no point (a robot's odometry gone bad) joins nothing.
        let bad = [g.center(c), Point2::new(f64::NAN, 1.0), g.center(d)];
        assert!(trail_cells(&g, &bad).is_empty());
        let nav = navigable(&m, &[], &crate::BaseConfig::default(), &bad[1..2]);
        assert!(nav.iter().all(|n| !n), "a bad point opened a cell");
    }

    #[test]
    fn distances_at_cells_are_the_fields_numbers() {
        let (m, _) = map();
        let g = m.geometry;
        let nav = navigable(&m, &[], &BaseConfig::default(), &[]);
        let mut x: u64 = 9;
        let mut next = || {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (x >> 33) as usize
        };
        for case in 0..60 {
            let from = g.center(g.cell(next() % g.len()));
            let field = field_from(&g, &nav, from);
            // A few cells, repeated ones, one off the grid, or none.
            let mut cells: Vec<usize> = (0..case % 5).map(|_| next() % g.len()).collect();
            if case % 7 == 0 {
                cells.push(usize::MAX);
                cells.push(cells[0]);
            }
            let want: Vec<u64> = cells
                .iter()
                .map(|&k| field.get(k).copied().unwrap_or(f64::INFINITY).to_bits())
                .collect();
            let got: Vec<u64> =
                distances_from(&g, &nav, from, &cells).iter().map(|d| d.to_bits()).collect();
            assert_eq!(got, want, "case {case} from {from:?}");
        }
    }
}

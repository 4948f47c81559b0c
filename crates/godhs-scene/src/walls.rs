//! Derives wall segments from room floor polygons, for scene files that give no walls.
//!
//! Every polygon edge is split at the vertices of the other rooms that lie on it; the pieces are
//! keyed by their end points (to the millimetre), so that an edge shared by two rooms becomes one
//! wall between them and the rest become outside walls. Doors are cut into these walls later.

use std::collections::BTreeMap;

use crate::geom::{distance_to_segment, Point2};

/// A wall segment derived from the room polygons, with the indices of the rooms it borders.
#[derive(Debug, Clone, PartialEq)]
pub struct DerivedWall {
    /// One end.
    pub start: Point2,
    /// The other end.
    pub end: Point2,
    /// Indices (into the room list) of the rooms it borders, sorted.
    pub rooms: Vec<usize>,
}

const ON_EDGE_M: f64 = 1e-3;

/// A segment keyed by its end points to the millimetre, the same whichever way round it runs.
pub(crate) type SegmentKey = ((i64, i64), (i64, i64));

fn key(p: Point2) -> (i64, i64) {
    ((p.x * 1000.0).round() as i64, (p.y * 1000.0).round() as i64)
}

/// The key of the segment `a`-`b`.
pub(crate) fn segment_key(a: Point2, b: Point2) -> SegmentKey {
    let (ka, kb) = (key(a), key(b));
    if ka <= kb {
        (ka, kb)
    } else {
        (kb, ka)
    }
}

/// Walls for rooms given as polygons; deterministic, in order of first appearance.
pub fn derive_walls(rooms: &[Vec<Point2>]) -> Vec<DerivedWall> {
    let mut order: Vec<SegmentKey> = Vec::new();
    let mut walls: BTreeMap<SegmentKey, DerivedWall> = BTreeMap::new();
    for (ri, poly) in rooms.iter().enumerate() {
        let n = poly.len();
        for i in 0..n {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            let len = a.distance(b);
            if len < ON_EDGE_M {
                continue;
            }
            let mut ts: Vec<f64> = vec![0.0, 1.0];
            for (rj, other) in rooms.iter().enumerate() {
                if rj == ri {
                    continue;
                }
                for &q in other {
                    if distance_to_segment(q, a, b) <= ON_EDGE_M {
                        let t =
                            ((q.x - a.x) * (b.x - a.x) + (q.y - a.y) * (b.y - a.y)) / (len * len);
                        if t > ON_EDGE_M / len && t < 1.0 - ON_EDGE_M / len {
                            ts.push(t);
                        }
                    }
                }
            }
            ts.sort_by(f64::total_cmp);
            ts.dedup_by(|x, y| (*x - *y).abs() * len < ON_EDGE_M);
            for w in ts.windows(2) {
                let p = Point2::new(a.x + w[0] * (b.x - a.x), a.y + w[0] * (b.y - a.y));
                let q = Point2::new(a.x + w[1] * (b.x - a.x), a.y + w[1] * (b.y - a.y));
                let k = segment_key(p, q);
                let entry = walls.entry(k).or_insert_with(|| {
                    order.push(k);
                    DerivedWall { start: p, end: q, rooms: Vec::new() }
                });
                if !entry.rooms.contains(&ri) {
                    entry.rooms.push(ri);
                    entry.rooms.sort_unstable();
                }
            }
        }
    }
    order.into_iter().filter_map(|k| walls.remove(&k)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<Point2> {
        vec![Point2::new(x0, y0), Point2::new(x1, y0), Point2::new(x1, y1), Point2::new(x0, y1)]
    }

    #[test]
    fn two_rooms_share_one_wall() {
        let walls = derive_walls(&[rect(0., 0., 2., 2.), rect(2., 0., 4., 2.)]);
        assert_eq!(walls.len(), 7);
        let shared: Vec<_> = walls.iter().filter(|w| w.rooms.len() == 2).collect();
        assert_eq!(shared.len(), 1);
        assert!((shared[0].start.x - 2.0).abs() < 1e-9 && (shared[0].end.x - 2.0).abs() < 1e-9);
    }

    #[test]
    fn partial_overlap_is_split() {
        // A long room below two short ones: its top edge splits into two shared walls.
        let walls =
            derive_walls(&[rect(0., 0., 4., 2.), rect(0., 2., 2., 4.), rect(2., 2., 4., 4.)]);
        let shared = walls.iter().filter(|w| w.rooms.len() == 2).count();
        assert_eq!(shared, 3); // two along y = 2, one along x = 2
        let total_len: f64 = walls.iter().map(|w| w.start.distance(w.end)).sum();
        assert!((total_len - 22.0).abs() < 1e-9); // outline 16, inner 4 + 2
    }
}

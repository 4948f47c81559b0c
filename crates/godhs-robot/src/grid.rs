//! Regular 2D grids over the floor (default 5 cm cells) and the searches the simulator runs on
//! them: Dijkstra distance fields, shortest paths, flood fills, inflation by the robot's radius.
//!
//! The searches work on flat arrays indexed by cell, which keeps a whole-house distance field to
//! a few milliseconds; cell `(i, j)` covers `[x0 + i r, x0 + (i+1) r) x [y0 + j r, y0 + (j+1) r)`.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, VecDeque};

use godhs_scene::Point2;

/// A cell index `(i, j)`: column and row.
pub type Cell = (i32, i32);

/// Where a grid lies on the floor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridGeometry {
    /// World x of the grid's lower-left corner, metres.
    pub x0: f64,
    /// World y of the grid's lower-left corner, metres.
    pub y0: f64,
    /// Cell side, metres.
    pub resolution_m: f64,
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
}

impl GridGeometry {
    /// A grid covering `[min, max]` with cells of `resolution_m`.
    pub fn covering(min: Point2, max: Point2, resolution_m: f64) -> Self {
        let width = (((max.x - min.x) / resolution_m).ceil() as usize).max(1);
        let height = (((max.y - min.y) / resolution_m).ceil() as usize).max(1);
        Self { x0: min.x, y0: min.y, resolution_m, width, height }
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.width * self.height
    }

    /// Whether the grid has no cells.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The cell containing a world point (possibly outside the grid).
    pub fn cell_of(&self, p: Point2) -> Cell {
        (
            ((p.x - self.x0) / self.resolution_m).floor() as i32,
            ((p.y - self.y0) / self.resolution_m).floor() as i32,
        )
    }

    /// The centre of a cell.
    pub fn center(&self, c: Cell) -> Point2 {
        Point2::new(
            self.x0 + (c.0 as f64 + 0.5) * self.resolution_m,
            self.y0 + (c.1 as f64 + 0.5) * self.resolution_m,
        )
    }

    /// Whether a cell lies in the grid.
    pub fn contains(&self, c: Cell) -> bool {
        c.0 >= 0 && c.1 >= 0 && (c.0 as usize) < self.width && (c.1 as usize) < self.height
    }

    /// The flat index of a cell in the grid.
    pub fn index(&self, c: Cell) -> Option<usize> {
        self.contains(c).then(|| c.1 as usize * self.width + c.0 as usize)
    }

    /// The cell of a flat index.
    pub fn cell(&self, idx: usize) -> Cell {
        ((idx % self.width) as i32, (idx / self.width) as i32)
    }

    /// Area of one cell in square metres.
    pub fn cell_area_m2(&self) -> f64 {
        self.resolution_m * self.resolution_m
    }
}

const N4: [(i32, i32); 4] = [(1, 0), (-1, 0), (0, 1), (0, -1)];
const N8: [(i32, i32, f64); 8] = [
    (1, 0, 1.0),
    (-1, 0, 1.0),
    (0, 1, 1.0),
    (0, -1, 1.0),
    (1, 1, std::f64::consts::SQRT_2),
    (1, -1, std::f64::consts::SQRT_2),
    (-1, 1, std::f64::consts::SQRT_2),
    (-1, -1, std::f64::consts::SQRT_2),
];

/// The 4-neighbours of a cell inside the grid, as flat indices.
pub fn neighbours4(g: &GridGeometry, idx: usize) -> impl Iterator<Item = usize> + '_ {
    let c = g.cell(idx);
    N4.iter().filter_map(move |(dx, dy)| g.index((c.0 + dx, c.1 + dy)))
}

/// Distances in metres from `sources` over cells where `passable` holds (8-connected, diagonal
/// moves may not cut corners). Unreached cells are `f64::INFINITY`.
pub fn distance_field(g: &GridGeometry, passable: &[bool], sources: &[usize]) -> Vec<f64> {
    distance_field_until(g, passable, sources, |_| false).0
}

/// Like [`distance_field`], but stops at the first cell (in order of distance, ties by index)
/// for which `goal` holds, and returns it. Distances beyond it are left unsettled.
pub fn distance_field_until(
    g: &GridGeometry,
    passable: &[bool],
    sources: &[usize],
    goal: impl Fn(usize) -> bool,
) -> (Vec<f64>, Option<usize>) {
    dijkstra(g, passable, sources, goal, Queue::new(g))
}

/// Dijkstra on the grid with `heap` as its queue of `(distance in micrometres, cell)`: whichever
/// queue, the cells come out in the same order (nearest first, ties by index), so the field is
/// the same to the bit.
fn dijkstra(
    g: &GridGeometry,
    passable: &[bool],
    sources: &[usize],
    goal: impl Fn(usize) -> bool,
    mut heap: Queue,
) -> (Vec<f64>, Option<usize>) {
    let mut dist = vec![f64::INFINITY; g.len()];
    for &s in sources {
        if s < dist.len() && passable[s] {
            dist[s] = 0.0;
            heap.push(0, s);
        }
    }
    let r = g.resolution_m;
    let (width, height) = (g.width, g.height);
    let rows = RowOf::new(width, g.len());
    while let Some((dq, idx)) = heap.pop() {
        let d = dq as f64 / 1e6;
        if d > dist[idx] + 1e-9 {
            continue;
        }
        if goal(idx) {
            return (dist, Some(idx));
        }
        let (i, j) = rows.cell(idx);
        // The neighbours inside the grid that can be entered: a diagonal step needs both cells
        // it passes between.
        let west = i > 0 && passable[idx - 1];
        let east = i + 1 < width && passable[idx + 1];
        let south = j > 0 && passable[idx - width];
        let north = j + 1 < height && passable[idx + width];
        for (dx, dy, w) in N8 {
            let ok = match (dx, dy) {
                (1, 0) => east,
                (-1, 0) => west,
                (0, 1) => north,
                (0, -1) => south,
                (1, 1) => east && north,
                (1, -1) => east && south,
                (-1, 1) => west && north,
                _ => west && south,
            };
            if !ok {
                continue;
            }
            let n = (idx as isize + dx as isize + dy as isize * width as isize) as usize;
            if !passable[n] {
                continue;
            }
            let nd = d + w * r;
            if nd + 1e-12 < dist[n] {
                dist[n] = nd;
                heap.push((nd * 1e6) as u64, n);
            }
        }
    }
    (dist, None)
}

/// Column and row of a flat index by a multiplication instead of a division (Lemire, Kaser
/// and Kurz, "Faster remainder by direct computation", 2019: for 32-bit numerators and
/// divisors, `n / w` is the high 64 bits of `ceil(2^64 / w) * n`), exact; grids of 2^32 cells
/// or more, or one column wide, divide.
struct RowOf {
    width: usize,
    /// `ceil(2^64 / width)`, or 0: divide.
    inverse: u64,
}

impl RowOf {
    fn new(width: usize, len: usize) -> Self {
        let fits = width >= 2 && (width as u64) < 1 << 32 && (len as u64) < 1 << 32;
        Self { width, inverse: if fits { u64::MAX / width as u64 + 1 } else { 0 } }
    }

    fn cell(&self, idx: usize) -> (usize, usize) {
        if self.inverse == 0 {
            return (idx % self.width, idx / self.width);
        }
        let j = ((self.inverse as u128 * idx as u128) >> 64) as usize;
        (idx - j * self.width, j)
    }
}

/// Dijkstra's queue: buckets of keys where they are exact, else a binary heap.
///
/// Every key pushed is at least one cell side above the last one popped (a neighbour's
/// distance is the popped one plus a step), so keys come in bands: [`BucketQueue`] keeps them
/// in buckets of a quarter to half a cell side and sorts a bucket when it is reached. Entries
/// of the same distance come out by cell index, so the order is the binary heap's (nearest
/// first, ties by index) and the field is the same to the bit. It takes grids whose cell side is at least
/// 4 micrometres (a bucket is then at least 2 wide); anything else gets the binary heap.
enum Queue {
    Bucket(BucketQueue),
    Binary(BinaryHeap<Reverse<(u64, usize)>>),
}

impl Queue {
    fn new(g: &GridGeometry) -> Self {
        let side_um = g.resolution_m * 1e6;
        if (4.0..1e15).contains(&side_um) {
            // Buckets of a power of two between a quarter and half a side: a diagonal step
            // (1.42 sides) spans at most six of them beyond the current one.
            let shift = ((side_um / 2.0) as u64).ilog2();
            if (g.len() as u128) <= BucketQueue::index_limit(shift) {
                return Queue::Bucket(BucketQueue::new(shift, 7));
            }
        }
        Queue::Binary(BinaryHeap::new())
    }

    fn push(&mut self, dq: u64, idx: usize) {
        match self {
            Queue::Bucket(h) => h.push(dq, idx),
            Queue::Binary(b) => b.push(Reverse((dq, idx))),
        }
    }

    fn pop(&mut self) -> Option<(u64, usize)> {
        match self {
            Queue::Bucket(h) => h.pop(),
            Queue::Binary(b) => b.pop().map(|Reverse(x)| x),
        }
    }
}

/// A monotone priority queue of `(key, index)`, popped smallest first (ties by index): bucket
/// `n` holds the keys in `[n w, (n + 1) w)`, `w = 2^shift`. The buckets after the current one
/// lie in a ring of slots (`span` rounded up to a power of two); a key beyond the ring waits in
/// an overflow heap until its bucket comes up. Within a bucket an entry is one `u64`, the key's
/// low `shift` bits above the index (the bucket gives the rest), so that a bucket sorts as plain
/// integers, in the order of `(key, index)`; indices must be below `2^(64 - shift)`
/// ([`Queue::new`] checks the grid). The current bucket is sorted when it is reached and popped
/// from its end; a key pushed into it (never, in Dijkstra here: a step is longer than a bucket)
/// is inserted in order, and one below it waits in `late`, popped first.
struct BucketQueue {
    shift: u32,
    /// Ring slots minus one (a power of two minus one).
    mask: u64,
    /// Bucket number of `current`.
    at: u64,
    /// The current bucket, packed, sorted largest first.
    current: Vec<u64>,
    /// Buckets `at + 1 ..= at + ring.len()`, packed, slot `n & mask` for bucket `n`.
    ring: Vec<Vec<u64>>,
    in_ring: usize,
    overflow: BinaryHeap<Reverse<(u64, usize)>>,
    /// Keys pushed below the current bucket, sorted largest first.
    late: Vec<(u64, usize)>,
}

impl BucketQueue {
    fn new(shift: u32, span: usize) -> Self {
        let slots = span.max(1).next_power_of_two();
        Self {
            shift: shift.min(63),
            mask: slots as u64 - 1,
            at: 0,
            current: Vec::new(),
            ring: (0..slots).map(|_| Vec::new()).collect(),
            in_ring: 0,
            overflow: BinaryHeap::new(),
            late: Vec::new(),
        }
    }

    /// The largest index an entry can carry, plus one.
    fn index_limit(shift: u32) -> u128 {
        1u128 << (64 - shift.min(63))
    }

    /// `(key, index)` as one `u64` within its bucket.
    fn pack(&self, k: u64, idx: usize) -> u64 {
        if self.shift == 0 {
            return idx as u64;
        }
        let low = k & ((1u64 << self.shift) - 1);
        (low << (64 - self.shift)) | idx as u64
    }

    fn unpack(&self, e: u64) -> (u64, usize) {
        let idx_bits = 64 - self.shift;
        let low = if self.shift == 0 { 0 } else { e >> idx_bits };
        let idx = e & (u64::MAX >> self.shift);
        ((self.at << self.shift) | low, idx as usize)
    }

    fn push(&mut self, k: u64, idx: usize) {
        let n = k >> self.shift;
        if n < self.at {
            // Below the current bucket: cannot come from Dijkstra's monotone pushes, kept in
            // order all the same, so nothing is lost.
            let e = (k, idx);
            let at = self.late.partition_point(|x| *x > e);
            self.late.insert(at, e);
        } else if n == self.at {
            let e = self.pack(k, idx);
            let at = self.current.partition_point(|x| *x > e);
            self.current.insert(at, e);
        } else if n - self.at <= self.ring.len() as u64 {
            let e = self.pack(k, idx);
            self.ring[(n & self.mask) as usize].push(e);
            self.in_ring += 1;
        } else {
            self.overflow.push(Reverse((k, idx)));
        }
    }

    fn pop(&mut self) -> Option<(u64, usize)> {
        if let Some(e) = self.late.pop() {
            return Some(e);
        }
        while self.current.is_empty() {
            if self.in_ring == 0 {
                // Skip the empty buckets up to the overflow's first.
                let Reverse((k, _)) = *self.overflow.peek()?;
                self.at = self.at.max((k >> self.shift).saturating_sub(1));
            }
            self.at += 1;
            let slot = (self.at & self.mask) as usize;
            std::mem::swap(&mut self.current, &mut self.ring[slot]);
            self.in_ring -= self.current.len();
            while let Some(&Reverse((k, idx))) = self.overflow.peek() {
                if k >> self.shift > self.at {
                    break;
                }
                self.overflow.pop();
                let e = self.pack(k, idx);
                self.current.push(e);
            }
            self.current.sort_unstable_by(|a, b| b.cmp(a));
        }
        let e = self.current.pop()?;
        Some(self.unpack(e))
    }
}

/// The shortest path from the source of `dist` to `goal`, by descending the field with the moves
/// the field was built with (no diagonal step past a cell that is not `passable`); cells from
/// source to goal. `None` when the goal was not reached.
pub fn descend(
    g: &GridGeometry,
    passable: &[bool],
    dist: &[f64],
    goal: usize,
) -> Option<Vec<usize>> {
    if !dist.get(goal)?.is_finite() {
        return None;
    }
    let mut path = vec![goal];
    let mut cur = goal;
    let mut guard = 0usize;
    while dist[cur] > 0.0 {
        let c = g.cell(cur);
        let mut best = cur;
        let mut best_d = dist[cur];
        for (dx, dy, _) in N8 {
            let Some(n) = g.index((c.0 + dx, c.1 + dy)) else { continue };
            if dx != 0 && dy != 0 {
                let (a, b) = (g.index((c.0 + dx, c.1)), g.index((c.0, c.1 + dy)));
                if !a.is_some_and(|a| passable[a]) || !b.is_some_and(|b| passable[b]) {
                    continue;
                }
            }
            if dist[n] < best_d {
                best_d = dist[n];
                best = n;
            }
        }
        if best == cur {
            return None;
        }
        cur = best;
        path.push(cur);
        guard += 1;
        if guard > g.len() {
            return None;
        }
    }
    path.reverse();
    Some(path)
}

/// Labels the 4-connected components of the cells where `mask` holds: `labels[idx]` is the
/// component number (from 0, in scan order) or `u32::MAX`. Returns the labels and each
/// component's size.
pub fn components(g: &GridGeometry, mask: &[bool]) -> (Vec<u32>, Vec<usize>) {
    let mut labels = vec![u32::MAX; g.len()];
    let mut sizes = Vec::new();
    let mut queue = VecDeque::new();
    for start in 0..g.len() {
        if !mask[start] || labels[start] != u32::MAX {
            continue;
        }
        let id = sizes.len() as u32;
        let mut size = 0;
        labels[start] = id;
        queue.push_back(start);
        while let Some(idx) = queue.pop_front() {
            size += 1;
            for n in neighbours4(g, idx) {
                if mask[n] && labels[n] == u32::MAX {
                    labels[n] = id;
                    queue.push_back(n);
                }
            }
        }
        sizes.push(size);
    }
    (labels, sizes)
}

/// Squared Euclidean distance, in cells, from every cell to the nearest set cell of `mask`
/// (exact, by Felzenszwalb and Huttenlocher's separable transform; linear in the grid size).
/// Cells far from any set cell get `f64::INFINITY`.
pub fn squared_distance_transform(g: &GridGeometry, mask: &[bool]) -> Vec<f64> {
    let (w, h) = (g.width, g.height);
    let inf = 1e20;
    let mut f: Vec<f64> = mask.iter().map(|m| if *m { 0.0 } else { inf }).collect();
    let n = w.max(h);
    let (mut v, mut z, mut d, mut col) =
        (vec![0usize; n], vec![0.0f64; n + 1], vec![0.0f64; n], vec![0.0f64; n]);
    // Columns first, then rows.
    for i in 0..w {
        for j in 0..h {
            col[j] = f[j * w + i];
        }
        dt1(&col[..h], &mut d[..h], &mut v, &mut z);
        for j in 0..h {
            f[j * w + i] = d[j];
        }
    }
    for j in 0..h {
        col[..w].copy_from_slice(&f[j * w..(j + 1) * w]);
        dt1(&col[..w], &mut d[..w], &mut v, &mut z);
        f[j * w..(j + 1) * w].copy_from_slice(&d[..w]);
    }
    f.iter().map(|&x| if x >= inf / 2.0 { f64::INFINITY } else { x }).collect()
}

/// One-dimensional squared distance transform of `f` into `d` (lower envelope of parabolas).
fn dt1(f: &[f64], d: &mut [f64], v: &mut [usize], z: &mut [f64]) {
    let n = f.len();
    if n == 0 {
        return;
    }
    let mut k = 0usize;
    v[0] = 0;
    z[0] = f64::NEG_INFINITY;
    z[1] = f64::INFINITY;
    for q in 1..n {
        loop {
            let p = v[k];
            let s =
                ((f[q] + (q * q) as f64) - (f[p] + (p * p) as f64)) / (2.0 * (q as f64 - p as f64));
            if s <= z[k] && k > 0 {
                k -= 1;
                continue;
            }
            if s <= z[k] {
                // k == 0 and the new parabola dominates from the start.
                v[0] = q;
                z[0] = f64::NEG_INFINITY;
                z[1] = f64::INFINITY;
                break;
            }
            k += 1;
            v[k] = q;
            z[k] = s;
            z[k + 1] = f64::INFINITY;
            break;
        }
    }
    k = 0;
    for (q, dq) in d.iter_mut().enumerate() {
        while z[k + 1] < q as f64 {
            k += 1;
        }
        let p = v[k];
        *dq = (q as f64 - p as f64).powi(2) + f[p];
    }
}

/// Grows `mask` by `radius_m`: every cell whose centre lies within that distance of a set
/// cell's centre.
pub fn dilate(g: &GridGeometry, mask: &[bool], radius_m: f64) -> Vec<bool> {
    let r = radius_m / g.resolution_m;
    let limit = r * r + 1e-9;
    squared_distance_transform(g, mask).iter().map(|d| *d <= limit).collect()
}

/// Shrinks `mask` by `radius_m`: keeps the set cells with no unset cell, and no place outside
/// the grid, within that distance (the dual of [`dilate`]; what lies beyond the grid counts as
/// unset, so that a closing does not stick to the grid's edges).
pub fn erode(g: &GridGeometry, mask: &[bool], radius_m: f64) -> Vec<bool> {
    let r = radius_m / g.resolution_m;
    let limit = r * r + 1e-9;
    let unset: Vec<bool> = mask.iter().map(|m| !m).collect();
    let d = squared_distance_transform(g, &unset);
    (0..g.len())
        .map(|idx| {
            let (i, j) = g.cell(idx);
            let to_edge = (i + 1).min(j + 1).min(g.width as i32 - i).min(g.height as i32 - j);
            mask[idx] && d[idx] > limit && (to_edge as f64).powi(2) > limit
        })
        .collect()
}

/// Fills the holes of `mask`: cells not in it that cannot reach the grid's border through
/// other such cells (4-connected) are added.
pub fn fill_holes(g: &GridGeometry, mask: &[bool]) -> Vec<bool> {
    let mut outside = vec![false; g.len()];
    let mut queue = VecDeque::new();
    for idx in 0..g.len() {
        let (i, j) = g.cell(idx);
        let border = i == 0 || j == 0 || i as usize == g.width - 1 || j as usize == g.height - 1;
        if border && !mask[idx] {
            outside[idx] = true;
            queue.push_back(idx);
        }
    }
    while let Some(idx) = queue.pop_front() {
        for n in neighbours4(g, idx) {
            if !mask[n] && !outside[n] {
                outside[n] = true;
                queue.push_back(n);
            }
        }
    }
    outside.iter().map(|o| !o).collect()
}

/// The cells [`fill_holes`] sets for a mask whose set cells are `set` (flat indices), in
/// ascending order: the same cells, found on the smallest window holding them with a margin of
/// one cell (every cell outside that box reaches the border through unset cells), so the cost
/// follows the set cells' extent, not the grid's.
pub fn fill_holes_of_cells(g: &GridGeometry, set: &[usize]) -> Vec<usize> {
    let cells: Vec<Cell> = set.iter().filter(|&&k| k < g.len()).map(|&k| g.cell(k)).collect();
    let (Some(i0), Some(i1), Some(j0), Some(j1)) = (
        cells.iter().map(|c| c.0).min(),
        cells.iter().map(|c| c.0).max(),
        cells.iter().map(|c| c.1).min(),
        cells.iter().map(|c| c.1).max(),
    ) else {
        return Vec::new();
    };
    let (i0, j0) = ((i0 - 1).max(0), (j0 - 1).max(0));
    let (i1, j1) = ((i1 + 1).min(g.width as i32 - 1), (j1 + 1).min(g.height as i32 - 1));
    let w = GridGeometry {
        x0: g.x0 + i0 as f64 * g.resolution_m,
        y0: g.y0 + j0 as f64 * g.resolution_m,
        resolution_m: g.resolution_m,
        width: (i1 - i0 + 1) as usize,
        height: (j1 - j0 + 1) as usize,
    };
    let mut mask = vec![false; w.len()];
    for c in &cells {
        if let Some(k) = w.index((c.0 - i0, c.1 - j0)) {
            mask[k] = true;
        }
    }
    let filled = fill_holes(&w, &mask);
    let mut out: Vec<usize> = (0..w.len())
        .filter(|&k| filled[k])
        .filter_map(|k| {
            let (i, j) = w.cell(k);
            g.index((i + i0, j + j0))
        })
        .collect();
    out.sort_unstable();
    out
}

/// Cells visited by the straight segment from `a` to `b` (inclusive), by Bresenham's algorithm.
pub fn line_cells(a: Cell, b: Cell) -> Vec<Cell> {
    let (mut x, mut y) = a;
    let dx = (b.0 - a.0).abs();
    let dy = -(b.1 - a.1).abs();
    let sx = if a.0 < b.0 { 1 } else { -1 };
    let sy = if a.1 < b.1 { 1 } else { -1 };
    let mut err = dx + dy;
    let mut out = Vec::with_capacity((dx - dy) as usize + 1);
    loop {
        out.push((x, y));
        if (x, y) == b {
            break;
        }
        let e2 = 2 * err;
        if e2 >= dy {
            err += dy;
            x += sx;
        }
        if e2 <= dx {
            err += dx;
            y += sy;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn g(w: usize, h: usize) -> GridGeometry {
        GridGeometry { x0: 0.0, y0: 0.0, resolution_m: 1.0, width: w, height: h }
    }

    #[test]
    fn holes_filled_on_a_window_are_the_holes_of_the_whole_grid() {
        // Rings, blobs and scattered cells, at the border and inside, from a fixed LCG.
        let mut x: u64 = 7;
        let mut next = || {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (x >> 33) as usize
        };
        for case in 0..200 {
            let geo = g(3 + next() % 20, 3 + next() % 20);
            let mut m = vec![false; geo.len()];
            let (ci, cj) = ((next() % geo.width) as i32, (next() % geo.height) as i32);
            let r = (1 + next() % 5) as i32;
            for (k, cell) in m.iter_mut().enumerate() {
                let (i, j) = geo.cell(k);
                let d = (i - ci).abs().max((j - cj).abs());
                *cell = (case % 3 == 0 && d == r)
                    || (case % 3 == 1 && d <= r && next() % 3 > 0)
                    || next() % 11 == 0;
            }
            let set: Vec<usize> = (0..geo.len()).filter(|&k| m[k]).collect();
            let filled = fill_holes(&geo, &m);
            let whole: Vec<usize> = (0..geo.len()).filter(|&k| filled[k]).collect();
            assert_eq!(fill_holes_of_cells(&geo, &set), whole, "case {case}");
        }
        assert!(fill_holes_of_cells(&g(4, 4), &[]).is_empty());
    }

    #[test]
    fn the_bucket_queue_gives_the_binary_heaps_fields_to_the_bit() {
        // Mazes of random density, one to three sources, stops at a goal or none, on grids of
        // 1 m, 5 cm and 7 mm cells, from a fixed LCG.
        let mut x: u64 = 11;
        let mut next = || {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (x >> 33) as usize
        };
        for case in 0..300 {
            let mut geo = g(2 + next() % 40, 2 + next() % 40);
            geo.resolution_m = [1.0, 0.05, 0.007][case % 3];
            let density = next() % 60;
            let pass: Vec<bool> = (0..geo.len()).map(|_| next() % 100 >= density).collect();
            let sources: Vec<usize> = (0..1 + next() % 3).map(|_| next() % geo.len()).collect();
            let goal = (case % 4 == 0).then(|| next() % geo.len());
            let stop = |k: usize| Some(k) == goal;
            let radix = dijkstra(&geo, &pass, &sources, stop, Queue::new(&geo));
            assert!(matches!(Queue::new(&geo), Queue::Bucket(_)));
            let binary = dijkstra(&geo, &pass, &sources, stop, Queue::Binary(BinaryHeap::new()));
            let bits = |d: &[f64]| d.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&radix.0), bits(&binary.0), "case {case}");
            assert_eq!(radix.1, binary.1, "case {case}");
        }
    }

    #[test]
    fn rows_by_multiplication_are_rows_by_division() {
        let mut x: u64 = 1;
        for width in [1usize, 2, 3, 7, 64, 299, 300, 1023, 65_537, (1 << 31) + 3] {
            let rows = RowOf::new(width, 1 << 31);
            for n in (0..5000).chain((0..5000).map(|_| {
                x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                (x >> 33) as usize
            })) {
                assert_eq!(rows.cell(n), (n % width, n / width), "{n} / {width}");
            }
        }
        assert_eq!(
            RowOf::new(10, 1 << 33).cell((1 << 33) - 1),
            (((1usize << 33) - 1) % 10, ((1usize << 33) - 1) / 10)
        );
    }

    #[test]
    fn a_bucket_queue_pops_in_order() {
        // Buckets 4 wide, a ring of 2: keys in the current bucket, the ring, the overflow and
        // far beyond, pushed before and between pops.
        let mut h = BucketQueue::new(2, 2);
        for (k, i) in [(5u64, 3), (9, 0), (5, 1), (1 << 40, 2), (6, 9), (0, 4), (0, 2), (30, 1)] {
            h.push(k, i);
        }
        assert_eq!(h.pop(), Some((0, 2)));
        h.push(3, 7);
        h.push(7, 1);
        assert_eq!(h.pop(), Some((0, 4)));
        assert_eq!(h.pop(), Some((3, 7)));
        h.push(29, 0);
        let out: Vec<(u64, usize)> = std::iter::from_fn(|| h.pop()).collect();
        assert_eq!(out, [(5, 1), (5, 3), (6, 9), (7, 1), (9, 0), (29, 0), (30, 1), (1 << 40, 2)]);
        assert_eq!(h.pop(), None);
    }

    #[test]
    fn a_bucket_queue_keeps_keys_pushed_below_its_bucket_in_order() {
        let mut h = BucketQueue::new(2, 2);
        h.push(13, 1);
        h.push(14, 0);
        assert_eq!(h.pop(), Some((13, 1)));
        h.push(2, 5);
        h.push(1, 9);
        h.push(12, 3);
        let out: Vec<(u64, usize)> = std::iter::from_fn(|| h.pop()).collect();
        assert_eq!(out, [(1, 9), (2, 5), (12, 3), (14, 0)]);
    }

    #[test]
    fn a_bucket_queue_matches_a_binary_heap_on_random_monotone_pushes() {
        let mut x: u64 = 7;
        let mut next = || {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            x >> 33
        };
        for case in 0..200 {
            let (shift, span) = ((next() % 4) as u32, (next() % 5) as usize);
            let (w, mut h) = (1u64 << shift, BucketQueue::new(shift, span));
            let mut b = BinaryHeap::new();
            let mut last = 0u64;
            for _ in 0..300 {
                if next() % 3 == 0 {
                    let (p, q) = (h.pop(), b.pop().map(|Reverse(e)| e));
                    assert_eq!(p, q, "case {case}");
                    if let Some((k, _)) = p {
                        last = k;
                    }
                } else {
                    let k = last + next() % (w * (span as u64 + 3));
                    let i = (next() % 50) as usize;
                    h.push(k, i);
                    b.push(Reverse((k, i)));
                }
            }
            while let Some(Reverse(e)) = b.pop() {
                assert_eq!(h.pop(), Some(e), "case {case}");
            }
            assert_eq!(h.pop(), None);
        }
    }

    #[test]
    fn distance_field_goes_around_walls() {
        let geo = g(5, 5);
        let mut pass = vec![true; 25];
        for j in 0..4 {
            pass[geo.index((2, j)).unwrap()] = false;
        }
        let d = distance_field(&geo, &pass, &[geo.index((0, 0)).unwrap()]);
        let goal = geo.index((4, 0)).unwrap();
        assert!(d[goal] > 6.0 && d[goal].is_finite());
        let path = descend(&geo, &pass, &d, goal).unwrap();
        assert_eq!(path[0], geo.index((0, 0)).unwrap());
        assert!(path.iter().all(|&c| pass[c]));
    }

    #[test]
    fn components_and_holes() {
        let geo = g(6, 6);
        let mut m = vec![false; 36];
        for i in 1..5 {
            for j in 1..5 {
                m[geo.index((i, j)).unwrap()] = !(i == 2 && j == 2);
            }
        }
        let (_, sizes) = components(&geo, &m);
        assert_eq!(sizes, vec![15]);
        let filled = fill_holes(&geo, &m);
        let set: Vec<usize> = (0..geo.len()).filter(|&k| m[k]).collect();
        let whole: Vec<usize> = (0..geo.len()).filter(|&k| filled[k]).collect();
        assert_eq!(fill_holes_of_cells(&geo, &set), whole, "the window gives the same cells");
        assert!(filled[geo.index((2, 2)).unwrap()]);
        assert!(!filled[geo.index((0, 0)).unwrap()]);
    }

    #[test]
    fn distance_transform_is_exact_on_random_masks() {
        let geo = g(23, 17);
        let mut state = 12345u64;
        for _ in 0..20 {
            let mask: Vec<bool> = (0..geo.len())
                .map(|_| {
                    state =
                        state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                    (state >> 33).is_multiple_of(13)
                })
                .collect();
            let d = squared_distance_transform(&geo, &mask);
            for (idx, got) in d.iter().enumerate() {
                let (i, j) = geo.cell(idx);
                let brute = (0..geo.len())
                    .filter(|&k| mask[k])
                    .map(|k| {
                        let (a, b) = geo.cell(k);
                        ((a - i) * (a - i) + (b - j) * (b - j)) as f64
                    })
                    .fold(f64::INFINITY, f64::min);
                assert_eq!(*got, brute, "cell {i},{j}");
            }
        }
    }

    #[test]
    fn erosion_is_the_dual_of_dilation_and_the_grid_edge_counts_as_unset() {
        // A 3 x 3 block in the middle of a 9 x 9 grid: closing gives it back unchanged.
        let geo = g(9, 9);
        let block: Vec<bool> = (0..geo.len())
            .map(|idx| {
                let (i, j) = geo.cell(idx);
                (3..6).contains(&i) && (3..6).contains(&j)
            })
            .collect();
        assert_eq!(erode(&geo, &dilate(&geo, &block, 2.0), 2.0), block);
        // Eroding the full grid by 1 cell keeps only the cells more than one cell from the edge.
        let full = vec![true; geo.len()];
        let kept = erode(&geo, &full, 1.0);
        for (idx, k) in kept.iter().enumerate() {
            let (i, j) = geo.cell(idx);
            assert_eq!(*k, (1..8).contains(&i) && (1..8).contains(&j), "cell {i},{j}");
        }
        // A block touching the edge: its closing does not spread along the edge.
        let edge: Vec<bool> =
            (0..geo.len()).map(|idx| geo.cell(idx).0 == 0 && geo.cell(idx).1 < 3).collect();
        let closed = erode(&geo, &dilate(&geo, &edge, 3.0), 3.0);
        assert!(closed.iter().zip(&edge).all(|(c, e)| !c || *e));
    }

    #[test]
    fn bresenham_endpoints() {
        let cells = line_cells((0, 0), (5, 2));
        assert_eq!(cells.first(), Some(&(0, 0)));
        assert_eq!(cells.last(), Some(&(5, 2)));
        assert_eq!(cells.len(), 6);
    }
}

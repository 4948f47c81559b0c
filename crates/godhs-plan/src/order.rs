//! Pose ordering (paper Sec. III-B, stage 5) and the better orders beside it.
//!
//! Every order here is an *open path with a fixed start*: node 0 of a distance matrix is where the
//! robot (or the camera) is now, nodes `1..=n` the poses to visit, and an order is a permutation
//! of `1..=n`; its length is `d[0][o_1] + sum d[o_i][o_i+1]` (no return).
//!
//! The paper's sorts:
//! - [`lexicographic`]: EE poses of one chassis pose by `z, y, x, psi, theta, phi`;
//! - [`polar`]: chassis poses by the polar angle `rho = atan2(y - y_bar, x - x_bar)` around the
//!   centroid of M_C (eq. 7), clockwise (decreasing `rho`), as the paper says the base moves.
//!
//! Ours:
//! - [`start_aware_polar`]: the same circle, but entered at the pose nearest the start and run
//!   the shorter way round; when the poses leave a gap wider than a quarter turn (a carrier
//!   against a wall), the circle is cut at the gap and run from whichever end is cheaper, so the
//!   path never crosses the wall side;
//! - [`best`]: exact by Held-Karp dynamic programming up to [`EXACT_MAX`] poses
//!   (`O(2^n n^2)`), above that nearest neighbour improved by 2-opt and Or-opt moves to a local
//!   optimum.

/// Largest number of poses ordered exactly.
pub const EXACT_MAX: usize = 12;

/// The length of an open path from node 0 through `order`.
pub fn path_length(d: &[Vec<f64>], order: &[usize]) -> f64 {
    let mut prev = 0;
    let mut total = 0.0;
    for &k in order {
        total += d[prev][k];
        prev = k;
    }
    total
}

/// The shortest open path from node 0 through all other nodes: exact up to [`EXACT_MAX`] nodes,
/// a local optimum of 2-opt and Or-opt above.
pub fn best(d: &[Vec<f64>]) -> Vec<usize> {
    let n = d.len().saturating_sub(1);
    if n <= EXACT_MAX {
        held_karp(d)
    } else {
        local_search(d)
    }
}

/// Exact shortest open path from node 0 (Held-Karp). Ties go to the lower node index.
pub fn held_karp(d: &[Vec<f64>]) -> Vec<usize> {
    let n = d.len().saturating_sub(1);
    if n == 0 {
        return Vec::new();
    }
    let full = 1usize << n;
    // cost[mask][j]: shortest path from 0 visiting the set `mask`, ending at node j + 1.
    let mut cost = vec![f64::INFINITY; full * n];
    let mut parent = vec![usize::MAX; full * n];
    for j in 0..n {
        cost[(1 << j) * n + j] = d[0][j + 1];
    }
    for mask in 1..full {
        for j in 0..n {
            if mask & (1 << j) == 0 {
                continue;
            }
            let c = cost[mask * n + j];
            if !c.is_finite() && mask != (1 << j) {
                continue;
            }
            for k in 0..n {
                if mask & (1 << k) != 0 {
                    continue;
                }
                let m2 = mask | (1 << k);
                let nc = c + d[j + 1][k + 1];
                if nc < cost[m2 * n + k] {
                    cost[m2 * n + k] = nc;
                    parent[m2 * n + k] = j;
                }
            }
        }
    }
    let last = full - 1;
    let mut end = 0;
    for j in 1..n {
        if cost[last * n + j] < cost[last * n + end] {
            end = j;
        }
    }
    let mut order = Vec::with_capacity(n);
    let (mut mask, mut j) = (last, end);
    loop {
        order.push(j + 1);
        let p = parent[mask * n + j];
        mask &= !(1 << j);
        if p == usize::MAX || mask == 0 {
            break;
        }
        j = p;
    }
    // Unreachable nodes (infinite costs) leave the chain early: append them in index order.
    if order.len() < n {
        for k in 1..=n {
            if !order.contains(&k) {
                order.insert(0, k);
            }
        }
    }
    order.reverse();
    order
}

/// Nearest neighbour from node 0, then 2-opt and Or-opt (moving runs of 1 to 3 nodes) until no
/// move shortens the path.
pub fn local_search(d: &[Vec<f64>]) -> Vec<usize> {
    let n = d.len().saturating_sub(1);
    let mut left: Vec<usize> = (1..=n).collect();
    let mut order = Vec::with_capacity(n);
    let mut cur = 0;
    while !left.is_empty() {
        let (pos, _) = left
            .iter()
            .enumerate()
            .min_by(|a, b| d[cur][*a.1].total_cmp(&d[cur][*b.1]))
            .expect("non-empty");
        cur = left.remove(pos);
        order.push(cur);
    }
    let mut best_len = path_length(d, &order);
    for _ in 0..100 {
        let mut improved = false;
        // 2-opt: reverse order[i..=j].
        for i in 0..n {
            for j in i + 1..n {
                let mut cand = order.clone();
                cand[i..=j].reverse();
                let l = path_length(d, &cand);
                if l + 1e-12 < best_len {
                    order = cand;
                    best_len = l;
                    improved = true;
                }
            }
        }
        // Or-opt: move a run of 1..=3 nodes elsewhere.
        for run in 1..=3usize.min(n) {
            for i in 0..=n - run {
                for j in 0..=n - run {
                    if j == i {
                        continue;
                    }
                    let mut cand = order.clone();
                    let seg: Vec<usize> = cand.drain(i..i + run).collect();
                    let at = j.min(cand.len());
                    for (k, v) in seg.into_iter().enumerate() {
                        cand.insert(at + k, v);
                    }
                    let l = path_length(d, &cand);
                    if l + 1e-12 < best_len {
                        order = cand;
                        best_len = l;
                        improved = true;
                    }
                }
            }
        }
        if !improved {
            break;
        }
    }
    order
}

/// The paper's EE sort: indices of `keys` (each `[z, y, x, psi, theta, phi]`) in lexicographic
/// order.
pub fn lexicographic(keys: &[[f64; 6]]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..keys.len()).collect();
    idx.sort_by(|&a, &b| {
        keys[a]
            .iter()
            .zip(&keys[b])
            .map(|(x, y)| x.total_cmp(y))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
            .then(a.cmp(&b))
    });
    idx
}

/// Polar angle of `p` around `c` (eq. 7).
pub fn polar_angle(p: [f64; 2], c: [f64; 2]) -> f64 {
    (p[1] - c[1]).atan2(p[0] - c[0])
}

/// The paper's chassis sort: indices of `positions` by decreasing polar angle around `centroid`
/// (clockwise).
pub fn polar(positions: &[[f64; 2]], centroid: [f64; 2]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..positions.len()).collect();
    let rho: Vec<f64> = positions.iter().map(|p| polar_angle(*p, centroid)).collect();
    idx.sort_by(|&a, &b| rho[b].total_cmp(&rho[a]).then(a.cmp(&b)));
    idx
}

/// Our chassis sort (see the module docs). `d` is the distance matrix with the start as node 0
/// and `positions[i]` as node `i + 1`; returns indices into `positions`.
pub fn start_aware_polar(positions: &[[f64; 2]], centroid: [f64; 2], d: &[Vec<f64>]) -> Vec<usize> {
    let n = positions.len();
    if n <= 1 {
        return (0..n).collect();
    }
    let circle = polar(positions, centroid);
    let rho: Vec<f64> = circle.iter().map(|&i| polar_angle(positions[i], centroid)).collect();
    // Gap between consecutive poses going clockwise (decreasing rho), wrapping round.
    let mut widest = (0.0, 0);
    for k in 0..n {
        let a = rho[k];
        let b = rho[(k + 1) % n];
        let gap = if k + 1 < n { a - b } else { a - b + std::f64::consts::TAU };
        if gap > widest.0 {
            widest = (gap, k);
        }
    }
    let run = |start: usize, cw: bool| -> Vec<usize> {
        (0..n)
            .map(|s| {
                let k = if cw { (start + s) % n } else { (start + n - s) % n };
                circle[k]
            })
            .collect()
    };
    let mut options = Vec::new();
    if widest.0 > std::f64::consts::FRAC_PI_2 {
        // Cut at the gap: from the pose after it clockwise, or from the one before it
        // anticlockwise.
        options.push(run((widest.1 + 1) % n, true));
        options.push(run(widest.1, false));
    } else {
        let nearest = (0..n)
            .min_by(|&a, &b| d[0][circle[a] + 1].total_cmp(&d[0][circle[b] + 1]))
            .unwrap_or(0);
        options.push(run(nearest, true));
        options.push(run(nearest, false));
    }
    let len = |o: &Vec<usize>| {
        let nodes: Vec<usize> = o.iter().map(|i| i + 1).collect();
        path_length(d, &nodes)
    };
    options.into_iter().min_by(|a, b| len(a).total_cmp(&len(b))).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn euclid(points: &[[f64; 2]]) -> Vec<Vec<f64>> {
        points
            .iter()
            .map(|a| points.iter().map(|b| (a[0] - b[0]).hypot(a[1] - b[1])).collect())
            .collect()
    }

    fn permutations(v: Vec<usize>) -> Vec<Vec<usize>> {
        if v.len() <= 1 {
            return vec![v];
        }
        let mut out = Vec::new();
        for i in 0..v.len() {
            let mut rest = v.clone();
            let x = rest.remove(i);
            for mut p in permutations(rest) {
                p.insert(0, x);
                out.push(p);
            }
        }
        out
    }

    fn pseudo_points(n: usize, seed: u64) -> Vec<[f64; 2]> {
        let mut s = seed;
        let mut next = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 33) as f64 / (1u64 << 31) as f64
        };
        (0..n).map(|_| [next() * 4.0, next() * 4.0]).collect()
    }

    #[test]
    fn held_karp_equals_exhaustive_search() {
        for seed in 0..20 {
            let pts = pseudo_points(7, seed);
            let d = euclid(&pts);
            let hk = path_length(&d, &held_karp(&d));
            let brute = permutations((1..7).collect())
                .iter()
                .map(|o| path_length(&d, o))
                .fold(f64::INFINITY, f64::min);
            assert!((hk - brute).abs() < 1e-9, "seed {seed}: {hk} vs {brute}");
        }
    }

    #[test]
    fn local_search_is_a_permutation_and_near_exact() {
        for seed in 0..5 {
            let pts = pseudo_points(12, seed);
            let d = euclid(&pts);
            let mut o = local_search(&d);
            let ls = path_length(&d, &o);
            let hk = path_length(&d, &held_karp(&d));
            o.sort();
            assert_eq!(o, (1..12).collect::<Vec<_>>());
            assert!(ls <= hk * 1.10 + 1e-9, "{ls} vs {hk}");
        }
    }

    #[test]
    fn lexicographic_sorts_by_z_then_y_then_x() {
        let keys = [
            [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [0.5, 2.0, 0.0, 0.0, 0.0, 0.0],
            [0.5, 1.0, 3.0, 0.0, 0.0, 0.0],
        ];
        assert_eq!(lexicographic(&keys), vec![2, 1, 0]);
    }

    #[test]
    fn polar_goes_clockwise() {
        let pos = [[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]];
        assert_eq!(polar(&pos, [0.0, 0.0]), vec![2, 1, 0, 3]);
    }

    #[test]
    fn start_aware_polar_cuts_at_the_wall_gap() {
        // Poses on a half circle below a wall at y = 0 (no poses above it).
        let pos: Vec<[f64; 2]> = (0..5)
            .map(|k| {
                let a = -std::f64::consts::PI * (k as f64 + 0.5) / 5.0;
                [a.cos(), a.sin()]
            })
            .collect();
        let mut pts = vec![[-1.2, -0.2]];
        pts.extend(&pos);
        let d = euclid(&pts);
        let o = start_aware_polar(&pos, [0.0, 0.0], &d);
        let nodes: Vec<usize> = o.iter().map(|i| i + 1).collect();
        let ours = path_length(&d, &nodes);
        let exact = path_length(&d, &held_karp(&d));
        assert!((ours - exact).abs() < 1e-9, "{o:?}: {ours} vs {exact}");
    }
}

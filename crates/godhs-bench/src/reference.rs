//! The planner benchmark's reference for the shortest open path, written apart from the
//! planner's own orderer (`godhs_plan::order`) so that Table II's "ours / shortest" can come out
//! above 1: a bug in the planner's Held-Karp would otherwise be in numerator and denominator
//! alike.
//!
//! The problem, as the planner's: node 0 of a distance matrix is the start, nodes `1..=n` the
//! poses, and a path visits every pose once from the start without returning. The reference:
//! - up to [`REFERENCE_BRUTE_FORCE_MAX`] poses, every permutation (lexicographic next-permutation, `n!`);
//! - up to [`REFERENCE_EXACT_MAX`] poses, a plain dynamic program over subsets, pulled backwards: the
//!   shortest way to finish from pose `j` with the set `S` still to visit is
//!   `min over k in S of d[j][k] + finish(k, S - k)` (`O(2^n n^2)`);
//! - above that, a lower bound, not a path: the weight of a minimum spanning tree over nodes
//!   `0..=n` (Prim). A path through every node is a spanning tree, so no path is shorter, and a
//!   ratio to the bound is at least the ratio to the optimum.

/// Most poses solved by trying every order.
pub const REFERENCE_BRUTE_FORCE_MAX: usize = 8;

/// Most poses solved exactly.
pub const REFERENCE_EXACT_MAX: usize = 12;

/// The reference length of an instance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathReference {
    /// Metres: the optimum, or a lower bound on it.
    pub length_m: f64,
    /// Whether `length_m` is the optimum (else the spanning-tree bound).
    pub exact: bool,
}

/// The reference for distance matrix `d` (square; node 0 the start).
pub fn path_reference(d: &[Vec<f64>]) -> PathReference {
    let n = d.len().saturating_sub(1);
    if n <= REFERENCE_BRUTE_FORCE_MAX {
        PathReference { length_m: brute_force(d), exact: true }
    } else if n <= REFERENCE_EXACT_MAX {
        PathReference { length_m: subset_program(d), exact: true }
    } else {
        PathReference { length_m: spanning_tree(d), exact: false }
    }
}

/// The sum of references of several instances (the stops of one feature): exact when all are.
pub fn reference_sum(parts: impl IntoIterator<Item = PathReference>) -> PathReference {
    parts.into_iter().fold(PathReference { length_m: 0.0, exact: true }, |a, b| PathReference {
        length_m: a.length_m + b.length_m,
        exact: a.exact && b.exact,
    })
}

/// The shortest open path by trying every order of `1..=n`.
pub fn brute_force(d: &[Vec<f64>]) -> f64 {
    let n = d.len().saturating_sub(1);
    let mut perm: Vec<usize> = (1..=n).collect();
    let mut best = f64::INFINITY;
    loop {
        let mut len = 0.0;
        let mut at = 0;
        for &k in &perm {
            len += d[at][k];
            at = k;
        }
        best = best.min(len);
        if !next_permutation(&mut perm) {
            return if n == 0 { 0.0 } else { best };
        }
    }
}

/// Rearranges `v` into the next permutation in lexicographic order; false after the last.
fn next_permutation(v: &mut [usize]) -> bool {
    let Some(i) = (1..v.len()).rev().find(|&i| v[i - 1] < v[i]) else {
        return false;
    };
    let j = (i..v.len()).rev().find(|&j| v[j] > v[i - 1]).unwrap_or(i);
    v.swap(i - 1, j);
    v[i..].reverse();
    true
}

/// The shortest open path by the backward subset program (module docs).
pub fn subset_program(d: &[Vec<f64>]) -> f64 {
    let n = d.len().saturating_sub(1);
    if n == 0 {
        return 0.0;
    }
    // finish[s * n + j]: the shortest way to visit the poses of set `s` (bit k: pose k + 1)
    // starting at pose j + 1, which is not in `s`.
    let sets = 1usize << n;
    let mut finish = vec![f64::INFINITY; sets * n];
    // The empty set: nothing left to visit from any pose.
    finish[..n].fill(0.0);
    for s in 1..sets {
        for j in (0..n).filter(|j| s & (1 << j) == 0) {
            let mut best = f64::INFINITY;
            for k in (0..n).filter(|k| s & (1 << k) != 0) {
                best = best.min(d[j + 1][k + 1] + finish[(s & !(1 << k)) * n + k]);
            }
            finish[s * n + j] = best;
        }
    }
    let all = sets - 1;
    (0..n).map(|k| d[0][k + 1] + finish[(all & !(1 << k)) * n + k]).fold(f64::INFINITY, f64::min)
}

/// The weight of a minimum spanning tree over all nodes (Prim).
pub fn spanning_tree(d: &[Vec<f64>]) -> f64 {
    let m = d.len();
    if m <= 1 {
        return 0.0;
    }
    let mut in_tree = vec![false; m];
    let mut reach = vec![f64::INFINITY; m];
    reach[0] = 0.0;
    let mut total = 0.0;
    for _ in 0..m {
        let Some(u) =
            (0..m).filter(|&u| !in_tree[u]).min_by(|&a, &b| reach[a].total_cmp(&reach[b]))
        else {
            break;
        };
        in_tree[u] = true;
        total += reach[u];
        for v in 0..m {
            if !in_tree[v] {
                reach[v] = reach[v].min(d[u][v].min(d[v][u]));
            }
        }
    }
    total
}

/// Euclidean distances between 3D points, the first the start.
pub fn euclidean(points: &[[f64; 3]]) -> Vec<Vec<f64>> {
    let dist = |a: [f64; 3], b: [f64; 3]| {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    };
    points.iter().map(|a| points.iter().map(|b| dist(*a, *b)).collect()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn on_a_line(xs: &[f64]) -> Vec<Vec<f64>> {
        euclidean(&xs.iter().map(|x| [*x, 0.0, 0.0]).collect::<Vec<_>>())
    }

    /// A scrambled order of points `0, 1, .., n` on a line after a start at `start`.
    fn line_instance(n: usize, start: f64) -> Vec<Vec<f64>> {
        let mut xs = vec![start];
        xs.extend((0..n).map(|i| ((i * 7) % n) as f64));
        on_a_line(&xs)
    }

    #[test]
    fn points_on_a_line_from_one_end_are_walked_end_to_end() {
        // Start at -1, poses at 0..n-1: the optimum is n (walk right), known by construction.
        for n in [1, 2, 5, 8] {
            let d = line_instance(n, -1.0);
            assert!((brute_force(&d) - n as f64).abs() < 1e-9, "n = {n}");
            assert!((subset_program(&d) - n as f64).abs() < 1e-9, "n = {n}");
        }
        for n in [9, 12] {
            let r = path_reference(&line_instance(n, -1.0));
            assert!(r.exact && (r.length_m - n as f64).abs() < 1e-9, "n = {n}: {r:?}");
        }
    }

    #[test]
    fn from_the_middle_of_a_line_the_nearer_end_goes_first() {
        // Poses 0..=10 (scrambled), start at 3: go left to 0 (3), then right to 10 (10) = 13.
        let mut xs = vec![3.0];
        xs.extend((0..=10).map(|i| ((i * 7) % 11) as f64));
        let d = on_a_line(&xs);
        assert!((subset_program(&d) - 13.0).abs() < 1e-9);
        let mut xs = vec![3.0];
        xs.extend([0.0, 10.0, 5.0, 1.0, 7.0, 2.0, 8.0]);
        assert!((brute_force(&on_a_line(&xs)) - 13.0).abs() < 1e-9);
    }

    #[test]
    fn a_regular_polygon_is_walked_round_from_a_vertex() {
        // The start and n poses at the vertices of a regular (n + 1)-gon of side s: the best
        // open path walks round, n sides (any other order skips across a longer chord).
        for n in [4, 7, 10] {
            let m = n + 1;
            let r = 1.0;
            let pts: Vec<[f64; 3]> = (0..m)
                .map(|k| {
                    let a = std::f64::consts::TAU * ((k * 3) % m) as f64 / m as f64;
                    [r * a.cos(), r * a.sin(), 0.0]
                })
                .collect();
            // Keep the start where it is; the poses' numbering is scrambled by the `* 3`.
            let side = 2.0 * r * (std::f64::consts::PI / m as f64).sin();
            let d = euclidean(&pts);
            let got = path_reference(&d).length_m;
            assert!((got - n as f64 * side).abs() < 1e-9, "n = {n}: {got}");
        }
    }

    #[test]
    fn brute_force_and_the_subset_program_agree_on_random_instances() {
        let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        for n in 0..=8 {
            for _ in 0..5 {
                let pts: Vec<[f64; 3]> =
                    (0..=n).map(|_| [next() * 3.0, next() * 3.0, next()]).collect();
                let d = euclidean(&pts);
                let (a, b) = (brute_force(&d), subset_program(&d));
                assert!((a - b).abs() < 1e-9, "n = {n}: {a} vs {b}");
                assert!(spanning_tree(&d) <= a + 1e-9, "the bound is below the optimum");
            }
        }
    }

    #[test]
    fn above_twelve_poses_the_reference_is_the_spanning_tree_bound() {
        // On a line the spanning tree is the span: a tight bound when starting at an end.
        let r = path_reference(&line_instance(20, -1.0));
        assert!(!r.exact);
        assert!((r.length_m - 20.0).abs() < 1e-9, "{r:?}");
        let both = reference_sum([r, PathReference { length_m: 1.0, exact: true }]);
        assert!(!both.exact && (both.length_m - 21.0).abs() < 1e-9);
    }
}

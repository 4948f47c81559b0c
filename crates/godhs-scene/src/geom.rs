//! Small planar geometry the scene model needs for validation and import.
//!
//! Conventions for the whole project: metres and radians, right-handed, z up. The floor is the
//! plane z = 0; x and y span it. A yaw is a rotation about +z, counter-clockwise seen from above,
//! normalised to (-pi, pi]. Heavy geometry (ray casts, overlaps of 3D boxes) belongs to the
//! simulator, which uses a geometry library; this module only holds what validating a file needs.

use serde::{Deserialize, Serialize};

/// A point on the floor plane, in metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Point2 {
    /// x in metres.
    pub x: f64,
    /// y in metres.
    pub y: f64,
}

impl Point2 {
    /// A point from its coordinates in metres.
    pub const fn new(x: f64, y: f64) -> Self {
        Self { x, y }
    }

    /// Euclidean distance to `other`, in metres.
    pub fn distance(self, other: Point2) -> f64 {
        (self.x - other.x).hypot(self.y - other.y)
    }
}

/// A point in space, in metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Point3 {
    /// x in metres.
    pub x: f64,
    /// y in metres.
    pub y: f64,
    /// z (height above the floor) in metres.
    pub z: f64,
}

impl Point3 {
    /// A point from its coordinates in metres.
    pub const fn new(x: f64, y: f64, z: f64) -> Self {
        Self { x, y, z }
    }

    /// The projection onto the floor.
    pub const fn xy(self) -> Point2 {
        Point2::new(self.x, self.y)
    }
}

/// A planar pose: position on the floor and yaw about +z.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pose2 {
    /// x in metres.
    pub x: f64,
    /// y in metres.
    pub y: f64,
    /// Yaw in radians, counter-clockwise from +x, in (-pi, pi].
    pub yaw_rad: f64,
}

impl Pose2 {
    /// A pose; the yaw is normalised to (-pi, pi].
    pub fn new(x: f64, y: f64, yaw_rad: f64) -> Self {
        Self { x, y, yaw_rad: normalize_angle(yaw_rad) }
    }

    /// The position.
    pub const fn position(self) -> Point2 {
        Point2::new(self.x, self.y)
    }

    /// A point given in this pose's frame, expressed in the world frame.
    pub fn transform(self, local: Point2) -> Point2 {
        let (s, c) = self.yaw_rad.sin_cos();
        Point2::new(self.x + c * local.x - s * local.y, self.y + s * local.x + c * local.y)
    }

    /// A world point expressed in this pose's frame.
    pub fn inverse_transform(self, world: Point2) -> Point2 {
        let (s, c) = self.yaw_rad.sin_cos();
        let (dx, dy) = (world.x - self.x, world.y - self.y);
        Point2::new(c * dx + s * dy, -s * dx + c * dy)
    }
}

/// An angle mapped to (-pi, pi].
pub fn normalize_angle(a: f64) -> f64 {
    if !a.is_finite() {
        return a;
    }
    let two_pi = std::f64::consts::TAU;
    let mut r = a.rem_euclid(two_pi);
    if r > std::f64::consts::PI {
        r -= two_pi;
    }
    r
}

/// Twice the signed area of a polygon (positive when counter-clockwise).
pub fn signed_area2(poly: &[Point2]) -> f64 {
    let n = poly.len();
    (0..n)
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            a.x * b.y - b.x * a.y
        })
        .sum()
}

/// Area of a simple polygon in square metres.
pub fn polygon_area(poly: &[Point2]) -> f64 {
    signed_area2(poly).abs() / 2.0
}

/// Centroid of a simple polygon (area-weighted); the vertex mean when the area vanishes.
pub fn polygon_centroid(poly: &[Point2]) -> Point2 {
    let a2 = signed_area2(poly);
    let n = poly.len();
    if n == 0 {
        return Point2::new(0.0, 0.0);
    }
    if a2.abs() < 1e-12 {
        let (sx, sy) = poly.iter().fold((0.0, 0.0), |(sx, sy), p| (sx + p.x, sy + p.y));
        return Point2::new(sx / n as f64, sy / n as f64);
    }
    let (mut cx, mut cy) = (0.0, 0.0);
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        let cross = a.x * b.y - b.x * a.y;
        cx += (a.x + b.x) * cross;
        cy += (a.y + b.y) * cross;
    }
    Point2::new(cx / (3.0 * a2), cy / (3.0 * a2))
}

/// Whether `p` lies inside the polygon (even-odd rule; points on the boundary may go either way).
pub fn point_in_polygon(p: Point2, poly: &[Point2]) -> bool {
    let n = poly.len();
    let mut inside = false;
    let mut j = n.wrapping_sub(1);
    for i in 0..n {
        let (a, b) = (poly[i], poly[j]);
        if (a.y > p.y) != (b.y > p.y) {
            let x_cross = (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x;
            if p.x < x_cross {
                inside = !inside;
            }
        }
        j = i;
    }
    inside
}

/// Distance from `p` to the segment `a`-`b`, in metres.
pub fn distance_to_segment(p: Point2, a: Point2, b: Point2) -> f64 {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let len2 = dx * dx + dy * dy;
    if len2 == 0.0 {
        return p.distance(a);
    }
    let t = (((p.x - a.x) * dx + (p.y - a.y) * dy) / len2).clamp(0.0, 1.0);
    p.distance(Point2::new(a.x + t * dx, a.y + t * dy))
}

/// Distance from `p` to the boundary of the polygon, in metres.
pub fn distance_to_boundary(p: Point2, poly: &[Point2]) -> f64 {
    let n = poly.len();
    (0..n).map(|i| distance_to_segment(p, poly[i], poly[(i + 1) % n])).fold(f64::INFINITY, f64::min)
}

/// Signed distance from `p` to the polygon: negative inside, positive outside.
pub fn signed_distance(p: Point2, poly: &[Point2]) -> f64 {
    let d = distance_to_boundary(p, poly);
    if point_in_polygon(p, poly) {
        -d
    } else {
        d
    }
}

fn orient(a: Point2, b: Point2, c: Point2) -> f64 {
    (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x)
}

fn on_segment(a: Point2, b: Point2, p: Point2, eps: f64) -> bool {
    p.x >= a.x.min(b.x) - eps
        && p.x <= a.x.max(b.x) + eps
        && p.y >= a.y.min(b.y) - eps
        && p.y <= a.y.max(b.y) + eps
}

/// Whether the closed segments `a`-`b` and `c`-`d` share a point (within `eps` metres).
pub fn segments_intersect(a: Point2, b: Point2, c: Point2, d: Point2, eps: f64) -> bool {
    let d1 = orient(c, d, a);
    let d2 = orient(c, d, b);
    let d3 = orient(a, b, c);
    let d4 = orient(a, b, d);
    let scale_ab = a.distance(b).max(1e-12);
    let scale_cd = c.distance(d).max(1e-12);
    let (e_ab, e_cd) = (eps * scale_ab, eps * scale_cd);
    if ((d1 > e_cd && d2 < -e_cd) || (d1 < -e_cd && d2 > e_cd))
        && ((d3 > e_ab && d4 < -e_ab) || (d3 < -e_ab && d4 > e_ab))
    {
        return true;
    }
    (d1.abs() <= e_cd && on_segment(c, d, a, eps))
        || (d2.abs() <= e_cd && on_segment(c, d, b, eps))
        || (d3.abs() <= e_ab && on_segment(a, b, c, eps))
        || (d4.abs() <= e_ab && on_segment(a, b, d, eps))
}

/// The first pair of edges `(i, j)` of the polygon that touch or cross although they are not
/// neighbours, if any: the polygon is simple exactly when this is `None`. Quadratic in the number
/// of vertices, which validation bounds.
pub fn first_self_intersection(poly: &[Point2]) -> Option<(usize, usize)> {
    let n = poly.len();
    if n < 4 {
        return None;
    }
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        for j in (i + 2)..n {
            if i == 0 && j == n - 1 {
                continue; // neighbours through the closing edge
            }
            let (c, d) = (poly[j], poly[(j + 1) % n]);
            if segments_intersect(a, b, c, d, 1e-9) {
                return Some((i, j));
            }
        }
    }
    None
}

/// Removes repeated consecutive vertices (closer than `eps`) and vertices on a straight line
/// between their neighbours, keeping the shape.
pub fn simplify_polygon(poly: &[Point2], eps: f64) -> Vec<Point2> {
    let mut pts: Vec<Point2> = Vec::with_capacity(poly.len());
    for &p in poly {
        if pts.last().is_none_or(|q| q.distance(p) > eps) {
            pts.push(p);
        }
    }
    while pts.len() > 1 && pts[0].distance(pts[pts.len() - 1]) <= eps {
        pts.pop();
    }
    let mut changed = true;
    while changed && pts.len() > 3 {
        changed = false;
        let n = pts.len();
        for i in 0..n {
            let (prev, cur, next) = (pts[(i + n - 1) % n], pts[i], pts[(i + 1) % n]);
            if distance_to_segment(cur, prev, next) <= eps {
                pts.remove(i);
                changed = true;
                break;
            }
        }
    }
    pts
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> Vec<Point2> {
        vec![Point2::new(0., 0.), Point2::new(2., 0.), Point2::new(2., 2.), Point2::new(0., 2.)]
    }

    #[test]
    fn area_and_orientation() {
        assert_eq!(polygon_area(&square()), 4.0);
        assert!(signed_area2(&square()) > 0.0);
        let mut cw = square();
        cw.reverse();
        assert!(signed_area2(&cw) < 0.0);
        assert_eq!(polygon_centroid(&square()), Point2::new(1.0, 1.0));
    }

    #[test]
    fn bowtie_is_not_simple() {
        let bowtie = vec![
            Point2::new(0., 0.),
            Point2::new(2., 2.),
            Point2::new(2., 0.),
            Point2::new(0., 2.),
        ];
        assert!(first_self_intersection(&bowtie).is_some());
        assert!(first_self_intersection(&square()).is_none());
    }

    #[test]
    fn collinear_vertices_are_simple_and_simplify_away() {
        let poly = vec![
            Point2::new(0., 0.),
            Point2::new(1., 0.),
            Point2::new(2., 0.),
            Point2::new(2., 2.),
            Point2::new(0., 2.),
        ];
        assert!(first_self_intersection(&poly).is_none());
        assert_eq!(simplify_polygon(&poly, 1e-6).len(), 4);
    }

    #[test]
    fn pose_transforms_round_trip() {
        let pose = Pose2::new(1.0, 2.0, 0.7);
        let p = Point2::new(0.3, -0.4);
        let q = pose.inverse_transform(pose.transform(p));
        assert!((q.x - p.x).abs() < 1e-12 && (q.y - p.y).abs() < 1e-12);
    }

    #[test]
    fn angles_normalise_into_half_open_interval() {
        let pi = std::f64::consts::PI;
        assert!((normalize_angle(3.0 * pi) - pi).abs() < 1e-12);
        assert!((normalize_angle(-pi) - pi).abs() < 1e-12);
        assert!((normalize_angle(0.5) - 0.5).abs() < 1e-15);
    }

    #[test]
    fn signed_distance_sign() {
        assert!(signed_distance(Point2::new(1.0, 1.0), &square()) < 0.0);
        assert!((signed_distance(Point2::new(3.0, 1.0), &square()) - 1.0).abs() < 1e-12);
    }
}

//! The true occupancy grid the simulator rasterises from its world (for navigation and for
//! scoring exploration). The robot's own map is [`godhs_robot::OccupancyMap`].

use godhs_scene::point_in_polygon;
use godhs_scene::{Point2, Scene};

use crate::world::{Owner, World};
use godhs_robot::{dilate, GridGeometry};

pub use godhs_robot::TrueMap;
pub use godhs_robot::{count, CellState, OccupancyMap};

/// Rasterises the world of `scene` into its true floor plan.
pub fn true_map(
    scene: &Scene,
    world: &World,
    resolution_m: f64,
    body_height_m: f64,
    inflation_m: f64,
) -> TrueMap {
    let rooms = &scene.layout().rooms;
    let (mut min, mut max) = (Point2::new(f64::MAX, f64::MAX), Point2::new(f64::MIN, f64::MIN));
    for p in rooms.iter().flat_map(|r| r.polygon.iter()) {
        min = Point2::new(min.x.min(p.x), min.y.min(p.y));
        max = Point2::new(max.x.max(p.x), max.y.max(p.y));
    }
    let margin = 1.0;
    let geometry = GridGeometry::covering(
        Point2::new(min.x - margin, min.y - margin),
        Point2::new(max.x + margin, max.y + margin),
        resolution_m,
    );
    let mut inside = vec![false; geometry.len()];
    for (idx, cell) in inside.iter_mut().enumerate() {
        let c = geometry.center(geometry.cell(idx));
        *cell = rooms.iter().any(|r| point_in_polygon(c, &r.polygon));
    }
    let mut occupied = vec![false; geometry.len()];
    for s in world.body().solids() {
        let blocks = match s.owner {
            Owner::Wall(_) => true,
            Owner::Carrier(_) => (s.aabb.mins.z as f64) < body_height_m,
        };
        if !blocks {
            continue;
        }
        let pad = geometry.resolution_m;
        let lo =
            geometry.cell_of(Point2::new(s.aabb.mins.x as f64 - pad, s.aabb.mins.y as f64 - pad));
        let hi =
            geometry.cell_of(Point2::new(s.aabb.maxs.x as f64 + pad, s.aabb.maxs.y as f64 + pad));
        let he = s.shape.half_extents;
        for j in lo.1..=hi.1 {
            for i in lo.0..=hi.0 {
                let Some(idx) = geometry.index((i, j)) else { continue };
                let c = geometry.center((i, j));
                let local = s.pose.inverse_transform_point(parry3d::math::Vector::new(
                    c.x as f32,
                    c.y as f32,
                    s.pose.translation.z,
                ));
                // A cell is blocked when any part of it touches the box (the box grown by half
                // a cell), so that a LiDAR hit never lands in a cell the truth calls free.
                let half_cell = (geometry.resolution_m / 2.0) as f32;
                if local.x.abs() < he.x + half_cell && local.y.abs() < he.y + half_cell {
                    occupied[idx] = true;
                }
            }
        }
    }
    let blocked: Vec<bool> = occupied.iter().zip(&inside).map(|(o, i)| *o || !*i).collect();
    let grown = dilate(&geometry, &blocked, inflation_m);
    let navigable = grown.iter().map(|g| !g).collect();
    TrueMap { geometry, occupied, inside, navigable }
}

//! A seeded generator of valid, varied flats (`godhs scene generate --rooms N --seed S`).
//!
//! The same configuration gives the same scene, byte for byte (ChaCha8 from the seed; no clock,
//! no hash-map order). The placement rules below are how *this generator* furnishes a flat; they
//! are test fixtures, never a reasoner's knowledge.
//!
//! Layout: a corridor along +x, 1.6 to 2.2 m wide, with `ceil(N/2)` rooms above it and
//! `floor(N/2)` below. Room widths are drawn from 3.0 to 5.5 m and the row depths from 3.0 to
//! 5.0 m; the last room of the shorter row stretches so that both rows end with the corridor.
//! Every room has a 0.9 m door to the corridor; neighbours in a row share a door with
//! probability 0.3. Walls are derived from the polygons. The robot starts in the corridor.
//!
//! Room types: the first rooms are a kitchen, a living room, a bedroom and a bathroom (in random
//! order), further rooms are drawn from bedroom, bathroom, study, restroom and dining room.
//!
//! Furniture: each room type has a table of carriers (label, size, openable, features, whether
//! it stands against a wall, and the items it may hold with the feature they go to). Every
//! carrier of the table is placed with its probability; a carrier against a wall faces into
//! the room, free-standing ones are placed in the open. Carriers keep 0.6 m from each other and
//! 1.2 m from doors, and stay inside their room. Each carrier gets 0 to 3 items from its list;
//! an item on `top` rests on the top surface, `inside` sits within the box, `bottom` on the floor
//! under it, `sides` against a face.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::SceneError;
use crate::geom::{Point2, Pose2};
use crate::model::Feature;
use crate::raw::{RawCarrier, RawDoor, RawItem, RawPose, RawRoom, RawScene, FORMAT};

/// Generator settings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GenerateConfig {
    /// Rooms besides the corridor, 1 to 12.
    pub rooms: usize,
    /// Seed: the same seed gives the same scene.
    pub seed: u64,
}

struct CarrierSpec {
    label: &'static str,
    size: [f64; 3],
    openable: bool,
    features: &'static [Feature],
    against_wall: bool,
    probability: f64,
    items: &'static [(&'static str, Feature)],
}

use Feature::{Bottom, Inside, Sides, Top};

const fn c(
    label: &'static str,
    size: [f64; 3],
    openable: bool,
    features: &'static [Feature],
    against_wall: bool,
    probability: f64,
    items: &'static [(&'static str, Feature)],
) -> CarrierSpec {
    CarrierSpec { label, size, openable, features, against_wall, probability, items }
}

const KITCHEN: &[CarrierSpec] = &[
    c(
        "fridge",
        [0.7, 0.8, 1.8],
        true,
        &[Top, Sides, Inside],
        true,
        1.0,
        &[
            ("orange", Inside),
            ("milk", Inside),
            ("apple", Inside),
            ("egg", Inside),
            ("magnet", Sides),
        ],
    ),
    c(
        "counter",
        [0.6, 2.0, 0.9],
        false,
        &[Top, Sides, Bottom],
        true,
        1.0,
        &[("knife", Top), ("cutting board", Top), ("kettle", Top), ("bread", Top)],
    ),
    c(
        "cabinet",
        [0.5, 1.0, 0.9],
        true,
        &[Top, Sides, Inside],
        true,
        0.8,
        &[("plate", Inside), ("bowl", Inside), ("pan", Inside)],
    ),
    c("microwave", [0.4, 0.5, 0.3], true, &[Top, Sides, Inside], true, 0.5, &[("cup", Inside)]),
    c(
        "kitchen table",
        [0.9, 1.4, 0.75],
        false,
        &[Top, Bottom, Sides],
        false,
        0.9,
        &[("banana", Top), ("mug", Top), ("newspaper", Top), ("bag", Bottom)],
    ),
];
const LIVING: &[CarrierSpec] = &[
    c(
        "sofa",
        [0.9, 2.0, 0.8],
        false,
        &[Top, Sides, Bottom],
        true,
        1.0,
        &[("remote control", Top), ("pillow", Top), ("magazine", Top), ("coin", Bottom)],
    ),
    c(
        "coffee table",
        [0.6, 1.1, 0.45],
        false,
        &[Top, Bottom, Sides],
        false,
        1.0,
        &[("book", Top), ("remote control", Top), ("lemon", Top), ("magazine", Bottom)],
    ),
    c(
        "tv stand",
        [0.45, 1.5, 0.5],
        false,
        &[Top, Sides, Inside],
        true,
        0.9,
        &[("game controller", Top), ("dvd", Inside), ("router", Inside)],
    ),
    c(
        "bookshelf",
        [0.35, 1.0, 1.8],
        false,
        &[Top, Sides, Inside],
        true,
        0.7,
        &[("book", Inside), ("vase", Top), ("photo frame", Inside)],
    ),
    c("armchair", [0.8, 0.8, 0.9], false, &[Top, Sides], true, 0.5, &[("blanket", Top)]),
];
const BEDROOM: &[CarrierSpec] = &[
    c(
        "bed",
        [2.0, 1.6, 0.6],
        false,
        &[Top, Bottom, Sides],
        true,
        1.0,
        &[("pillow", Top), ("teddy bear", Top), ("slippers", Bottom), ("suitcase", Bottom)],
    ),
    c(
        "nightstand",
        [0.4, 0.45, 0.55],
        true,
        &[Top, Sides, Inside],
        true,
        0.9,
        &[("alarm clock", Top), ("glasses", Top), ("phone charger", Inside)],
    ),
    c(
        "wardrobe",
        [0.6, 1.2, 2.0],
        true,
        &[Top, Sides, Inside],
        true,
        0.8,
        &[("shirt", Inside), ("hat", Top), ("shoes", Inside)],
    ),
    c(
        "dresser",
        [0.5, 1.2, 0.9],
        true,
        &[Top, Sides, Inside],
        true,
        0.7,
        &[("perfume", Top), ("jewelry box", Top), ("socks", Inside)],
    ),
];
const BATHROOM: &[CarrierSpec] = &[
    c(
        "bathtub",
        [0.8, 1.7, 0.55],
        false,
        &[Top, Sides],
        true,
        1.0,
        &[("rubber duck", Top), ("shampoo", Top)],
    ),
    c(
        "sink",
        [0.5, 0.7, 0.85],
        false,
        &[Top, Sides, Bottom],
        true,
        1.0,
        &[("toothbrush", Top), ("soap", Top), ("bucket", Bottom)],
    ),
    c(
        "bathroom cabinet",
        [0.35, 0.6, 0.8],
        true,
        &[Top, Sides, Inside],
        true,
        0.7,
        &[("towel", Inside), ("medicine", Inside), ("toilet paper", Inside)],
    ),
    c("toilet", [0.7, 0.4, 0.8], false, &[Top, Sides], true, 0.8, &[("toilet paper", Top)]),
];
const STUDY: &[CarrierSpec] = &[
    c(
        "desk",
        [0.7, 1.4, 0.75],
        false,
        &[Top, Bottom, Sides],
        true,
        1.0,
        &[("laptop", Top), ("keyboard", Top), ("mouse", Top), ("pen", Top), ("backpack", Bottom)],
    ),
    c(
        "bookshelf",
        [0.35, 1.0, 1.8],
        false,
        &[Top, Sides, Inside],
        true,
        1.0,
        &[("book", Inside), ("ring binder", Inside), ("globe", Top)],
    ),
    c(
        "filing cabinet",
        [0.6, 0.45, 1.0],
        true,
        &[Top, Sides, Inside],
        true,
        0.6,
        &[("folder", Inside), ("stapler", Top)],
    ),
    c("office chair", [0.6, 0.6, 1.0], false, &[Top, Sides], false, 0.7, &[("jacket", Top)]),
];
const RESTROOM: &[CarrierSpec] = &[
    c(
        "toilet",
        [0.7, 0.4, 0.8],
        false,
        &[Top, Sides],
        true,
        1.0,
        &[("toilet paper", Top), ("magazine", Top)],
    ),
    c(
        "sink",
        [0.45, 0.6, 0.85],
        false,
        &[Top, Sides, Bottom],
        true,
        0.9,
        &[("soap", Top), ("hand towel", Sides)],
    ),
    c(
        "shelf",
        [0.3, 0.8, 1.2],
        false,
        &[Top, Sides, Inside],
        true,
        0.6,
        &[("air freshener", Top), ("toilet paper", Inside)],
    ),
];
const DINING: &[CarrierSpec] = &[
    c(
        "dining table",
        [1.0, 1.8, 0.75],
        false,
        &[Top, Bottom, Sides],
        false,
        1.0,
        &[("plate", Top), ("fork", Top), ("wine glass", Top), ("candle", Top)],
    ),
    c(
        "sideboard",
        [0.5, 1.6, 0.9],
        true,
        &[Top, Sides, Inside],
        true,
        0.8,
        &[("napkin", Inside), ("fruit bowl", Top), ("wine bottle", Inside)],
    ),
    c("chair", [0.5, 0.5, 0.9], false, &[Top, Sides], false, 0.6, &[("cushion", Top)]),
];

fn table_for(room_type: &str) -> &'static [CarrierSpec] {
    match room_type {
        "kitchen" => KITCHEN,
        "living room" => LIVING,
        "bedroom" => BEDROOM,
        "bathroom" => BATHROOM,
        "study" => STUDY,
        "restroom" => RESTROOM,
        _ => DINING,
    }
}

fn slug(s: &str) -> String {
    s.replace(' ', "-")
}

/// An axis-aligned rectangle `[x0, y0, x1, y1]`.
type Rect = [f64; 4];

fn overlaps(a: &Rect, b: &Rect, gap: f64) -> bool {
    a[0] < b[2] + gap && b[0] < a[2] + gap && a[1] < b[3] + gap && b[1] < a[3] + gap
}

fn round_to(v: f64, step: f64) -> f64 {
    (v / step).round() * step
}

struct RoomPlan {
    id: String,
    room_type: String,
    rect: Rect,
    /// Door centres on this room's boundary.
    doors: Vec<Point2>,
}

/// Generates a flat as a raw scene (valid by construction; the caller may validate it again).
pub fn generate_raw(cfg: &GenerateConfig) -> Result<RawScene, SceneError> {
    if !(1..=12).contains(&cfg.rooms) {
        return Err(SceneError::Invalid {
            file: "<generator>".into(),
            issues: vec![crate::error::Issue {
                file: "<generator>".into(),
                path: "/rooms".into(),
                problem: format!("{} rooms requested", cfg.rooms),
                fix: "ask for 1 to 12 rooms".into(),
            }],
        });
    }
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let n = cfg.rooms;

    let mut types: Vec<&str> = vec!["kitchen", "living room", "bedroom", "bathroom"];
    for i in (1..types.len()).rev() {
        let j = rng.random_range(0..=i);
        types.swap(i, j);
    }
    types.truncate(n.min(4));
    const EXTRA: [&str; 5] = ["bedroom", "bathroom", "study", "restroom", "dining room"];
    while types.len() < n {
        types.push(EXTRA[rng.random_range(0..EXTRA.len())]);
    }

    let cw = round_to(rng.random_range(1.6..2.2), 0.1);
    let n_top = n.div_ceil(2);
    let widths: Vec<f64> = (0..n).map(|_| round_to(rng.random_range(3.0..5.5), 0.1)).collect();
    let (top_w, bottom_w) = widths.split_at(n_top);
    let len_top: f64 = top_w.iter().sum();
    let len_bottom: f64 = bottom_w.iter().sum();
    let length = len_top.max(len_bottom);
    let depth_top = round_to(rng.random_range(3.0..5.0), 0.1);
    let depth_bottom = round_to(rng.random_range(3.0..5.0), 0.1);

    let mut plans: Vec<RoomPlan> = Vec::new();
    let mut counts: std::collections::BTreeMap<String, usize> = Default::default();
    let mut room_id = |t: &str| {
        let k = counts.entry(t.to_owned()).or_insert(0);
        *k += 1;
        if *k == 1 {
            slug(t)
        } else {
            format!("{}-{k}", slug(t))
        }
    };
    for (row, ws, y0, y1, row_len) in [
        (0usize, top_w, cw, cw + depth_top, len_top),
        (1usize, bottom_w, -depth_bottom, 0.0, len_bottom),
    ] {
        let mut x = 0.0;
        for (k, &w) in ws.iter().enumerate() {
            let w = if k + 1 == ws.len() { w + (length - row_len) } else { w };
            let t = types[if row == 0 { k } else { n_top + k }];
            plans.push(RoomPlan {
                id: room_id(t),
                room_type: t.to_owned(),
                rect: [x, y0, x + w, y1],
                doors: Vec::new(),
            });
            x += w;
        }
    }

    let mut doors: Vec<RawDoor> = Vec::new();
    for plan in plans.iter_mut() {
        let r = plan.rect;
        let cx = round_to(rng.random_range(r[0] + 0.7..r[2] - 0.7), 0.05);
        let cy = if r[1] >= cw - 1e-9 { cw } else { 0.0 };
        let center = Point2::new(cx, cy);
        plan.doors.push(center);
        doors.push(RawDoor {
            id: format!("door-{}", plan.id),
            rooms: vec!["corridor".into(), plan.id.clone()],
            center: [cx, cy],
            width_m: 0.9,
            kind: crate::model::DoorKind::Doorway,
        });
    }
    for i in 0..plans.len() {
        for j in (i + 1)..plans.len() {
            let (a, b) = (plans[i].rect, plans[j].rect);
            let same_row = (a[1] - b[1]).abs() < 1e-9;
            if !same_row || (a[2] - b[0]).abs() > 1e-9 || !rng.random_bool(0.3) {
                continue;
            }
            let cy = round_to(rng.random_range(a[1] + 0.8..a[3] - 0.8), 0.05);
            let center = Point2::new(a[2], cy);
            plans[i].doors.push(center);
            plans[j].doors.push(center);
            doors.push(RawDoor {
                id: format!("door-{}-{}", plans[i].id, plans[j].id),
                rooms: vec![plans[i].id.clone(), plans[j].id.clone()],
                center: [a[2], cy],
                width_m: 0.9,
                kind: crate::model::DoorKind::Doorway,
            });
        }
    }

    let rect_poly = |r: Rect| vec![[r[0], r[1]], [r[2], r[1]], [r[2], r[3]], [r[0], r[3]]];
    let mut rooms = vec![RawRoom {
        id: "corridor".into(),
        room_type: "corridor".into(),
        polygon: rect_poly([0.0, 0.0, length, cw]),
    }];
    rooms.extend(plans.iter().map(|p| RawRoom {
        id: p.id.clone(),
        room_type: p.room_type.clone(),
        polygon: rect_poly(p.rect),
    }));

    let mut carriers = Vec::new();
    let mut items = Vec::new();
    let mut serial = 0usize;
    for plan in &plans {
        let mut placed: Vec<Rect> =
            plan.doors.iter().map(|d| [d.x - 0.6, d.y - 0.6, d.x + 0.6, d.y + 0.6]).collect();
        for spec in table_for(&plan.room_type) {
            if !rng.random_bool(spec.probability) {
                continue;
            }
            let Some(pose) = place(&mut rng, plan.rect, spec, &mut placed) else { continue };
            serial += 1;
            let id = format!("{}-{serial}", slug(spec.label));
            carriers.push(RawCarrier {
                id: id.clone(),
                label: spec.label.to_owned(),
                room: plan.id.clone(),
                pose: RawPose { x: pose.x, y: pose.y, yaw_rad: pose.yaw_rad },
                size_m: spec.size,
                elevation_m: 0.0,
                openable: spec.openable,
                features: spec.features.to_vec(),
            });
            let k = rng.random_range(0..=3usize.min(spec.items.len()));
            let mut pool: Vec<usize> = (0..spec.items.len()).collect();
            for _ in 0..k {
                let pick = pool.remove(rng.random_range(0..pool.len()));
                let (label, feature) = spec.items[pick];
                serial += 1;
                let size = [0.12, 0.12, 0.1];
                let (lx, ly, z) = item_local(&mut rng, spec, feature, size);
                let p = pose.transform(Point2::new(lx, ly));
                items.push(RawItem {
                    id: format!("{}-{serial}", slug(label)),
                    label: label.to_owned(),
                    carrier: id.clone(),
                    feature,
                    position: [round_to(p.x, 0.001), round_to(p.y, 0.001), round_to(z, 0.001)],
                    size_m: Some(size),
                });
            }
        }
    }

    let sx = round_to(rng.random_range(0.6..(length - 0.6).max(0.7)), 0.05);
    let yaw = round_to(rng.random_range(-3.0..3.0), 0.01);
    Ok(RawScene {
        format: FORMAT.to_owned(),
        name: format!("generated flat ({n} rooms, seed {})", cfg.seed),
        source: Some(format!("godhs scene generate --rooms {n} --seed {}", cfg.seed)),
        robot_start: RawPose { x: sx, y: round_to(cw / 2.0, 0.05), yaw_rad: yaw },
        rooms,
        walls: None,
        doors,
        carriers,
        items,
    })
}

/// Tries to place a carrier in the room; returns its pose and records its footprint.
fn place(
    rng: &mut ChaCha8Rng,
    room: Rect,
    spec: &CarrierSpec,
    placed: &mut Vec<Rect>,
) -> Option<Pose2> {
    let [d, w, _] = spec.size;
    for _ in 0..60 {
        let (pose, fp) = if spec.against_wall {
            // Side 0: wall at y0 facing +y; 1: x1 facing -x; 2: y1 facing -y; 3: x0 facing +x.
            let side = rng.random_range(0..4);
            let (along_lo, along_hi) =
                if side % 2 == 0 { (room[0], room[2]) } else { (room[1], room[3]) };
            if along_hi - along_lo < w + 0.2 {
                continue;
            }
            let t = round_to(
                rng.random_range(along_lo + w / 2.0 + 0.05..along_hi - w / 2.0 - 0.05),
                0.05,
            );
            let off = d / 2.0 + 0.06;
            let half_pi = std::f64::consts::FRAC_PI_2;
            match side {
                0 => (
                    Pose2::new(t, room[1] + off, half_pi),
                    [t - w / 2.0, room[1] + off - d / 2.0, t + w / 2.0, room[1] + off + d / 2.0],
                ),
                1 => (
                    Pose2::new(room[2] - off, t, std::f64::consts::PI),
                    [room[2] - off - d / 2.0, t - w / 2.0, room[2] - off + d / 2.0, t + w / 2.0],
                ),
                2 => (
                    Pose2::new(t, room[3] - off, -half_pi),
                    [t - w / 2.0, room[3] - off - d / 2.0, t + w / 2.0, room[3] - off + d / 2.0],
                ),
                _ => (
                    Pose2::new(room[0] + off, t, 0.0),
                    [room[0] + off - d / 2.0, t - w / 2.0, room[0] + off + d / 2.0, t + w / 2.0],
                ),
            }
        } else {
            let margin = 0.9;
            let (hx, hy) = (d / 2.0, w / 2.0);
            if room[2] - room[0] <= 2.0 * (hx + margin) + 0.01
                || room[3] - room[1] <= 2.0 * (hy + margin) + 0.01
            {
                continue;
            }
            let x = round_to(rng.random_range(room[0] + hx + margin..room[2] - hx - margin), 0.05);
            let y = round_to(rng.random_range(room[1] + hy + margin..room[3] - hy - margin), 0.05);
            (Pose2::new(x, y, 0.0), [x - hx, y - hy, x + hx, y + hy])
        };
        if placed.iter().any(|p| overlaps(p, &fp, 0.6)) {
            continue;
        }
        placed.push(fp);
        return Some(pose);
    }
    None
}

/// Where an item goes on its carrier, in the carrier's frame: `(x, y, z)`.
fn item_local(
    rng: &mut ChaCha8Rng,
    spec: &CarrierSpec,
    feature: Feature,
    size: [f64; 3],
) -> (f64, f64, f64) {
    let [d, w, h] = spec.size;
    let (hx, hy) = ((d / 2.0 - size[0]).max(0.0), (w / 2.0 - size[1]).max(0.0));
    let mut xy = || (rng.random_range(-hx..=hx), rng.random_range(-hy..=hy));
    match feature {
        Top => {
            let (x, y) = xy();
            (x, y, h + size[2] / 2.0)
        }
        Inside => {
            let (x, y) = xy();
            (x, y, h * rng.random_range(0.3..0.7))
        }
        Bottom => {
            let (x, y) = xy();
            (x, y, size[2] / 2.0)
        }
        Sides => {
            let y = rng.random_range(-hy..=hy);
            (d / 2.0 + size[0] / 2.0 + 0.01, y, h * rng.random_range(0.4..0.8))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::validate::validate;

    #[test]
    fn generated_flats_validate_for_many_seeds_and_sizes() {
        for rooms in 1..=12 {
            for seed in 0..25 {
                let raw = generate_raw(&GenerateConfig { rooms, seed }).unwrap();
                let scene = validate(&raw, "gen")
                    .unwrap_or_else(|e| panic!("rooms {rooms} seed {seed}: {e}"));
                assert_eq!(scene.layout().rooms.len(), rooms + 1);
                assert!(scene.layout().doors.len() >= rooms);
            }
        }
    }

    #[test]
    fn same_seed_same_scene_other_seed_other_scene() {
        let a = generate_raw(&GenerateConfig { rooms: 6, seed: 7 }).unwrap();
        let b = generate_raw(&GenerateConfig { rooms: 6, seed: 7 }).unwrap();
        let c = generate_raw(&GenerateConfig { rooms: 6, seed: 8 }).unwrap();
        assert_eq!(crate::load::raw_to_json(&a), crate::load::raw_to_json(&b));
        assert_ne!(crate::load::raw_to_json(&a), crate::load::raw_to_json(&c));
    }

    #[test]
    fn flats_are_varied() {
        let labels: std::collections::BTreeSet<String> = (0..20)
            .flat_map(|seed| generate_raw(&GenerateConfig { rooms: 6, seed }).unwrap().carriers)
            .map(|c| c.label)
            .collect();
        assert!(labels.len() >= 15, "only {} carrier types over 20 flats", labels.len());
    }

    #[test]
    fn out_of_range_room_count_is_an_error() {
        assert!(generate_raw(&GenerateConfig { rooms: 0, seed: 1 }).is_err());
        assert!(generate_raw(&GenerateConfig { rooms: 13, seed: 1 }).is_err());
    }
}

//! Pictures of a search: a top-down map a person can read to see why a search went where it
//! went.
//!
//! Layers, bottom to top: the explored occupancy map with the segmented rooms (one colour
//! each); the true room outlines (dashed) with their true types; walls and doors (green, along their walls); the carriers
//! recognised (dots); the exploration route (thin, grey); and, from a trace: the search route
//! (red), the chassis pose of every view (blue triangles pointing along the heading), the
//! camera (EE) position of every view (orange dots, joined to their chassis pose), the carriers
//! in the order they were searched (numbered rings), and where the target was found (a green
//! ring). Each segmented room is labelled with its number, the type the reasoner inferred and
//! the true type of the room its centroid lies in (ground truth, drawn for evaluation only).
//!
//! The map comes from exploring the scene again with the trace's seed: exploration does not
//! depend on the reasoner, so it reproduces the map the search had. Output is deterministic
//! text (fixed precision, fixed order).

use std::collections::BTreeMap;
use std::fmt::Write as _;

use godhs_robot::{segment_robot, Segmentation};
use godhs_scene::point_in_polygon;
use godhs_scene::Point2;
use godhs_sim::Simulator;
use godhs_sim::{map_layers, to_px, xml};

use godhs_search::Event;

/// What a trace says, gathered for drawing.
#[derive(Debug, Default)]
struct Story {
    title: String,
    inferred: BTreeMap<usize, String>,
    route: Vec<[f64; 2]>,
    views: Vec<([f64; 3], [f64; 3])>,
    order: Vec<String>,
    found: Option<[f64; 3]>,
    outcome: String,
}

fn story(trace: &[Event]) -> Story {
    let mut s = Story::default();
    for e in trace {
        match e {
            Event::Start { target, strategy, reasoner, seed, .. } => {
                s.title = format!("{target}: {strategy}, {reasoner}, seed {seed}");
            }
            Event::Decision { record, .. } if record.query == "infer_room" => {
                let room = record
                    .about
                    .strip_prefix("room ")
                    .and_then(|r| r.split(':').next())
                    .and_then(|r| r.trim().parse::<usize>().ok());
                if let (Some(r), Some(t)) = (room, record.answer.first()) {
                    s.inferred.insert(r, t.clone());
                }
            }
            Event::EnterRoom { room, room_type, .. } => {
                if let Ok(r) = room.parse::<usize>() {
                    if !room_type.is_empty() {
                        s.inferred.entry(r).or_insert_with(|| room_type.clone());
                    }
                }
            }
            Event::View { carrier, camera, base, .. } => {
                s.views.push((*camera, *base));
                if !s.order.contains(carrier) {
                    s.order.push(carrier.clone());
                }
            }
            Event::Found { position, .. } => s.found = Some(*position),
            Event::Route { points, .. } => s.route.clone_from(points),
            Event::End { outcome, .. } => s.outcome.clone_from(outcome),
            _ => {}
        }
    }
    s
}

/// The true type of the room holding a point (ground truth).
fn true_type(sim: &Simulator, p: [f64; 2]) -> Option<String> {
    let layout = sim.scene().layout();
    let room =
        layout.rooms.iter().find(|r| point_in_polygon(Point2::new(p[0], p[1]), &r.polygon))?;
    sim.scene().ground_truth().room_types.get(&room.id).cloned()
}

/// Draws an explored simulator, its segmentation and (optionally) a search trace over it.
pub fn render_svg(sim: &Simulator, seg: &Segmentation, trace: Option<&[Event]>) -> String {
    let st = trace.map(story).unwrap_or_default();
    let names: Vec<String> = seg
        .rooms
        .iter()
        .map(|r| {
            let truth = true_type(sim, r.centroid).unwrap_or_else(|| "?".into());
            match st.inferred.get(&r.id) {
                Some(t) => format!("room {}: {t} (true: {truth})", r.id),
                None => format!("room {} (true: {truth})", r.id),
            }
        })
        .collect();
    let mut s = map_layers(sim, Some(seg), false, Some(&names));
    let px = to_px(sim);
    let layout = sim.scene().layout();
    for room in &layout.rooms {
        let pts: Vec<String> = room
            .polygon
            .iter()
            .map(|p| {
                let (x, y) = px(p.x, p.y);
                format!("{x:.1},{y:.1}")
            })
            .collect();
        let _ = writeln!(
            s,
            r##"<polygon points="{}" fill="none" stroke="#555555" stroke-width="1" stroke-dasharray="6 4"/>"##,
            pts.join(" ")
        );
    }
    for d in &layout.doors {
        // The opening, drawn along its wall.
        let dir = layout
            .walls
            .iter()
            .find(|w| w.id == d.wall)
            .map(|w| (w.end.x - w.start.x, w.end.y - w.start.y))
            .filter(|v| v.0.hypot(v.1) > 1e-9)
            .map_or((1.0, 0.0), |v| (v.0 / v.0.hypot(v.1), v.1 / v.0.hypot(v.1)));
        let h = d.width_m / 2.0;
        let (x1, y1) = px(d.center.x - dir.0 * h, d.center.y - dir.1 * h);
        let (x2, y2) = px(d.center.x + dir.0 * h, d.center.y + dir.1 * h);
        let _ = writeln!(
            s,
            r##"<line x1="{x1:.1}" y1="{y1:.1}" x2="{x2:.1}" y2="{y2:.1}" stroke="#2ca02c" stroke-width="5" stroke-opacity="0.8"><title>door {}</title></line>"##,
            xml(d.id.as_str())
        );
    }
    // The exploration route, faint.
    let explore: Vec<String> = sim
        .trail()
        .iter()
        .map(|p| {
            let (x, y) = px(p.x, p.y);
            format!("{x:.1},{y:.1}")
        })
        .collect();
    if explore.len() > 1 {
        let _ = writeln!(
            s,
            r##"<polyline points="{}" fill="none" stroke="#999999" stroke-width="0.8" stroke-opacity="0.6"/>"##,
            explore.join(" ")
        );
    }
    if st.route.len() > 1 {
        let pts: Vec<String> = st
            .route
            .iter()
            .map(|p| {
                let (x, y) = px(p[0], p[1]);
                format!("{x:.1},{y:.1}")
            })
            .collect();
        let _ = writeln!(
            s,
            r##"<polyline points="{}" fill="none" stroke="#d62728" stroke-width="2.5"/>"##,
            pts.join(" ")
        );
    }
    for (cam, base) in &st.views {
        let (bx, by) = px(base[0], base[1]);
        let (cx, cy) = px(cam[0], cam[1]);
        let _ = writeln!(
            s,
            r##"<line x1="{bx:.1}" y1="{by:.1}" x2="{cx:.1}" y2="{cy:.1}" stroke="#ff7f0e" stroke-width="0.8"/>"##
        );
        // A triangle along the heading (picture y grows downwards).
        let (c, n) = (base[2].cos(), -base[2].sin());
        let tip = (bx + 9.0 * c, by + 9.0 * n);
        let l = (bx - 5.0 * c - 5.0 * -n, by - 5.0 * n - 5.0 * c);
        let r = (bx - 5.0 * c + 5.0 * -n, by - 5.0 * n + 5.0 * c);
        let _ = writeln!(
            s,
            r##"<polygon points="{:.1},{:.1} {:.1},{:.1} {:.1},{:.1}" fill="#1f77b4" fill-opacity="0.8"/>"##,
            tip.0, tip.1, l.0, l.1, r.0, r.1
        );
        let _ = writeln!(s, r##"<circle cx="{cx:.1}" cy="{cy:.1}" r="2.5" fill="#ff7f0e"/>"##);
    }
    let seen: BTreeMap<String, [f64; 2]> =
        sim.seen_carriers().into_iter().map(|c| (c.track, c.position)).collect();
    for (k, track) in st.order.iter().enumerate() {
        let p = seen.get(track).copied().or_else(|| {
            layout.carriers.iter().find(|c| c.id.as_str() == track).map(|c| [c.pose.x, c.pose.y])
        });
        let Some(p) = p else { continue };
        let (x, y) = px(p[0], p[1]);
        let _ = writeln!(
            s,
            r##"<circle cx="{x:.1}" cy="{y:.1}" r="9" fill="#ffffff" stroke="#1f4e9e" stroke-width="2"><title>{}</title></circle>"##,
            xml(track)
        );
        let _ = writeln!(
            s,
            r##"<text x="{x:.1}" y="{:.1}" font-family="sans-serif" font-size="11" text-anchor="middle" fill="#1f4e9e">{}</text>"##,
            y + 4.0,
            k + 1
        );
    }
    if let Some(f) = st.found {
        let (x, y) = px(f[0], f[1]);
        let _ = writeln!(
            s,
            r##"<circle cx="{x:.1}" cy="{y:.1}" r="14" fill="none" stroke="#2ca02c" stroke-width="4"><title>target found</title></circle>"##
        );
    }
    if !st.title.is_empty() {
        let _ = writeln!(
            s,
            r##"<text x="8" y="20" font-family="sans-serif" font-size="16" fill="#000000">{} - {}</text>"##,
            xml(&st.title),
            xml(&st.outcome)
        );
    }
    s.push_str("</svg>\n");
    s
}

/// Explores `sim` (as the search did, with its seed) and draws it with the trace.
pub fn explore_and_render(mut sim: Simulator, trace: Option<&[Event]>) -> String {
    sim.explore();
    let seg = segment_robot(&sim);
    render_svg(&sim, &seg, trace)
}

/// The seed of the simulator that explored for a trace (its `explored` event), if any.
pub fn trace_seed(trace: &[Event]) -> Option<u64> {
    trace.iter().find_map(|e| match e {
        Event::Explored { seed, .. } => Some(*seed),
        _ => None,
    })
}

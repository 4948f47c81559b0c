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
use godhs_sim::{map_layers, to_px, xml, SCALE};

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

/// What a picture shows beside the map and the trace.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RenderOptions {
    /// Label every recognised carrier with the detector's label.
    pub carrier_labels: bool,
}

/// Height of the title strip above the map in a picture of [`render_svg`], pixels (the map is
/// drawn below it).
pub const RENDER_HEADER_PX: f64 = 28.0;
const HEADER_PX: f64 = RENDER_HEADER_PX;
/// Font size of room labels, pixels, and the smallest it shrinks to in a small room.
const ROOM_FONT_PX: f64 = 13.0;
const ROOM_FONT_MIN_PX: f64 = 9.0;
/// Width of a character as a share of the font size (sans-serif, on average).
const CHAR_WIDTH: f64 = 0.62;

fn text_width(t: &str, font_px: f64) -> f64 {
    t.chars().count() as f64 * CHAR_WIDTH * font_px
}

/// A label's box in picture pixels: left, top, right, bottom.
type Bbox = [f64; 4];

fn overlaps(a: &Bbox, b: &Bbox) -> bool {
    a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
}

/// The lines and font size that fit `width` pixels: the whole on one line; else the room and
/// its true type on two; else smaller; else shortened with an ellipsis.
fn fit_label(lines: &[String], width: f64) -> (Vec<String>, f64) {
    let one = lines.join(" ");
    if text_width(&one, ROOM_FONT_PX) <= width {
        return (vec![one], ROOM_FONT_PX);
    }
    let widest = |fs: f64| lines.iter().map(|l| text_width(l, fs)).fold(0.0, f64::max);
    let mut fs = ROOM_FONT_PX;
    while fs > ROOM_FONT_MIN_PX && widest(fs) > width {
        fs -= 1.0;
    }
    let max_chars = ((width / (CHAR_WIDTH * fs)).floor() as usize).max(4);
    let out = lines
        .iter()
        .map(|l| {
            if l.chars().count() <= max_chars {
                l.clone()
            } else {
                let mut t: String = l.chars().take(max_chars.saturating_sub(1)).collect();
                t.push('\u{2026}');
                t
            }
        })
        .collect();
    (out, fs)
}

/// Places `lines` centred near `at` inside `room` (pixels), away from the boxes in `placed`
/// where it can; writes the text with a white halo and records its box.
fn place_label(
    s: &mut String,
    lines: &[String],
    font_px: f64,
    at: (f64, f64),
    room: Bbox,
    placed: &mut Vec<Bbox>,
    color: &str,
) {
    let lh = font_px * 1.2;
    let w = lines.iter().map(|l| text_width(l, font_px)).fold(0.0, f64::max);
    let h = lh * lines.len() as f64;
    let clamp = |v: f64, lo: f64, hi: f64| if lo > hi { (lo + hi) / 2.0 } else { v.clamp(lo, hi) };
    let cx = clamp(at.0, room[0] + w / 2.0, room[2] - w / 2.0);
    let top0 = clamp(at.1 - h / 2.0, room[1], room[3] - h);
    let mut best = None;
    for k in 0..9 {
        let step = lh * ((k + 1) / 2) as f64 * if k % 2 == 1 { 1.0 } else { -1.0 };
        let top = if k == 0 { top0 } else { clamp(top0 + step, room[1], room[3] - h) };
        let b = [cx - w / 2.0, top, cx + w / 2.0, top + h];
        if !placed.iter().any(|p| overlaps(p, &b)) {
            best = Some(b);
            break;
        }
    }
    let b = best.unwrap_or([cx - w / 2.0, top0, cx + w / 2.0, top0 + h]);
    placed.push(b);
    let _ = write!(
        s,
        r##"<text x="{cx:.1}" y="{:.1}" font-family="sans-serif" font-size="{font_px:.0}" text-anchor="middle" fill="{color}" stroke="#ffffff" stroke-width="3" stroke-opacity="0.85" paint-order="stroke">"##,
        b[1] + font_px
    );
    for (k, l) in lines.iter().enumerate() {
        let _ = write!(
            s,
            r#"<tspan x="{cx:.1}" dy="{:.1}">{}</tspan>"#,
            if k == 0 { 0.0 } else { lh },
            xml(l)
        );
    }
    s.push_str("</text>\n");
}

/// Each segmented room's bounding box in picture pixels.
fn room_boxes(sim: &Simulator, seg: &Segmentation) -> BTreeMap<usize, Bbox> {
    let g = seg.geometry;
    let px = to_px(sim);
    let mut out: BTreeMap<usize, Bbox> = BTreeMap::new();
    for (idx, &l) in seg.labels.iter().enumerate() {
        if l == u32::MAX {
            continue;
        }
        let c = g.cell(idx);
        let lo = (g.x0 + c.0 as f64 * g.resolution_m, g.y0 + c.1 as f64 * g.resolution_m);
        let (x0, y1) = px(lo.0, lo.1);
        let (x1, y0) = px(lo.0 + g.resolution_m, lo.1 + g.resolution_m);
        let b = out.entry(l as usize).or_insert([x0, y0, x1, y1]);
        *b = [b[0].min(x0), b[1].min(y0), b[2].max(x1), b[3].max(y1)];
    }
    out
}

/// The legend under the map, flowing into rows of `width` pixels, ending with a scale bar; its
/// height.
fn legend(s: &mut String, top: f64, width: f64, carrier_labels: bool) -> f64 {
    let items: Vec<(&str, &str)> = vec![
        ("route", "search route"),
        ("explore", "exploration route"),
        ("view", "view: chassis pose, camera"),
        ("order", "carriers searched, in order"),
        ("found", "target found"),
        ("carrier", if carrier_labels { "carrier (label)" } else { "carrier recognised" }),
        ("door", "door"),
        ("truth", "true room (dashed)"),
        ("room", "room found: inferred type (true type)"),
        ("scale", "1 m"),
    ];
    let (row_h, pad) = (20.0, 8.0);
    let (mut x, mut y) = (pad, top + pad);
    for (kind, words) in items {
        let sym_w = if kind == "scale" { SCALE } else { 22.0 };
        let w = sym_w + 6.0 + text_width(words, 11.0) + 16.0;
        if x + w > width && x > pad {
            x = pad;
            y += row_h;
        }
        let cy = y + 7.0;
        let sym = match kind {
            "route" => format!(
                r##"<line x1="{x:.1}" y1="{cy:.1}" x2="{:.1}" y2="{cy:.1}" stroke="#d62728" stroke-width="2.5"/>"##,
                x + 20.0
            ),
            "explore" => format!(
                r##"<line x1="{x:.1}" y1="{cy:.1}" x2="{:.1}" y2="{cy:.1}" stroke="#999999" stroke-width="1"/>"##,
                x + 20.0
            ),
            "view" => format!(
                r##"<polygon points="{:.1},{cy:.1} {:.1},{:.1} {:.1},{:.1}" fill="#1f77b4"/><line x1="{:.1}" y1="{cy:.1}" x2="{:.1}" y2="{cy:.1}" stroke="#ff7f0e" stroke-width="0.8"/><circle cx="{:.1}" cy="{cy:.1}" r="2.5" fill="#ff7f0e"/>"##,
                x + 10.0,
                x,
                cy - 5.0,
                x,
                cy + 5.0,
                x + 10.0,
                x + 19.0,
                x + 19.0
            ),
            "order" => format!(
                r##"<circle cx="{:.1}" cy="{cy:.1}" r="7" fill="#ffffff" stroke="#1f4e9e" stroke-width="2"/><text x="{:.1}" y="{:.1}" font-family="sans-serif" font-size="9" text-anchor="middle" fill="#1f4e9e">1</text>"##,
                x + 10.0,
                x + 10.0,
                cy + 3.0
            ),
            "found" => format!(
                r##"<circle cx="{:.1}" cy="{cy:.1}" r="7" fill="none" stroke="#2ca02c" stroke-width="3"/>"##,
                x + 10.0
            ),
            "carrier" => {
                format!(r##"<circle cx="{:.1}" cy="{cy:.1}" r="3" fill="#1f4e9e"/>"##, x + 10.0)
            }
            "door" => format!(
                r##"<line x1="{x:.1}" y1="{cy:.1}" x2="{:.1}" y2="{cy:.1}" stroke="#2ca02c" stroke-width="5" stroke-opacity="0.8"/>"##,
                x + 20.0
            ),
            "truth" => format!(
                r##"<rect x="{x:.1}" y="{:.1}" width="20" height="12" fill="none" stroke="#555555" stroke-dasharray="4 3"/>"##,
                cy - 6.0
            ),
            "room" => format!(
                r##"<rect x="{x:.1}" y="{:.1}" width="20" height="12" fill="#8dd3c7"/>"##,
                cy - 6.0
            ),
            _ => format!(
                r##"<path d="M{x:.1},{:.1} V{:.1} H{:.1} V{:.1}" fill="none" stroke="#000000" stroke-width="1.5"/>"##,
                cy - 4.0,
                cy + 3.0,
                x + SCALE,
                cy - 4.0
            ),
        };
        s.push_str(&sym);
        let _ = writeln!(
            s,
            r##"<text x="{:.1}" y="{:.1}" font-family="sans-serif" font-size="11" fill="#222222">{}</text>"##,
            x + sym_w + 6.0,
            cy + 4.0,
            xml(words)
        );
        x += w;
    }
    y + row_h + pad - top
}

/// Draws an explored simulator, its segmentation and (optionally) a search trace over it.
pub fn render_svg(sim: &Simulator, seg: &Segmentation, trace: Option<&[Event]>) -> String {
    render_svg_with(sim, seg, trace, RenderOptions::default())
}

/// [`render_svg`] with options: a title strip above the map (target, strategy, reasoner, seed,
/// outcome), room labels placed inside their rooms without overlap (wrapped, shrunk or
/// shortened where a room is small), carrier labels on request, and a legend with a scale bar
/// under the map.
pub fn render_svg_with(
    sim: &Simulator,
    seg: &Segmentation,
    trace: Option<&[Event]>,
    opts: RenderOptions,
) -> String {
    let st = trace.map(story).unwrap_or_default();
    let labels: Vec<Vec<String>> = seg
        .rooms
        .iter()
        .map(|r| {
            let truth = true_type(sim, r.centroid).unwrap_or_else(|| "?".into());
            let first = match st.inferred.get(&r.id) {
                Some(t) => format!("room {}: {t}", r.id),
                None => format!("room {}", r.id),
            };
            vec![first, format!("(true: {truth})")]
        })
        .collect();
    let none = vec![String::new(); seg.rooms.len()];
    let inner = map_layers(sim, Some(seg), false, Some(&none));
    let g = sim.map().geometry;
    let (w, h) =
        (g.width as f64 * g.resolution_m * SCALE, g.height as f64 * g.resolution_m * SCALE);
    // The map, one picture in an outer one that adds the title above and the legend below.
    let mut s = inner.replacen("<svg ", &format!(r#"<svg x="0" y="{HEADER_PX:.0}" "#), 1);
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
    // Labels last, over everything: rooms, then carriers, each kept clear of the others.
    let mut placed: Vec<Bbox> = Vec::new();
    let boxes = room_boxes(sim, seg);
    for (r, lines) in seg.rooms.iter().zip(&labels) {
        let Some(b) = boxes.get(&r.id).copied() else { continue };
        let inset = [b[0] + 6.0, b[1] + 4.0, b[2] - 6.0, b[3] - 4.0];
        let (lines, fs) = fit_label(lines, (inset[2] - inset[0]).max(20.0));
        let at = px(r.centroid[0], r.centroid[1]);
        place_label(&mut s, &lines, fs, at, inset, &mut placed, "#000000");
    }
    if opts.carrier_labels {
        for c in sim.seen_carriers() {
            let (x, y) = px(c.position[0], c.position[1]);
            let area = [0.0, 0.0, w, h];
            let label = [c.label.clone()];
            place_label(&mut s, &label, 9.0, (x, y + 10.0), area, &mut placed, "#1f4e9e");
        }
    }
    s.push_str("</svg>\n");
    let mut legend_svg = String::new();
    let legend_h = legend(&mut legend_svg, HEADER_PX + h, w, opts.carrier_labels);
    let total_h = HEADER_PX + h + legend_h;
    let title = if st.title.is_empty() {
        "explored map".to_owned()
    } else {
        format!("{} - {}", st.title, st.outcome)
    };
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{total_h:.0}" viewBox="0 0 {w:.1} {total_h:.1}">"#
    );
    let _ = writeln!(out, r##"<rect width="100%" height="100%" fill="#ffffff"/>"##);
    let _ = writeln!(
        out,
        r##"<text x="8" y="19" font-family="sans-serif" font-size="15" fill="#000000">{}</text>"##,
        xml(&title)
    );
    out.push_str(&s);
    out.push_str(&legend_svg);
    out.push_str("</svg>\n");
    out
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_label_too_wide_for_its_room_is_wrapped_shrunk_or_shortened_to_fit() {
        let lines = vec!["room 12: living room".to_owned(), "(true: living room)".to_owned()];
        let (one, fs) = fit_label(&lines, 1000.0);
        assert_eq!((one.len(), fs), (1, ROOM_FONT_PX), "a wide room takes one line");
        for width in [150.0, 110.0, 60.0, 30.0] {
            let (out, fs) = fit_label(&lines, width);
            assert!(fs >= ROOM_FONT_MIN_PX);
            for l in &out {
                let fits = text_width(l, fs) <= width || l.chars().count() <= 4;
                assert!(fits, "{l:?} at {fs} px is wider than {width}");
            }
        }
        let (short, _) = fit_label(&lines, 40.0);
        assert!(short[0].ends_with('\u{2026}'), "{short:?}");
    }

    #[test]
    fn labels_placed_at_one_point_do_not_overlap_and_stay_in_their_room() {
        let room = [0.0, 0.0, 400.0, 300.0];
        let mut placed = Vec::new();
        let mut s = String::new();
        for k in 0..5 {
            let lines = vec![format!("room {k}: kitchen")];
            place_label(&mut s, &lines, 13.0, (200.0, 150.0), room, &mut placed, "#000000");
        }
        for (i, a) in placed.iter().enumerate() {
            assert!(a[0] >= room[0] && a[1] >= room[1] && a[2] <= room[2] && a[3] <= room[3]);
            for b in &placed[i + 1..] {
                assert!(!overlaps(a, b), "{a:?} overlaps {b:?}");
            }
        }
        assert_eq!(s.matches("<text").count(), 5);
    }
}

//! Top-down SVG drawings of the simulator's map: known free and occupied cells, the true walls,
//! the rooms found (one colour each, with their ids), the carriers seen and the route driven.
//! Output is deterministic text (fixed precision, fixed order).

use std::fmt::Write as _;

use crate::maps::CellState;
use crate::sim::Simulator;
use crate::world::wall_pieces;
use godhs_robot::Segmentation;

const PALETTE: [&str; 10] = [
    "#8dd3c7", "#ffffb3", "#bebada", "#fb8072", "#80b1d3", "#fdb462", "#b3de69", "#fccde5",
    "#d9d9d9", "#bc80bd",
];

/// Pixels per metre.
pub const SCALE: f64 = 40.0;

/// Draws the map, the segmentation (if any) and the route.
pub fn map_svg(sim: &Simulator, seg: Option<&Segmentation>) -> String {
    let mut s = map_layers(sim, seg, true, None);
    s.push_str("</svg>\n");
    s
}

/// Map coordinates (metres) to picture coordinates (pixels) for a simulator's map.
pub fn to_px(sim: &Simulator) -> impl Fn(f64, f64) -> (f64, f64) {
    let g = sim.map().geometry;
    let h = g.height as f64 * g.resolution_m * SCALE;
    move |x, y| ((x - g.x0) * SCALE, h - (y - g.y0) * SCALE)
}

/// The opening tag and the map layers of [`map_svg`], left open for more layers: the route
/// when `trail`, and room labels from `room_names` (by segmented room) instead of `room N`
/// (an empty name draws no label: the caller places its own).
pub fn map_layers(
    sim: &Simulator,
    seg: Option<&Segmentation>,
    trail: bool,
    room_names: Option<&[String]>,
) -> String {
    let g = sim.map().geometry;
    let (w, h) =
        (g.width as f64 * g.resolution_m * SCALE, g.height as f64 * g.resolution_m * SCALE);
    let px = |x: f64| (x - g.x0) * SCALE;
    let py = |y: f64| h - (y - g.y0) * SCALE;
    let cell = g.resolution_m * SCALE;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.1} {h:.1}">"#
    );
    let _ = writeln!(s, r##"<rect width="100%" height="100%" fill="#f4f4f4"/>"##);
    let states = sim.map().states();
    // Rows of runs to keep the file small.
    for j in 0..g.height {
        let mut i = 0;
        while i < g.width {
            let idx = j * g.width + i;
            let st = states[idx];
            let room = seg.map(|s| s.labels[idx]).unwrap_or(u32::MAX);
            let key = (st, room);
            let mut k = i + 1;
            while k < g.width
                && (
                    states[j * g.width + k],
                    seg.map(|s| s.labels[j * g.width + k]).unwrap_or(u32::MAX),
                ) == key
            {
                k += 1;
            }
            let fill = match (st, room) {
                (CellState::Occupied, _) => Some("#333333".to_owned()),
                (_, r) if r != u32::MAX => Some(PALETTE[r as usize % PALETTE.len()].to_owned()),
                (CellState::Free, _) => Some("#ffffff".to_owned()),
                (CellState::Unknown, _) => None,
            };
            if let Some(fill) = fill {
                let x = g.x0 + i as f64 * g.resolution_m;
                let y = g.y0 + (j + 1) as f64 * g.resolution_m;
                let _ = writeln!(
                    s,
                    r#"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{cell:.1}" fill="{fill}"/>"#,
                    px(x),
                    py(y),
                    (k - i) as f64 * cell
                );
            }
            i = k;
        }
    }
    for p in wall_pieces(sim.scene()) {
        let _ = writeln!(
            s,
            r##"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#000000" stroke-width="2"/>"##,
            px(p.a.x),
            py(p.a.y),
            px(p.b.x),
            py(p.b.y)
        );
    }
    for c in sim.seen_carriers() {
        let _ = writeln!(
            s,
            r##"<circle cx="{:.1}" cy="{:.1}" r="3" fill="#1f4e9e"><title>{}</title></circle>"##,
            px(c.position[0]),
            py(c.position[1]),
            xml(&c.label)
        );
    }
    let route = sim.trail();
    if trail && route.len() > 1 {
        let pts: Vec<String> =
            route.iter().map(|p| format!("{:.1},{:.1}", px(p.x), py(p.y))).collect();
        let _ = writeln!(
            s,
            r##"<polyline points="{}" fill="none" stroke="#d62728" stroke-width="1.5"/>"##,
            pts.join(" ")
        );
    }
    if let Some(seg) = seg {
        for r in &seg.rooms {
            let name = room_names
                .and_then(|n| n.get(r.id))
                .map_or_else(|| format!("room {}", r.id), |n| xml(n));
            if name.is_empty() {
                continue;
            }
            let _ = writeln!(
                s,
                r#"<text x="{:.1}" y="{:.1}" font-family="sans-serif" font-size="14">{name}</text>"#,
                px(r.centroid[0]),
                py(r.centroid[1]),
            );
        }
    }
    s
}

/// Escapes text for SVG.
pub fn xml(t: &str) -> String {
    t.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

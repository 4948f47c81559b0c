//! `report.html`: one self-contained page (no scripts, no external files) with the summary's
//! tables, a bar chart of OSR per strategy with its 95% interval, a histogram of how many rooms
//! each strategy searched, and pictures of chosen episodes (per strategy the best, the median
//! and the worst by OSR), drawn by [`godhs_search::render`].

use std::fmt::Write as _;

use godhs_reason::Reasoner;
use godhs_robot::segment_robot;
use godhs_scene::AssetDatabase;
use godhs_search::{search_explored, SearchConfig, Strategy};
use godhs_sim::xml;
use rayon::prelude::*;

use crate::render::render_svg;
use crate::search::Record;
use crate::simulated::explore_in_simulator;
use crate::summary::{ci, Group, NoiseRow, Summary};

const COLOURS: [&str; 6] = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b"];

/// A picture of one episode for the report.
#[derive(Debug, Clone)]
pub struct Picture {
    /// The strategy.
    pub strategy: Strategy,
    /// `best`, `median` or `worst`.
    pub which: &'static str,
    /// A caption (house, target, OSR, outcome).
    pub caption: String,
    /// The SVG document.
    pub svg: String,
}

/// The episodes to draw for a strategy: the best, the median and the worst by OSR (ties broken
/// by episode number), among those that ran.
pub fn choose_episodes(records: &[Record], strategy: Strategy) -> Vec<(&'static str, &Record)> {
    let mut v: Vec<&Record> = records
        .iter()
        // A picture searches again with the perfect detector: only such episodes are drawn.
        .filter(|r| r.strategy == strategy && r.ok() && r.metrics.is_some() && r.noise == "none")
        .collect();
    if v.is_empty() {
        return Vec::new();
    }
    v.sort_by(|a, b| {
        let (x, y) =
            (a.metrics.as_ref().map_or(1.0, |m| m.osr), b.metrics.as_ref().map_or(1.0, |m| m.osr));
        x.total_cmp(&y).then(a.episode.episode.cmp(&b.episode.episode))
    });
    let mut out = vec![("best", v[0]), ("median", v[v.len() / 2]), ("worst", v[v.len() - 1])];
    out.dedup_by(|a, b| std::ptr::eq(a.1, b.1));
    out
}

/// A horizontal bar chart of OSR per strategy with interval whiskers.
pub fn osr_chart(g: &Group) -> String {
    let rows: Vec<_> = g.rows.iter().filter(|r| r.episodes > 0).collect();
    let (w, bar, left) = (560.0, 26.0, 90.0);
    let h = 30.0 + rows.len() as f64 * (bar + 10.0);
    let x = |v: f64| left + v / 100.0 * (w - left - 20.0);
    let mut s = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.0} {h:.0}">"#
    );
    for t in [0.0, 25.0, 50.0, 75.0, 100.0] {
        let _ = write!(
            s,
            r##"<line x1="{0:.1}" y1="10" x2="{0:.1}" y2="{1:.1}" stroke="#dddddd"/><text x="{0:.1}" y="{2:.1}" font-size="10" text-anchor="middle" font-family="sans-serif">{3:.0}%</text>"##,
            x(t),
            h - 18.0,
            h - 5.0,
            t
        );
    }
    for (k, r) in rows.iter().enumerate() {
        let y = 10.0 + k as f64 * (bar + 10.0);
        let c = COLOURS[k % COLOURS.len()];
        let _ = write!(
            s,
            r##"<text x="{:.1}" y="{:.1}" font-size="12" text-anchor="end" font-family="sans-serif">{}</text><rect x="{left:.1}" y="{y:.1}" width="{:.1}" height="{bar:.1}" fill="{c}"/><line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#000000" stroke-width="1.5"/><text x="{:.1}" y="{:.1}" font-size="11" font-family="sans-serif">{:.1}%</text>"##,
            left - 6.0,
            y + bar * 0.65,
            r.strategy.as_str(),
            (x(r.osr.mean) - left).max(0.0),
            x(r.osr.lo),
            y + bar / 2.0,
            x(r.osr.hi),
            y + bar / 2.0,
            x(r.osr.hi) + 4.0,
            y + bar * 0.65,
            r.osr.mean
        );
    }
    s.push_str("</svg>");
    s
}

/// Grouped bars: the share of each strategy's episodes that searched 0, 1, 2, ... rooms.
pub fn rooms_histogram(g: &Group) -> String {
    let rows: Vec<_> = g.rows.iter().filter(|r| r.episodes > 0).collect();
    let bins = rows.iter().map(|r| r.rooms_searched.len()).max().unwrap_or(1).max(1);
    let (w, h, left, bottom) = (640.0, 220.0, 40.0, 40.0);
    let bw = (w - left - 10.0) / bins as f64;
    let sub = bw * 0.8 / rows.len().max(1) as f64;
    let y = |share: f64| (h - bottom) - share * (h - bottom - 10.0);
    let mut s = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.0} {h:.0}">"#
    );
    for t in [0.0, 0.5, 1.0] {
        let _ = write!(
            s,
            r##"<line x1="{left:.1}" y1="{0:.1}" x2="{1:.1}" y2="{0:.1}" stroke="#dddddd"/><text x="{2:.1}" y="{3:.1}" font-size="10" text-anchor="end" font-family="sans-serif">{4:.0}%</text>"##,
            y(t),
            w - 10.0,
            left - 4.0,
            y(t) + 3.0,
            t * 100.0
        );
    }
    for b in 0..bins {
        let x0 = left + b as f64 * bw;
        let _ = write!(
            s,
            r##"<text x="{:.1}" y="{:.1}" font-size="11" text-anchor="middle" font-family="sans-serif">{b}</text>"##,
            x0 + bw / 2.0,
            h - bottom + 14.0
        );
        for (k, r) in rows.iter().enumerate() {
            let n = r.rooms_searched.get(b).copied().unwrap_or(0);
            let share = n as f64 / r.episodes.max(1) as f64;
            let _ = write!(
                s,
                r##"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="{}"><title>{}: {n} episodes</title></rect>"##,
                x0 + bw * 0.1 + k as f64 * sub,
                y(share),
                sub,
                (h - bottom) - y(share),
                COLOURS[k % COLOURS.len()],
                r.strategy.as_str()
            );
        }
    }
    let _ = write!(
        s,
        r##"<text x="{:.1}" y="{:.1}" font-size="11" text-anchor="middle" font-family="sans-serif">rooms searched</text>"##,
        left + (w - left) / 2.0,
        h - 8.0
    );
    for (k, r) in rows.iter().enumerate() {
        let _ = write!(
            s,
            r##"<rect x="{:.1}" y="8" width="10" height="10" fill="{}"/><text x="{:.1}" y="17" font-size="11" font-family="sans-serif">{}</text>"##,
            left + 10.0 + k as f64 * 95.0,
            COLOURS[k % COLOURS.len()],
            left + 24.0 + k as f64 * 95.0,
            r.strategy.as_str()
        );
    }
    s.push_str("</svg>");
    s
}

fn table(o: &mut String, g: &Group, s: &Summary) {
    let ci = |e: &crate::stats::Estimate, d: usize| {
        format!("{:.d$} <small>[{:.d$}, {:.d$}]</small>", e.mean, e.lo, e.hi, d = d)
    };
    let _ = write!(
        o,
        "<table><tr><th>Method</th><th>episodes</th><th>failed</th><th>R_r (%)</th><th>R_c (%)</th><th>R_i (%)</th><th>OSR (%)</th><th>success (%)</th><th>SPL</th><th>path (m)</th><th>time (s)</th><th>calls</th></tr>"
    );
    for r in &g.rows {
        let _ = write!(
            o,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td><b>{}</b></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            r.strategy.as_str(),
            r.episodes,
            r.failed,
            ci(&r.r_r, 2),
            ci(&r.r_c, 2),
            ci(&r.r_i, 2),
            ci(&r.osr, 2),
            ci(&r.success, 1),
            ci(&r.spl, 3),
            ci(&r.path_m, 1),
            ci(&r.time_s, 1),
            ci(&r.calls, 1)
        );
    }
    for (name, v) in &s.paper {
        let _ = write!(
            o,
            "<tr class=\"paper\"><td>paper: {}</td><td>81 runs, one flat</td><td></td><td>{:.2}</td><td>{:.2}</td><td>{:.2}</td><td>{:.2}</td><td colspan=\"5\"></td></tr>",
            xml(name),
            v[0],
            v[1],
            v[2],
            v[3]
        );
    }
    o.push_str("</table>");
}

/// A line chart of one figure of the robustness sweep against the detector preset, one line per
/// strategy, with interval whiskers (`which`: `success` or `osr`, percent).
pub fn noise_chart(rows: &[NoiseRow], which: &str) -> String {
    let mut levels: Vec<&str> = Vec::new();
    let mut strategies: Vec<Strategy> = Vec::new();
    for r in rows {
        if !levels.contains(&r.noise.as_str()) {
            levels.push(&r.noise);
        }
        if !strategies.contains(&r.strategy) {
            strategies.push(r.strategy);
        }
    }
    let (w, h, left, top, bottom) = (520.0, 300.0, 50.0, 20.0, 50.0);
    let value = |r: &NoiseRow| if which == "success" { r.success } else { r.osr };
    let (lo, hi) = if which == "success" {
        let min = rows.iter().map(|r| value(r).lo).fold(100.0f64, f64::min);
        ((min / 10.0).floor() * 10.0, 100.0)
    } else {
        let max = rows.iter().map(|r| value(r).hi).fold(0.0f64, f64::max);
        (0.0, ((max / 10.0).ceil() * 10.0).max(10.0))
    };
    let x =
        |i: usize| left + 30.0 + i as f64 * (w - left - 60.0) / (levels.len().max(2) - 1) as f64;
    let y = |v: f64| top + (hi - v) / (hi - lo).max(1e-9) * (h - top - bottom);
    let mut s = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.0} {h:.0}">"#
    );
    for k in 0..=5 {
        let v = lo + (hi - lo) * k as f64 / 5.0;
        let _ = write!(
            s,
            r##"<line x1="{left}" y1="{y:.1}" x2="{x2}" y2="{y:.1}" stroke="#eee"/><text x="{tx}" y="{ty:.1}" font-size="11" text-anchor="end">{v:.0}</text>"##,
            y = y(v),
            x2 = w - 10.0,
            tx = left - 4.0,
            ty = y(v) + 4.0
        );
    }
    for (i, l) in levels.iter().enumerate() {
        let _ = write!(
            s,
            r#"<text x="{:.1}" y="{:.1}" font-size="12" text-anchor="middle">{}</text>"#,
            x(i),
            h - bottom + 18.0,
            xml(l)
        );
    }
    for (k, st) in strategies.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        let pts: Vec<(usize, crate::stats::Estimate)> = levels
            .iter()
            .enumerate()
            .filter_map(|(i, l)| {
                rows.iter().find(|r| r.noise == *l && r.strategy == *st).map(|r| (i, value(r)))
            })
            .collect();
        let line: Vec<String> =
            pts.iter().map(|(i, e)| format!("{:.1},{:.1}", x(*i), y(e.mean))).collect();
        let _ = write!(
            s,
            r#"<polyline points="{}" fill="none" stroke="{colour}" stroke-width="2"/>"#,
            line.join(" ")
        );
        for (i, e) in &pts {
            let _ = write!(
                s,
                r#"<line x1="{x:.1}" y1="{a:.1}" x2="{x:.1}" y2="{b:.1}" stroke="{colour}"/><circle cx="{x:.1}" cy="{c:.1}" r="3" fill="{colour}"/>"#,
                x = x(*i),
                a = y(e.lo),
                b = y(e.hi),
                c = y(e.mean)
            );
        }
        let _ = write!(
            s,
            r#"<text x="{:.1}" y="{:.1}" font-size="11" fill="{colour}">{}</text>"#,
            left + (k % 3) as f64 * 150.0,
            h - 22.0 + (k / 3) as f64 * 14.0,
            st.as_str()
        );
    }
    s.push_str("</svg>");
    s
}

/// The whole page.
pub fn report_html(s: &Summary, pictures: &[Picture]) -> String {
    let p = &s.provenance;
    let mut o = String::from(
        "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>godhs search benchmark</title><style>body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em}table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:4px 8px;text-align:right}td:first-child{text-align:left}tr.paper{color:#666;font-style:italic}figure{display:inline-block;margin:0.5em;vertical-align:top;max-width:560px}figure svg{max-width:100%;height:auto;border:1px solid #ddd}.met{color:#2ca02c}.missed{color:#d62728}</style></head><body>",
    );
    let _ = write!(
        o,
        "<h1>Search benchmark (Table I)</h1><p>{} houses, {} episodes ({} targets per house); reasoner <code>{}</code> (cache {}); seed {}; git {}; {}; wall time {:.1} s. Rates in percent, lower is better; each figure is a mean over episodes with its 95% bootstrap interval, houses resampled with their episodes; a failed episode counts as not found in the rates, and path, time and calls are over the episodes every strategy completed. The paper's rows are its published Table I (one flat, Isaac Sim), shown for reference.</p>",
        s.houses,
        s.episodes,
        p.targets_per_house,
        xml(&p.reasoner),
        xml(&p.cache),
        p.seed,
        xml(&p.revision()),
        xml(&p.cpu),
        s.wall_s
    );
    if !s.checks.is_empty() {
        o.push_str("<ul>");
        for (what, ok) in &s.checks {
            let _ = write!(
                o,
                "<li class=\"{}\">[{}] {}</li>",
                if *ok { "met" } else { "missed" },
                if *ok { "met" } else { "MISSED" },
                xml(what)
            );
        }
        o.push_str("</ul>");
    }
    for g in &s.groups {
        let _ = write!(o, "<h2>{} ({} houses)</h2>", xml(&g.name), g.houses);
        table(&mut o, g, s);
        let _ = write!(o, "<h3>OSR per strategy, with 95% interval</h3>{}", osr_chart(g));
        let _ = write!(o, "<h3>Rooms searched per episode</h3>{}", rooms_histogram(g));
    }
    if !s.robustness.is_empty() {
        o.push_str("<h2>Robustness: the same episodes under each detector preset</h2><p>Success (a false find is not one) and OSR against the detector preset (docs/noise.md), per strategy, with 95% house-clustered intervals; the tables above are under the first preset.</p><table><tr><th>Detector</th><th>Method</th><th>episodes</th><th>success (%)</th><th>false finds (%)</th><th>OSR (%)</th><th>search time (s)</th><th>views</th><th>confirming</th><th>looks again</th></tr>");
        for r in &s.robustness {
            let _ = write!(
                o,
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.1}</td><td>{:.2}</td></tr>",
                xml(&r.noise),
                r.strategy.as_str(),
                r.episodes,
                ci(&r.success, 1),
                ci(&r.false_finds, 1),
                ci(&r.osr, 2),
                ci(&r.time_s, 1),
                ci(&r.views, 1),
                r.confirm_views,
                r.relooks
            );
        }
        o.push_str("</table>");
        let _ = write!(
            o,
            "<figure>{}<figcaption>Success (%) against the detector preset</figcaption></figure><figure>{}<figcaption>OSR (%) against the detector preset</figcaption></figure>",
            noise_chart(&s.robustness, "success"),
            noise_chart(&s.robustness, "osr")
        );
    }
    if !pictures.is_empty() {
        o.push_str("<h2>Chosen episodes</h2><p>Per strategy the best, median and worst episode by OSR. Red: the search route; grey: exploration; blue triangles: chassis poses; orange dots: camera (EE) positions; numbered rings: carriers in the order searched; green ring: where the target was found; dashed: true rooms; room labels give the inferred type and the true type.</p>");
        for pic in pictures {
            let _ = write!(
                o,
                "<figure>{}<figcaption><b>{} ({})</b>: {}</figcaption></figure>",
                pic.svg.trim_start_matches("<?xml version=\"1.0\"?>"),
                pic.strategy.as_str(),
                pic.which,
                xml(&pic.caption)
            );
        }
    }
    let _ = write!(o, "<h2>Failed episodes: {}</h2><ul>", s.failed.len());
    for f in s.failed.iter().take(100) {
        let _ = write!(
            o,
            "<li>{} {} ({}): {}</li>",
            xml(&f.house),
            xml(&f.target),
            f.strategy.as_str(),
            xml(&f.reason)
        );
    }
    o.push_str("</ul></body></html>\n");
    o
}

/// Pictures of the episodes [`choose_episodes`] picks for each strategy: each searched again from its
/// explored map (house, target and seeds from its record) and drawn from its trace, houses in
/// parallel. An episode whose house no longer loads or explores is left out.
pub fn report_pictures(
    records: &[Record],
    strategies: &[Strategy],
    db: Option<&AssetDatabase>,
    reasoner: &dyn Reasoner,
    base: &SearchConfig,
) -> Vec<Picture> {
    let chosen: Vec<(Strategy, &'static str, &Record)> = strategies
        .iter()
        .flat_map(|s| choose_episodes(records, *s).into_iter().map(move |(w, r)| (*s, w, r)))
        .collect();
    chosen
        .par_iter()
        .filter_map(|(strategy, which, rec)| {
            let scene = rec.episode.house.load(db).ok()?;
            let explored = explore_in_simulator(scene, rec.episode.explore_seed).ok()?;
            let cfg = SearchConfig { strategy: *strategy, seed: rec.episode.seed, ..base.clone() };
            let report = search_explored(&explored, reasoner, &rec.episode.target, &cfg).ok()?;
            let seg = segment_robot(&explored.robot);
            let svg = render_svg(&explored.robot, &seg, Some(&report.trace));
            let m = &report.metrics;
            let caption = format!(
                "{} ({} rooms), target {}: OSR {:.1}%, {} rooms, {} carriers searched, {}",
                rec.episode.house.describe(),
                rec.episode.rooms,
                rec.episode.target,
                m.osr * 100.0,
                m.rooms[0],
                m.carriers[0],
                report.outcome.name()
            );
            Some(Picture { strategy: *strategy, which, caption, svg })
        })
        .collect()
}

//! The readable account of a search: what the reasoner said at each level and where the robot
//! looked, then the metrics, as a person would follow it (room -> carrier -> feature -> found).

use std::fmt::Write as _;

use crate::engine::SearchReport;
use crate::trace::Event;

fn list(v: &[String], max: usize) -> String {
    let mut s = v.iter().take(max).cloned().collect::<Vec<_>>().join(", ");
    if v.len() > max {
        let _ = write!(s, ", ... ({} more)", v.len() - max);
    }
    s
}

/// The account of `report`.
pub fn account(report: &SearchReport) -> String {
    let mut out = String::new();
    let mut feature_views: Option<(String, String, usize, bool)> = None;
    let flush = |out: &mut String, fv: &mut Option<(String, String, usize, bool)>| {
        if let Some((_, f, n, seen)) = fv.take() {
            let _ = writeln!(
                out,
                "            {f}: looked {n} time{}: {}",
                if n == 1 { "" } else { "s" },
                if seen { "target seen" } else { "not there" }
            );
        }
    };
    for ev in &report.trace {
        if !matches!(ev, Event::View { .. } | Event::Found { .. } | Event::Verify { .. }) {
            flush(&mut out, &mut feature_views);
        }
        match ev {
            Event::Start { target, strategy, reasoner, seed, .. } => {
                let _ = writeln!(
                    out,
                    "search for {target:?}: strategy {strategy}, reasoner {reasoner}, seed {seed}"
                );
            }
            Event::Explored { time_s, coverage, path_m, rooms, carriers, .. } => {
                let _ = writeln!(
                    out,
                    "explored {:.1}% of the free floor in {time_s:.1} s ({path_m:.1} m): {rooms} rooms, {carriers} carriers",
                    100.0 * coverage
                );
            }
            Event::Decision { t_s, record } => {
                let q = match record.query.as_str() {
                    "infer_room" => "InferRoom",
                    "sort_rooms" => "SortRooms",
                    "classify_carrier" => "ClassifyCarrier",
                    "sort_carriers" => "SortCarriers",
                    "reason_features" => "ReasonFeatures",
                    other => other,
                };
                let about = if record.about.is_empty() {
                    String::new()
                } else {
                    format!(" ({})", record.about)
                };
                let again = if record.reevaluation { " [re-evaluated]" } else { "" };
                let fb =
                    record.fallback.as_ref().map_or(String::new(), |f| format!(" [fallback: {f}]"));
                let indent = match record.query.as_str() {
                    "classify_carrier" | "sort_carriers" => "  ",
                    "reason_features" => "    ",
                    _ => "",
                };
                let _ = writeln!(
                    out,
                    "{t_s:7.1} s  {indent}{q}{about} -> {}{again}{fb}",
                    if record.answer.is_empty() {
                        "(none)".to_owned()
                    } else {
                        list(&record.answer, 8)
                    }
                );
            }
            Event::EnterRoom { t_s, room, room_type } => {
                let _ = writeln!(out, "{t_s:7.1} s  room {room} ({room_type})");
            }
            Event::Scan { t_s, carrier, label, points } => {
                let _ = writeln!(out, "{t_s:7.1} s    scan {carrier} ({label}): {points} points");
            }
            Event::Plan { t_s, carrier, feature, stops, views, coverage } => {
                let _ = writeln!(
                    out,
                    "{t_s:7.1} s      {carrier} {feature}: {stops} stop{}, {views} view{} planned, coverage {:.0}%",
                    if *stops == 1 { "" } else { "s" },
                    if *views == 1 { "" } else { "s" },
                    100.0 * coverage
                );
            }
            Event::Skip { t_s, carrier, feature, reason } => {
                let what = if feature.is_empty() {
                    carrier.clone()
                } else {
                    format!("{carrier} {feature}")
                };
                let _ = writeln!(out, "{t_s:7.1} s      skip {what}: {reason}");
            }
            Event::View { carrier, feature, target_seen, .. } => match &mut feature_views {
                Some((c, f, n, seen)) if c == carrier && f == feature => {
                    *n += 1;
                    *seen |= *target_seen;
                }
                _ => {
                    flush(&mut out, &mut feature_views);
                    feature_views = Some((carrier.clone(), feature.clone(), 1, *target_seen));
                }
            },
            Event::Found { t_s, label, position, carrier, feature, target } => {
                flush(&mut out, &mut feature_views);
                let of = target.as_ref().map(|t| format!(" (for {t})")).unwrap_or_default();
                let _ = writeln!(
                    out,
                    "{t_s:7.1} s  FOUND {label}{of} at ({:.2}, {:.2}, {:.2}) searching {carrier} {feature}",
                    position[0], position[1], position[2]
                );
            }
            Event::Verify { t_s, target, label, accepted } => {
                flush(&mut out, &mut feature_views);
                let said = if *accepted { "confirmed" } else { "REJECTED, the search goes on" };
                let _ = writeln!(
                    out,
                    "{t_s:7.1} s  verify-find: is the {label} seen the {target} asked for? {said}"
                );
            }
            Event::Unconfirmed { t_s, target, label, carrier, feature, .. } => {
                let _ = writeln!(
                    out,
                    "{t_s:7.1} s  a {label} (for {target}) was seen once in {carrier} {feature} and not again (its views looked at twice): not a find, the search goes on"
                );
            }
            Event::LookAgain { t_s, carrier, feature, miss } => {
                let _ = writeln!(
                    out,
                    "{t_s:7.1} s  looking again at {carrier} {feature}: the looks so far would have missed a target there with probability {miss:.2}"
                );
            }
            Event::ExhaustivePass { t_s, units } => {
                let _ = writeln!(out, "{t_s:7.1} s  the strategy's order is exhausted: searching the {units} carrier features left, nearest first");
            }
            Event::Belief { t_s, carrier, feature, p, cost_s, units, .. } => {
                let _ = writeln!(
                    out,
                    "{t_s:7.1} s    next: {carrier} {feature} (p {p:.3}, about {cost_s:.0} s, {units} units in play)"
                );
            }
            Event::Route { .. } | Event::End { .. } => {}
        }
    }
    flush(&mut out, &mut feature_views);
    let m = &report.metrics;
    match &report.outcome {
        crate::Outcome::RobotFault { reason } => {
            let _ = writeln!(out, "outcome: robot_fault: {reason}");
        }
        o => {
            let _ = writeln!(out, "outcome: {}", o.name());
        }
    }
    let _ = writeln!(
        out,
        "R_r {:.1}% ({}/{} rooms)  R_c {:.1}% ({}/{} carriers)  R_i {:.1}% ({}/{} carrier features)  OSR {:.1}%",
        100.0 * m.r_r, m.rooms[0], m.rooms[1], 100.0 * m.r_c, m.carriers[0], m.carriers[1],
        100.0 * m.r_i, m.units[0], m.units[1], 100.0 * m.osr
    );
    let _ = writeln!(
        out,
        "SPL {:.3}  base path {:.1} m  camera path {:.1} m  {} view{}",
        m.spl,
        m.base_path_m,
        m.ee_path_m,
        m.views,
        if m.views == 1 { "" } else { "s" }
    );
    let t = &m.time;
    let _ = writeln!(
        out,
        "search time {:.1} s: travel {:.1}, arm {:.1}, opening {:.1}, looking {:.1}, scanning {:.1}, reasoning {:.1}",
        t.total_s, t.travel_s, t.arm_s, t.opening_s, t.looking_s, t.scanning_s, t.reasoning_s
    );
    let _ = writeln!(
        out,
        "reasoner calls {} ({} re-evaluations, {} fallbacks); exploration {:.1} s, {:.1} m",
        m.reasoner_calls,
        m.reevaluation_calls,
        m.fallbacks,
        m.exploration_time_s,
        m.exploration_path_m
    );
    out
}

//! The metrics of a finished search (R_r, R_c, R_i, OSR, SPL, the time split), from the
//! engine's record of what it searched, the robot's log, and the referee's ground truth.

use crate::metrics::{field_from, shortest_in_field_by, Metrics, Outcome, TimeSplit};

use super::Engine;

fn r6(v: f64) -> f64 {
    crate::trace::r6(v)
}

pub(super) fn compute(e: &Engine<'_>) -> (Outcome, Metrics) {
    let layout = e.referee.scene.layout();
    let truth = e.referee.scene.ground_truth();
    let searched_carriers: std::collections::BTreeSet<&String> =
        e.searched_units.iter().map(|(c, _)| c).collect();
    let searched_rooms: std::collections::BTreeSet<String> = layout
        .carriers
        .iter()
        .filter(|c| searched_carriers.contains(&c.id.to_string()))
        .map(|c| c.room.to_string())
        .collect();
    let units_total: usize = layout.carriers.iter().map(|c| c.features.iter().count()).sum();
    // A find is false when no instance of its goal lies near where it was made.
    let wrong = |g: usize, pos: &[f64; 3]| {
        !truth.items.iter().any(|i| {
            let half = i.size_m.iter().fold(0.0f64, |a, b| a.max(*b)) / 2.0;
            let d = ((i.position.x - pos[0]).powi(2)
                + (i.position.y - pos[1]).powi(2)
                + (i.position.z - pos[2]).powi(2))
            .sqrt();
            e.goals[g].matches(&i.label) && d <= crate::CONFIRM_RADIUS_M + half
        })
    };
    let false_finds: Vec<&super::Find> = e
        .finds
        .iter()
        .enumerate()
        .filter_map(|(g, f)| f.as_ref().filter(|f| e.cfg.ground_truth && wrong(g, &f.1)))
        .collect();
    // Found when every goal is (the engine leaves `found` unset while one is missing), and
    // rightly.
    let success =
        e.found.is_some() && e.finds.iter().all(Option::is_some) && false_finds.is_empty();
    let frac =
        |n: usize, d: usize| if success { (n as f64 / d.max(1) as f64).min(1.0) } else { 1.0 };
    let r_r = frac(searched_rooms.len(), layout.rooms.len());
    let r_c = frac(searched_carriers.len(), layout.carriers.len());
    let r_i = frac(e.searched_units.len(), units_total);
    let w = e.cfg.weights;
    let osr = w[0] * r_r + w[1] * r_c + w[2] * r_i;
    // Time split from the robot's log of its actions.
    let mut time = TimeSplit::default();
    for entry in &e.robot.log()[e.log0..] {
        match entry.action.as_str() {
            "navigate" | "drive" => time.travel_s += entry.cost_s,
            "move_arm" => time.arm_s += entry.cost_s,
            "open" | "close" => time.opening_s += entry.cost_s,
            "look" => time.looking_s += entry.cost_s,
            "focused_scan" => time.scanning_s += entry.cost_s,
            _ => {}
        }
    }
    time.reasoning_s = e.calls as f64 * e.cfg.reasoning_s_per_call;
    time.total_s = time.travel_s
        + time.arm_s
        + time.opening_s
        + time.looking_s
        + time.scanning_s
        + time.reasoning_s;
    let base_path_m = e.robot.base_path_m() - e.base0;
    let goal = &e.goals[e.goal];
    // The SPL's shortest path is to one target's nearest instance; a path through several
    // (a travelling-salesman tour) is not computed, so several goals have no SPL.
    let shortest_m = field_from(e.referee, e.start)
        .and_then(|f| shortest_in_field_by(e.referee, &f, &|l| goal.matches(l)));
    let spl = match (success, shortest_m) {
        (true, Some(l)) if e.goals.len() == 1 => l / base_path_m.max(l).max(1e-9),
        _ => 0.0,
    };
    let present = truth.items.iter().any(|i| goal.matches(&i.label));
    let outcome = match (&e.found, &e.stopped) {
        _ if !false_finds.is_empty() => {
            let (label, pos, carrier, feature) = false_finds[0];
            Outcome::FalseFind {
                label: label.clone(),
                position: [r6(pos[0]), r6(pos[1]), r6(pos[2])],
                carrier: carrier.clone(),
                feature: feature.to_string(),
            }
        }
        (Some((label, pos, carrier, feature)), _) => Outcome::Found {
            label: label.clone(),
            position: [r6(pos[0]), r6(pos[1]), r6(pos[2])],
            carrier: carrier.clone(),
            feature: feature.to_string(),
        },
        (None, Some(_)) if e.faulted.is_some() => {
            Outcome::RobotFault { reason: e.faulted.clone().unwrap_or_default() }
        }
        (None, Some(b)) => Outcome::BudgetExhausted { budget: b.clone() },
        (None, None) if !present && e.cfg.ground_truth => Outcome::TargetAbsent,
        (None, None) if shortest_m.is_none() && e.cfg.ground_truth => Outcome::Unreachable,
        (None, None) => Outcome::NotFound,
    };
    let metrics = Metrics {
        success,
        r_r: r6(r_r),
        r_c: r6(r_c),
        r_i: r6(r_i),
        osr: r6(osr),
        spl: r6(spl),
        shortest_m: shortest_m.map(r6),
        rooms: [searched_rooms.len(), layout.rooms.len()],
        carriers: [searched_carriers.len(), layout.carriers.len()],
        units: [e.searched_units.len(), units_total],
        base_path_m: r6(base_path_m),
        ee_path_m: r6(e.ee_path),
        views: e.views,
        time: TimeSplit {
            total_s: r6(time.total_s),
            travel_s: r6(time.travel_s),
            arm_s: r6(time.arm_s),
            opening_s: r6(time.opening_s),
            looking_s: r6(time.looking_s),
            scanning_s: r6(time.scanning_s),
            reasoning_s: r6(time.reasoning_s),
        },
        exploration_time_s: r6(e.explore_time_s),
        exploration_path_m: r6(e.explore_path_m),
        exploration_coverage: r6(e.explore_coverage),
        reasoner_calls: e.calls,
        reevaluation_calls: e.reeval_calls,
        fallbacks: e.fallbacks,
        tokens: e.tokens,
        wall_reasoning_ms: e.wall_reason.as_secs_f64() * 1e3,
        wall_planning_ms: e.wall_plan.as_secs_f64() * 1e3,
        wall_plan_features_ms: e.plan_times.features.as_secs_f64() * 1e3,
        wall_plan_candidates_ms: e.plan_times.candidates.as_secs_f64() * 1e3,
        wall_plan_ik_ms: e.plan_times.ik.as_secs_f64() * 1e3,
        wall_plan_ordering_ms: e.plan_times.ordering.as_secs_f64() * 1e3,
        wall_plan_memo_ms: e.plan_times.memo.as_secs_f64() * 1e3,
        wall_segmentation_ms: e.wall_segmentation.as_secs_f64() * 1e3,
        wall_looking_ms: e.wall_looking.as_secs_f64() * 1e3,
        wall_search_ms: e.wall_start.elapsed().as_secs_f64() * 1e3,
        confirm_views: e.confirm_views,
        relooks: e.relooks,
        false_finds: false_finds.len(),
    };
    (outcome, metrics)
}

//! The planner benchmark: the paper's Table II (Sec. IV-C) on our scenes.
//!
//! Protocol, for every scene and every carrier feature the scene declares:
//! 1. after the robot explored the scene (a carrier it did not recognise is `not_recognised`),
//!    the robot stands at the carrier's approach pose ([`godhs_plan::SensedWorld::approach_pose`]),
//!    as the search brings it there, and focus-scans the carrier from its faces
//!    ([`godhs_plan::SensedWorld::scan_viewpoints`]);
//! 2. the planner plans the feature (points, EE cover, chassis cover, IK); the wall time of
//!    planning and of our ordering is recorded;
//! 3. each ordering of the same stops and views is measured: EE path (camera travel from each
//!    stop's home view through its views), CH path (navigation distance from the start through
//!    the stops) and execution time by the simulator's time model ([`Planner::metrics`]);
//! 4. ratios per feature: EE path over the shortest EE path through the same views, CH path over
//!    the shortest CH path through the same stops (both from `crate::reference`, written apart
//!    from the planner's Held-Karp: exact up to 12 poses, a lower bound above), time over the
//!    Unoptimized time. Table II gives their means: EE ratios over features with at least two
//!    views at some stop, CH ratios over features with at least two stops, time ratios over
//!    features with at least two views (with a single pose every order is the same).
//!
//! "Unoptimized" is generation order (set cover for views, greedy cover for stops). The paper's
//! sorts are lexicographic (EE) and clockwise polar (CH); ours are the shortest open paths
//! (exact up to 12 poses), and start-aware polar for CH. The paper does not say which way its
//! lexicographic sort runs: we read it ascending (lowest view first) and measure descending
//! beside it. Two more measures show where the view order matters: EE ratios by the most views
//! at one stop (with one view every order is the same), and the time ratios to four places
//! (the arm goes home after a stop's views, so a stop's time is that of a closed tour and a
//! reversed order of two views takes the same time).

use std::collections::BTreeMap;
use std::time::Instant;

use godhs_plan::CollisionCounts;
use godhs_plan::PlanError;
use godhs_plan::SensedWorld;
use godhs_plan::{ChOrder, EeOrder, PathMetrics, PlanConfig, Planner};
use godhs_scene::Scene;
use godhs_sim::{SimConfig, Simulator};

use crate::reference::{euclidean, path_reference, reference_sum, REFERENCE_EXACT_MAX};
use serde::Serialize;

/// The orderings measured: name, which sorts, EE order, CH order.
pub const VARIANTS: [(&str, &str, EeOrder, ChOrder); 10] = [
    ("Unoptimized", "-", EeOrder::Generation, ChOrder::Generation),
    ("EE Sorting", "paper", EeOrder::Lexicographic, ChOrder::Generation),
    ("CH Sorting", "paper", EeOrder::Generation, ChOrder::Polar),
    ("Both Optimized", "paper", EeOrder::Lexicographic, ChOrder::Polar),
    ("EE Sorting", "ours", EeOrder::Shortest, ChOrder::Generation),
    ("CH Sorting", "ours", EeOrder::Generation, ChOrder::Shortest),
    ("Both Optimized", "ours", EeOrder::Shortest, ChOrder::Shortest),
    ("Both (start-aware polar CH)", "ours", EeOrder::Shortest, ChOrder::StartAwarePolar),
    ("EE Sorting, z descending", "paper's keys", EeOrder::LexicographicDown, ChOrder::Generation),
    ("Both, z descending", "paper's keys", EeOrder::LexicographicDown, ChOrder::Polar),
];

/// The outcome for one carrier feature.
#[derive(Debug, Clone, Serialize)]
pub struct FeatureResult {
    /// Scene name.
    pub scene: String,
    /// Carrier id.
    pub carrier: String,
    /// Carrier label.
    pub label: String,
    /// Feature.
    pub feature: String,
    /// `planned`, or the error kind (`no_chassis_pose`, `nothing_reachable`, ...).
    pub outcome: String,
    /// The error's message, when not planned.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// Feature points.
    pub points: usize,
    /// Coverage achieved (0 when not planned).
    pub coverage: f64,
    /// Whether the coverage target was met.
    pub coverage_met: bool,
    /// Stops.
    pub stops: usize,
    /// Views.
    pub views: usize,
    /// Most views at one stop.
    pub max_views_per_stop: usize,
    /// IK problems solved and converged.
    pub ik_calls: usize,
    /// Of which converged to a configuration free of collisions.
    pub ik_converged: usize,
    /// Converged IK solutions refused because the arm would collide.
    pub ik_collisions: usize,
    /// Those refusals by what the arm would hit (planned features only).
    pub collisions: CollisionCounts,
    /// Wall time of planning plus our ordering, milliseconds.
    pub plan_ms: f64,
    /// Reference EE path, metres: the shortest camera travel through each stop's views, from
    /// [`crate::path_reference`] (the optimum, or a lower bound where a stop has more than
    /// [`REFERENCE_EXACT_MAX`] views).
    pub reference_ee_m: f64,
    /// Whether `reference_ee_m` is the optimum.
    pub reference_ee_exact: bool,
    /// Reference CH path, metres: the same through the stops.
    pub reference_ch_m: f64,
    /// Whether `reference_ch_m` is the optimum.
    pub reference_ch_exact: bool,
    /// Metrics per variant, in [`VARIANTS`] order.
    pub variants: Vec<PathMetrics>,
    /// Why the planner's fallback tier ran ([`godhs_plan::Fallback`]), if it did (planned
    /// features only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fallback: Option<String>,
    /// Views of the plan from the fallback tier.
    pub far_views: usize,
}

/// Runs the protocol on one scene.
pub fn bench_scene(
    scene: Scene,
    config: PlanConfig,
    seed: u64,
) -> Result<Vec<FeatureResult>, crate::error::BenchError> {
    let name = scene.name().to_owned();
    let mut sim = Simulator::new(scene, SimConfig::default(), seed)
        .map_err(|source| crate::error::BenchError::Start { scene: name.clone(), source })?;
    let planner = Planner::new(&sim.config().spec(), config)?;
    // The planner sees what the robot sensed: the map and carriers of its exploration.
    sim.explore();
    let world = SensedWorld::of(&sim);
    let carriers = sim.scene().layout().carriers.clone();
    let mut out = Vec::new();
    for c in &carriers {
        let blank = |feature: String, outcome: &str, error: Option<String>| FeatureResult {
            scene: name.clone(),
            carrier: c.id.to_string(),
            label: c.label.clone(),
            feature,
            outcome: outcome.to_owned(),
            error,
            points: 0,
            coverage: 0.0,
            coverage_met: false,
            stops: 0,
            views: 0,
            max_views_per_stop: 0,
            ik_calls: 0,
            ik_converged: 0,
            ik_collisions: 0,
            collisions: CollisionCounts::default(),
            plan_ms: 0.0,
            reference_ee_m: 0.0,
            reference_ee_exact: true,
            reference_ch_m: 0.0,
            reference_ch_exact: true,
            variants: Vec::new(),
            fallback: None,
            far_views: 0,
        };
        let Some(model) = world.carrier_model(c.id.as_str()) else {
            for f in c.features.iter() {
                out.push(blank(
                    f.to_string(),
                    "not_recognised",
                    Some("exploration did not recognise the carrier".into()),
                ));
            }
            continue;
        };
        let Some(start) = world.approach_pose(&model) else {
            for f in c.features.iter() {
                out.push(blank(
                    f.to_string(),
                    "no_approach",
                    Some("no free floor within 1.5 m".into()),
                ));
            }
            continue;
        };
        let views = world.scan_viewpoints(&model);
        let obs = sim.focused_scan(&c.id, Some(&views))?;
        for f in c.features.iter() {
            let shape = world.own_shape(&model, f);
            let t = Instant::now();
            let planned = planner.plan(world.world(), &model, shape, &obs, f, start);
            let planned = planned.map(|m| {
                let ours = m.ordered(EeOrder::Shortest, ChOrder::Shortest);
                (m, ours)
            });
            let plan_ms = t.elapsed().as_secs_f64() * 1e3;
            let (map, _) = match planned {
                Ok(p) => p,
                Err(e) => {
                    let kind = serde_json::to_value(&e)
                        .ok()
                        .and_then(|v| v.get("error").and_then(|k| k.as_str()).map(str::to_owned))
                        .unwrap_or_else(|| "error".into());
                    let mut r = blank(f.to_string(), &kind, Some(e.to_string()));
                    r.plan_ms = plan_ms;
                    if let PlanError::NothingReachable { collided, .. } = &e {
                        r.ik_collisions = *collided;
                    }
                    out.push(r);
                    continue;
                }
            };
            let variants: Vec<PathMetrics> = VARIANTS
                .iter()
                .map(|(_, _, ee, ch)| planner.metrics(&map, &map.ordered(*ee, *ch)))
                .collect();
            let ee_ref = reference_sum(map.stops.iter().zip(&map.home_cameras).map(|(s, h)| {
                let mut points = vec![*h];
                points.extend(s.views.iter().map(|v| v.ee.position()));
                path_reference(&euclidean(&points))
            }));
            let ch_ref = path_reference(&map.ch_distances);
            out.push(FeatureResult {
                scene: name.clone(),
                carrier: c.id.to_string(),
                label: c.label.clone(),
                feature: f.to_string(),
                outcome: "planned".into(),
                error: None,
                points: map.stats.points,
                coverage: map.coverage,
                coverage_met: map.coverage_met,
                stops: map.stops.len(),
                views: map.view_count(),
                max_views_per_stop: map.stops.iter().map(|s| s.views.len()).max().unwrap_or(0),
                ik_calls: map.stats.ik_calls,
                ik_converged: map.stats.ik_converged,
                ik_collisions: map.stats.ik_collisions,
                collisions: map.stats.collisions,
                plan_ms,
                reference_ee_m: ee_ref.length_m,
                reference_ee_exact: ee_ref.exact,
                reference_ch_m: ch_ref.length_m,
                reference_ch_exact: ch_ref.exact,
                variants,
                fallback: map.stats.fallback.map(|f| f.as_str().to_owned()),
                far_views: map.stats.far_views,
            });
        }
    }
    Ok(out)
}

/// One row of Table II.
#[derive(Debug, Clone, Serialize)]
pub struct PlannerRow {
    /// Sorting method.
    pub method: String,
    /// `paper`, `ours` or `-`.
    pub sorts: String,
    /// Mean normalized EE path length.
    pub ee_ratio: f64,
    /// Mean normalized CH path length.
    pub ch_ratio: f64,
    /// Mean execution time ratio to Unoptimized.
    pub time_ratio: f64,
}

/// The EE ratios of features whose busiest stop holds a given number of views: where the view
/// order can matter at all.
#[derive(Debug, Clone, Serialize)]
pub struct ViewsRow {
    /// Most views at one stop: `2`, `3` or `>= 4`.
    pub views_per_stop: String,
    /// Features.
    pub features: usize,
    /// Mean normalized EE path length, Unoptimized.
    pub unoptimized: f64,
    /// The same with the paper's lexicographic sort.
    pub paper: f64,
    /// The same with its keys descending.
    pub paper_down: f64,
    /// The same with our shortest-path order.
    pub ours: f64,
}

/// Table II and the planner's figures over a set of results.
#[derive(Debug, Clone, Serialize)]
pub struct PlannerSummary {
    /// Scenes.
    pub scenes: usize,
    /// Carrier features tried.
    pub features: usize,
    /// Planned.
    pub planned: usize,
    /// Not planned, by outcome.
    pub failures: BTreeMap<String, usize>,
    /// Features in the EE / CH / time means.
    pub n_ee: usize,
    /// See `n_ee`.
    pub n_ch: usize,
    /// See `n_ee`.
    pub n_time: usize,
    /// Of the EE means' features, those whose reference is the spanning-tree bound (a stop with
    /// more than [`REFERENCE_EXACT_MAX`] views), not the optimum.
    pub n_ee_bound: usize,
    /// The same for the CH means (more than [`REFERENCE_EXACT_MAX`] stops).
    pub n_ch_bound: usize,
    /// Orderings shorter than their reference (by more than 1 mm), which no path can be: a bug
    /// in the planner or the reference, every one listed as `scene carrier feature: variant`.
    pub below_reference: Vec<String>,
    /// The table.
    pub rows: Vec<PlannerRow>,
    /// EE ratios by the most views at one stop.
    pub by_views: Vec<ViewsRow>,
    /// Mean coverage of planned features.
    pub coverage_mean: f64,
    /// Share of planned features meeting the coverage target.
    pub coverage_met_share: f64,
    /// IK converged (clear of collisions) over IK problems, all features.
    pub ik_success: f64,
    /// Whether arm configurations were checked for collisions.
    pub arm_collisions: bool,
    /// Converged IK solutions refused for collisions, over all converged solutions (kept or
    /// refused), all features.
    pub ik_collision_share: f64,
    /// The refusals of planned features by what the arm would hit.
    pub collisions: CollisionCounts,
    /// Features with no view at all (`nothing_reachable`) that had IK solutions refused for
    /// collisions: views lost to collisions (whether any would have been kept without the
    /// check is what a run with `--no-arm-collisions` tells).
    pub lost_to_collisions: usize,
    /// Median planning time per feature (planned or not), milliseconds.
    pub plan_ms_median: f64,
    /// 90th percentile of it.
    pub plan_ms_p90: f64,
    /// Largest.
    pub plan_ms_max: f64,
    /// The paper's Table II, for reference: (method, EE, CH, time).
    pub paper: Vec<(String, f64, f64, f64)>,
    /// The planner's fallback tier by why it ran (planned features; a feature not planned
    /// went through it too, and is counted under its error in `failures`).
    pub fallbacks: Vec<FallbackRow>,
}

/// The fallback tier's figures for one cause.
#[derive(Debug, Clone, Serialize)]
pub struct FallbackRow {
    /// [`godhs_plan::Fallback::as_str`].
    pub cause: String,
    /// Planned features whose plan went through the tier for this cause.
    pub features: usize,
    /// Of which the tier added at least one view.
    pub gained: usize,
    /// Of which the coverage target was met in the end.
    pub met: usize,
    /// Views the tier added, summed.
    pub far_views: usize,
    /// Mean coverage of these features.
    pub coverage_mean: f64,
    /// Median planning time of these features, milliseconds.
    pub plan_ms_median: f64,
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

fn quantile(v: &[f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let k = ((s.len() - 1) as f64 * q).round() as usize;
    s[k]
}

/// Mean EE path over the shortest EE path, variant `k`, over `set`.
fn ee_ratio(set: &[&&FeatureResult], k: usize) -> f64 {
    mean(&set.iter().map(|r| r.variants[k].ee_path_m / r.reference_ee_m).collect::<Vec<_>>())
}

/// Aggregates results into Table II.
pub fn summarize_planner(
    results: &[FeatureResult],
    scenes: usize,
    arm_collisions: bool,
) -> PlannerSummary {
    let planned: Vec<&FeatureResult> = results.iter().filter(|r| r.outcome == "planned").collect();
    let mut failures = BTreeMap::new();
    for r in results.iter().filter(|r| r.outcome != "planned") {
        *failures.entry(r.outcome.clone()).or_insert(0) += 1;
    }
    let ee_set: Vec<&&FeatureResult> =
        planned.iter().filter(|r| r.max_views_per_stop >= 2 && r.reference_ee_m > 0.0).collect();
    let ch_set: Vec<&&FeatureResult> =
        planned.iter().filter(|r| r.stops >= 2 && r.reference_ch_m > 0.0).collect();
    let t_set: Vec<&&FeatureResult> = planned.iter().filter(|r| r.views >= 2).collect();
    let rows = VARIANTS
        .iter()
        .enumerate()
        .map(|(k, (name, sorts, _, _))| PlannerRow {
            method: (*name).to_owned(),
            sorts: (*sorts).to_owned(),
            ee_ratio: ee_ratio(&ee_set, k),
            ch_ratio: mean(
                &ch_set
                    .iter()
                    .map(|r| r.variants[k].ch_path_m / r.reference_ch_m)
                    .collect::<Vec<_>>(),
            ),
            time_ratio: mean(
                &t_set
                    .iter()
                    .map(|r| r.variants[k].time_s / r.variants[0].time_s.max(1e-9))
                    .collect::<Vec<_>>(),
            ),
        })
        .collect();
    // The variant that orders only the views, by `ee` (stops in generation order).
    let ee_only = |ee: EeOrder| {
        VARIANTS.iter().position(|v| v.2 == ee && v.3 == ChOrder::Generation).unwrap_or(0)
    };
    let by_views = [(2, 2, "2"), (3, 3, "3"), (4, usize::MAX, ">= 4")]
        .into_iter()
        .map(|(lo, hi, name)| {
            let set: Vec<&&FeatureResult> = ee_set
                .iter()
                .copied()
                .filter(|r| (lo..=hi).contains(&r.max_views_per_stop))
                .collect();
            ViewsRow {
                views_per_stop: name.to_owned(),
                features: set.len(),
                unoptimized: ee_ratio(&set, ee_only(EeOrder::Generation)),
                paper: ee_ratio(&set, ee_only(EeOrder::Lexicographic)),
                paper_down: ee_ratio(&set, ee_only(EeOrder::LexicographicDown)),
                ours: ee_ratio(&set, ee_only(EeOrder::Shortest)),
            }
        })
        .collect();
    let ik_calls: usize = results.iter().map(|r| r.ik_calls).sum();
    let ik_ok: usize = results.iter().map(|r| r.ik_converged).sum();
    let ik_refused: usize = results.iter().map(|r| r.ik_collisions).sum();
    let mut collisions = CollisionCounts::default();
    for r in results {
        collisions.merge(&r.collisions);
    }
    let times: Vec<f64> = results.iter().map(|r| r.plan_ms).collect();
    let mut causes: Vec<&str> = planned.iter().filter_map(|r| r.fallback.as_deref()).collect();
    causes.sort_unstable();
    causes.dedup();
    let fallbacks = causes
        .into_iter()
        .map(|cause| {
            let set: Vec<&&FeatureResult> =
                planned.iter().filter(|r| r.fallback.as_deref() == Some(cause)).collect();
            FallbackRow {
                cause: cause.to_owned(),
                features: set.len(),
                gained: set.iter().filter(|r| r.far_views > 0).count(),
                met: set.iter().filter(|r| r.coverage_met).count(),
                far_views: set.iter().map(|r| r.far_views).sum(),
                coverage_mean: mean(&set.iter().map(|r| r.coverage).collect::<Vec<_>>()),
                plan_ms_median: quantile(&set.iter().map(|r| r.plan_ms).collect::<Vec<_>>(), 0.5),
            }
        })
        .collect();
    PlannerSummary {
        fallbacks,
        scenes,
        features: results.len(),
        planned: planned.len(),
        failures,
        n_ee: ee_set.len(),
        n_ch: ch_set.len(),
        n_time: t_set.len(),
        n_ee_bound: ee_set.iter().filter(|r| !r.reference_ee_exact).count(),
        n_ch_bound: ch_set.iter().filter(|r| !r.reference_ch_exact).count(),
        below_reference: below_reference(&planned),
        rows,
        by_views,
        coverage_mean: mean(&planned.iter().map(|r| r.coverage).collect::<Vec<_>>()),
        coverage_met_share: planned.iter().filter(|r| r.coverage_met).count() as f64
            / planned.len().max(1) as f64,
        ik_success: ik_ok as f64 / ik_calls.max(1) as f64,
        arm_collisions,
        ik_collision_share: ik_refused as f64 / (ik_ok + ik_refused).max(1) as f64,
        collisions,
        lost_to_collisions: results
            .iter()
            .filter(|r| r.outcome == "nothing_reachable" && r.ik_collisions > 0)
            .count(),
        plan_ms_median: quantile(&times, 0.5),
        plan_ms_p90: quantile(&times, 0.9),
        plan_ms_max: times.iter().copied().fold(0.0, f64::max),
        paper: vec![
            ("Unoptimized".into(), 2.81, 2.37, 1.00),
            ("EE Sorting".into(), 1.75, 2.41, 0.87),
            ("CH Sorting".into(), 2.79, 1.60, 0.83),
            ("Both Optimized".into(), 1.77, 1.59, 0.66),
        ],
    }
}

/// Orderings shorter than their reference, which no path can be (the optimum, or a lower bound
/// on it): each `scene carrier feature: variant EE|CH`.
fn below_reference(planned: &[&FeatureResult]) -> Vec<String> {
    let mut out = Vec::new();
    for r in planned {
        for (k, v) in r.variants.iter().enumerate() {
            let name = VARIANTS.get(k).map_or("?", |v| v.0);
            for (what, got, reference, exact) in [
                ("EE", v.ee_path_m, r.reference_ee_m, r.reference_ee_exact),
                ("CH", v.ch_path_m, r.reference_ch_m, r.reference_ch_exact),
            ] {
                if got < reference - 1e-3 {
                    let kind = if exact { "optimum" } else { "bound" };
                    out.push(format!(
                        "{} {} {}: {name} {what} {got:.3} m < {reference:.3} m ({kind})",
                        r.scene, r.carrier, r.feature
                    ));
                }
            }
        }
    }
    out
}

/// `x` to two places, or `-` where there was nothing to average.
fn two_places(x: f64) -> String {
    if x.is_nan() {
        "-".to_owned()
    } else {
        format!("{x:.2}")
    }
}

/// Table II as Markdown, with the figures below it.
pub fn planner_markdown(s: &PlannerSummary) -> String {
    let mut out = String::from("| Sorting method | sorts | EE ratio | CH ratio | Time ratio |\n| --- | --- | --- | --- | --- |\n");
    for r in &s.rows {
        out.push_str(&format!(
            "| {} | {} | {:.2} | {:.2} | {:.2} |\n",
            r.method, r.sorts, r.ee_ratio, r.ch_ratio, r.time_ratio
        ));
    }
    for (m, e, c, t) in &s.paper {
        out.push_str(&format!("| {m} | the paper's Table II | {e:.2} | {c:.2} | {t:.2} |\n"));
    }
    out.push_str(&format!(
        "\nEE ratios over {} features with >= 2 views at a stop, CH over {} with >= 2 stops, time over {} with >= 2 views.\n",
        s.n_ee, s.n_ch, s.n_time
    ));
    out.push_str(&format!(
        "Ratios are to a reference written apart from the planner (brute force up to {} poses, a subset program up to {}); above that the reference is a spanning-tree lower bound, so the ratio is an upper bound: {} of the EE features, {} of the CH features. Orderings shorter than their reference: {}.\n",
        crate::reference::REFERENCE_BRUTE_FORCE_MAX,
        REFERENCE_EXACT_MAX,
        s.n_ee_bound,
        s.n_ch_bound,
        if s.below_reference.is_empty() { "none".to_owned() } else { s.below_reference.join("; ") }
    ));
    out.push_str(
        "\nEE ratio by the most views at one stop:\n\n| views at a stop | features | Unoptimized | paper's EE sort | z descending | our EE order |\n| --- | --- | --- | --- | --- | --- |\n",
    );
    for v in &s.by_views {
        out.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} |\n",
            v.views_per_stop,
            v.features,
            two_places(v.unoptimized),
            two_places(v.paper),
            two_places(v.paper_down),
            two_places(v.ours)
        ));
    }
    out.push('\n');
    out.push_str(&format!(
        "{} scenes, {} carrier features: {} planned; not planned: {}\n",
        s.scenes,
        s.features,
        s.planned,
        if s.failures.is_empty() {
            "none".to_owned()
        } else {
            s.failures.iter().map(|(k, v)| format!("{k} {v}")).collect::<Vec<_>>().join(", ")
        }
    ));
    out.push_str(&format!(
        "coverage of planned features: mean {:.1}%, target met in {:.1}%\nIK: {:.1}% of pairs converged\nplanning time per feature: median {:.1} ms, p90 {:.1} ms, max {:.1} ms\n",
        100.0 * s.coverage_mean,
        100.0 * s.coverage_met_share,
        100.0 * s.ik_success,
        s.plan_ms_median,
        s.plan_ms_p90,
        s.plan_ms_max
    ));
    if s.fallbacks.is_empty() {
        out.push_str(
            "fallback tier (chassis poses beyond the ring): no planned feature needed it\n",
        );
    } else {
        out.push_str(
            "\nFallback tier (chassis poses beyond the ring, farther and higher views), planned features by why it ran:\n\n| cause | features | gained views | target met | views added | mean coverage | median plan ms |\n| --- | --- | --- | --- | --- | --- | --- |\n",
        );
        for f in &s.fallbacks {
            out.push_str(&format!(
                "| {} | {} | {} | {} | {} | {:.1}% | {:.1} |\n",
                f.cause,
                f.features,
                f.gained,
                f.met,
                f.far_views,
                100.0 * f.coverage_mean,
                f.plan_ms_median
            ));
        }
        out.push('\n');
    }
    if s.arm_collisions {
        let c = &s.collisions;
        out.push_str(&format!(
            "arm collisions: {:.1}% of converged IK solutions refused (planned features: world {}, base {}, floor {}, self {}); {} features lost every view to them\n",
            100.0 * s.ik_collision_share,
            c.world,
            c.base,
            c.floor,
            c.self_collision,
            s.lost_to_collisions
        ));
    } else {
        out.push_str("arm collisions: not checked (--no-arm-collisions)\n");
    }
    out
}

/// The planner issue's figures, each with whether it holds: the paper's sorts reproduce the
/// paper's direction; our orders reach EE and CH ratios of at most 1.05 (to the independent
/// reference) and a lower time ratio than the paper's sorts; no ordering beats its reference
/// or bound; planning one feature takes at most 20 ms median.
pub fn planner_checks(s: &PlannerSummary) -> Vec<(String, bool)> {
    let row = |m: &str, sorts: &str| s.rows.iter().find(|r| r.method == m && r.sorts == sorts);
    let (Some(un), Some(pe), Some(pc), Some(pb), Some(ob)) = (
        row("Unoptimized", "-"),
        row("EE Sorting", "paper"),
        row("CH Sorting", "paper"),
        row("Both Optimized", "paper"),
        row("Both Optimized", "ours"),
    ) else {
        return vec![("the table has every row".into(), false)];
    };
    vec![
        (
            format!(
                "paper's Both better than Unoptimized: EE {:.3} < {:.3}, CH {:.3} < {:.3}, time {:.3} < {:.3}",
                pb.ee_ratio, un.ee_ratio, pb.ch_ratio, un.ch_ratio, pb.time_ratio, un.time_ratio
            ),
            pb.ee_ratio < un.ee_ratio && pb.ch_ratio < un.ch_ratio && pb.time_ratio < un.time_ratio,
        ),
        (
            format!(
                "paper's Both faster than either sort alone: time {:.4} < {:.4} and < {:.4}",
                pb.time_ratio, pe.time_ratio, pc.time_ratio
            ),
            pb.time_ratio < pe.time_ratio && pb.time_ratio < pc.time_ratio,
        ),
        (format!("our EE ratio {:.3} <= 1.05", ob.ee_ratio), ob.ee_ratio <= 1.05),
        (format!("our CH ratio {:.3} <= 1.05", ob.ch_ratio), ob.ch_ratio <= 1.05),
        (
            format!(
                "no ordering shorter than its reference ({} found)",
                s.below_reference.len()
            ),
            s.below_reference.is_empty(),
        ),
        (
            format!("our time ratio {:.3} < the paper's sorts' {:.3}", ob.time_ratio, pb.time_ratio),
            ob.time_ratio < pb.time_ratio,
        ),
        (
            format!("median planning time per feature {:.1} ms <= 20 ms", s.plan_ms_median),
            s.plan_ms_median <= 20.0,
        ),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A planned feature whose variants all have EE path `ee[k]` (shortest 1 m), CH path 2 m
    /// (shortest 1 m) and time `10 + k`, with `views` views at its busiest stop.
    fn planned(views: usize, ee: [f64; 10]) -> FeatureResult {
        FeatureResult {
            scene: "s".into(),
            carrier: "c".into(),
            label: "c".into(),
            feature: "top".into(),
            outcome: "planned".into(),
            error: None,
            points: 10,
            coverage: 1.0,
            coverage_met: true,
            stops: 2,
            views: views + 1,
            max_views_per_stop: views,
            ik_calls: 4,
            ik_converged: 2,
            ik_collisions: 1,
            collisions: CollisionCounts { world: 1, ..CollisionCounts::default() },
            plan_ms: 1.0,
            reference_ee_m: 1.0,
            reference_ee_exact: true,
            reference_ch_m: 1.0,
            reference_ch_exact: true,
            variants: ee
                .iter()
                .enumerate()
                .map(|(k, e)| PathMetrics {
                    ee_path_m: *e,
                    ch_path_m: 2.0,
                    time_s: 10.0 + k as f64,
                })
                .collect(),
            fallback: None,
            far_views: 0,
        }
    }

    #[test]
    fn the_fallback_tier_is_counted_by_cause() {
        let mut ring = planned(2, [1.0; 10]);
        ring.fallback = Some("no_ring_pose".into());
        ring.far_views = 3;
        ring.coverage = 0.5;
        ring.coverage_met = false;
        let mut short = planned(2, [1.0; 10]);
        short.fallback = Some("ring_below_target".into());
        let mut nothing = planned(2, [1.0; 10]);
        nothing.fallback = Some("ring_below_target".into());
        nothing.far_views = 1;
        let s = summarize_planner(&[ring, short, nothing, planned(1, [1.0; 10])], 1, true);
        let by: Vec<(&str, usize, usize, usize, usize)> = s
            .fallbacks
            .iter()
            .map(|f| (f.cause.as_str(), f.features, f.gained, f.met, f.far_views))
            .collect();
        assert_eq!(by, vec![("no_ring_pose", 1, 1, 0, 3), ("ring_below_target", 2, 1, 2, 1)]);
        let text = planner_markdown(&s);
        assert!(text.contains("| no_ring_pose | 1 | 1 | 0 | 3 | 50.0% | 1.0 |"), "{text}");
    }

    #[test]
    fn table_ii_means_ratios_and_splits_them_by_views_per_stop() {
        let mut two = [1.5; 10];
        two[1] = 2.0; // the paper's EE sort
        two[8] = 1.2; // z descending
        let mut five = [3.0; 10];
        five[1] = 1.0;
        five[4] = 1.0; // ours
        let mut unplanned = planned(1, [1.0; 10]);
        unplanned.outcome = "no_chassis_pose".into();
        unplanned.variants.clear();
        let results = vec![planned(2, two), planned(5, five), planned(1, [1.0; 10]), unplanned];
        let s = summarize_planner(&results, 1, true);
        assert_eq!((s.features, s.planned, s.n_ee), (4, 3, 2));
        assert_eq!(s.failures.get("no_chassis_pose"), Some(&1));
        let row = |m: &str, k: &str| s.rows.iter().find(|r| r.method == m && r.sorts == k).unwrap();
        assert!((row("Unoptimized", "-").ee_ratio - 2.25).abs() < 1e-12);
        assert!((row("EE Sorting", "paper").ee_ratio - 1.5).abs() < 1e-12);
        assert!((row("CH Sorting", "paper").ch_ratio - 2.0).abs() < 1e-12);
        // Time over Unoptimized, over the three features with two views or more.
        assert!((row("EE Sorting", "paper").time_ratio - 1.1).abs() < 1e-12);
        let by = |v: &str| s.by_views.iter().find(|r| r.views_per_stop == v).unwrap();
        assert_eq!((by("2").features, by("3").features, by(">= 4").features), (1, 0, 1));
        assert_eq!((by("2").unoptimized, by("2").paper, by("2").paper_down), (1.5, 2.0, 1.2));
        assert_eq!((by(">= 4").paper, by(">= 4").ours), (1.0, 1.0));
        assert!(by("3").unoptimized.is_nan());
        assert!(s.below_reference.is_empty(), "{:?}", s.below_reference);
        let text = planner_markdown(&s);
        assert!(text.contains("| 2 | 1 | 1.50 | 2.00 | 1.20 | 1.50 |"), "{text}");
        assert!(text.contains("| 3 | 0 | - | - | - | - |"), "{text}");
    }

    #[test]
    fn an_ordering_shorter_than_its_reference_fails_the_check() {
        let mut short = planned(2, [1.5; 10]);
        short.variants[6].ee_path_m = 0.5; // "ours" below the optimum, 1.0 m
        let mut bound = planned(2, [1.5; 10]);
        bound.reference_ee_exact = false;
        bound.variants[5].ch_path_m = 0.9; // below a lower bound, as impossible
        let s = summarize_planner(&[short, bound], 1, true);
        assert_eq!(s.below_reference.len(), 2, "{:?}", s.below_reference);
        assert!(s.below_reference[0].contains("Both Optimized EE 0.500 m < 1.000 m (optimum)"));
        assert!(s.below_reference[1].contains("CH Sorting CH 0.900 m < 1.000 m (optimum)"));
        assert_eq!((s.n_ee_bound, s.n_ch_bound), (1, 0));
        let checks = planner_checks(&s);
        let c = checks.iter().find(|(w, _)| w.starts_with("no ordering shorter")).unwrap();
        assert!(!c.1, "{c:?}");
        assert!(planner_markdown(&s).contains("1 of the EE features, 0 of the CH features"));
    }
}

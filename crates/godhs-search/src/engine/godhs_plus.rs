//! **godhs-plus** (beyond the paper, [`crate::plus`]): InferRoom, SortRooms, one house-wide
//! SortCarriers and one per room give a prior over every (carrier, feature) unit; each step looks
//! where detection probability per second of estimated cost is highest (ordered exactly among the
//! best few), asking ReasonFeatures when a carrier first comes up, and updates the belief by
//! Bayes' rule after each failed look. Every choice is a `belief` event in the trace.

use std::collections::{BTreeMap, BTreeSet};

use godhs_scene::{Feature, Pose2};

use super::strategy::SearchStrategy;
use super::Engine;
use crate::trace::{r6, Event};

/// The strategy (see the module docs).
pub(super) struct GodhsPlus;

impl SearchStrategy for GodhsPlus {
    fn search(&self, e: &mut Engine<'_>) {
        e.godhs_plus();
    }
}

impl Engine<'_> {
    /// Estimated seconds of looking at a feature of a carrier once there.
    fn look_cost_s(&self, track: &str, feature: Feature) -> f64 {
        let t = &self.robot.spec().time;
        let views = crate::plus::VIEWS.iter().find(|(f, _)| *f == feature).map_or(2.0, |v| v.1);
        let scan = if self.scans.contains_key(track) { 0.0 } else { t.focused_scan_s };
        let open = if feature == Feature::Inside { 2.0 * t.open_close_s } else { 0.0 };
        scan + views * (crate::plus::ARM_PER_VIEW_S + t.look_s) + open
    }

    /// godhs-plus ([`crate::plus`]): the next look maximises detection probability per second
    /// under the posterior, ordered exactly among the best few.
    pub(super) fn godhs_plus(&mut self) {
        use crate::plus::{
            best_order, false_report_chance, index, prior_view_miss, update_after_look,
            update_after_report, EXACT_CANDIDATES,
        };
        self.infer_rooms();
        let n_rooms = self.seg.rooms.len();
        let all_rooms: Vec<String> = (0..n_rooms).map(|r| r.to_string()).collect();
        let room_order = self.sort_rooms(&all_rooms, false);
        let room_w = self.answer_probs(&room_order);
        let mut p_room = vec![0.0; n_rooms];
        for (k, w) in room_order.iter().zip(&room_w) {
            if let Ok(r) = k.parse::<usize>() {
                if r < n_rooms {
                    p_room[r] = *w;
                }
            }
        }
        let tracks: Vec<String> = self.known.iter().map(|k| k.track.clone()).collect();
        if tracks.is_empty() {
            return;
        }
        let house_order = if tracks.len() == 1 {
            self.last_probs.clear();
            tracks.clone()
        } else {
            self.sort_carriers(godhs_reason::HOUSE, &tracks, false)
        };
        let house_w = self.answer_probs(&house_order);
        let p_house: BTreeMap<String, f64> =
            house_order.iter().cloned().zip(house_w.iter().copied()).collect();
        let room_of_track: BTreeMap<String, usize> =
            self.known.iter().map(|k| (k.track.clone(), k.room)).collect();
        let mut room_sum = vec![0.0; n_rooms.max(1)];
        for (t, w) in &p_house {
            if let Some(&r) = room_of_track.get(t) {
                if r < room_sum.len() {
                    room_sum[r] += w;
                }
            }
        }
        // A carrier's share within its room: SortCarriers over the room's carriers with the
        // room's type, where it gave probabilities; else its house-wide share renormalised.
        let mut by_room: Vec<Vec<String>> = vec![Vec::new(); n_rooms];
        for t in &house_order {
            if let Some(here) = room_of_track.get(t).and_then(|r| by_room.get_mut(*r)) {
                here.push(t.clone());
            }
        }
        let mut in_room: BTreeMap<String, f64> = BTreeMap::new();
        for (r, here) in by_room.iter().enumerate() {
            if here.len() < 2 {
                continue;
            }
            let room_type = self.room_types.get(r).cloned().unwrap_or_default();
            let order = self.sort_carriers(&room_type, here, false);
            if order.iter().all(|t| self.last_probs.contains_key(t)) {
                let w = self.answer_probs(&order);
                in_room.extend(order.into_iter().zip(w));
            }
        }
        // Units and their prior: p(c) times the feature split.
        let mut units: Vec<(String, Feature)> = Vec::new();
        let mut p: Vec<f64> = Vec::new();
        for t in &house_order {
            let ph = p_house.get(t).copied().unwrap_or(0.0);
            let r = room_of_track.get(t).copied().unwrap_or(0);
            let pr = p_room.get(r).copied().unwrap_or(0.0);
            let within = match in_room.get(t) {
                Some(w) => *w,
                None if room_sum.get(r).copied().unwrap_or(0.0) > 0.0 => ph / room_sum[r],
                None => 0.0,
            };
            let pc = (1.0 - crate::plus::ROOM_SHARE) * ph + crate::plus::ROOM_SHARE * pr * within;
            let feats = self.features_of(t);
            let split = feature_split(&feats, None);
            for (f, share) in feats.iter().zip(split) {
                units.push((t.clone(), *f));
                p.push(pc * share);
            }
        }
        let detector = self.robot.spec().detector;
        // Each unit's share of its mass where its views reach, and the detector's miss there.
        let plan_miss = self.cfg.miss_probability.clamp(0.0, 1.0);
        let mut covered: Vec<f64> = vec![1.0 - plan_miss; units.len()];
        let mut view_miss: Vec<f64> =
            units.iter().map(|u| prior_view_miss(&detector, u.1)).collect();
        // Units looked at and kept in play for another look.
        let mut again: BTreeSet<(String, Feature)> = BTreeSet::new();
        let mut reasoned: BTreeSet<String> = BTreeSet::new();
        let left_out = crate::plus::left_out_share(self.cfg.objective);
        let w = self.cfg.weights;
        loop {
            if !self.budget_ok() {
                return;
            }
            // Units already searched leave play (their mass stays outside: "elsewhere"), unless
            // kept for another look.
            let gone: Vec<bool> = units
                .iter()
                .map(|u| self.searched_units.contains(u) && !again.contains(u))
                .collect();
            drop_where(&mut units, &mut [&mut p, &mut covered, &mut view_miss], |i| gone[i]);
            if units.is_empty() {
                return;
            }
            let spec = self.robot.spec();
            let field = self.field_here();
            let here = self.robot.pose();
            let mut approach: Vec<Option<Pose2>> = Vec::with_capacity(units.len());
            let mut look_only: Vec<f64> = Vec::with_capacity(units.len());
            let mut cost: Vec<f64> = Vec::with_capacity(units.len());
            for (t, f) in &units {
                let a = self.approach(t);
                // Where the sensed map has no path (a doorway it inflated shut, a pocket around
                // the base), the straight line times DETOUR: the drive will tell.
                let d = a.map_or(f64::INFINITY, |q| {
                    let d = self.field_at(&field, [q.x, q.y]);
                    if d.is_finite() {
                        d
                    } else {
                        crate::plus::DETOUR * (q.x - here.x).hypot(q.y - here.y)
                    }
                });
                let look = self.look_cost_s(t, *f);
                approach.push(a);
                look_only.push(look);
                cost.push(spec.drive_time_s(d, 0.0) + look);
            }
            // Units of a carrier with no approach pose are dropped (no information, no update).
            if cost.iter().any(|c| !c.is_finite()) {
                let values = &mut [&mut p, &mut covered, &mut view_miss];
                drop_where(&mut units, values, |i| !cost[i].is_finite());
                continue;
            }
            let miss: Vec<f64> =
                covered.iter().zip(&view_miss).map(|(c, m)| 1.0 - c * (1.0 - m)).collect();
            // With the units objective, a look costs what it adds to the OSR (see `plus`).
            let osr = (self.cfg.objective == crate::Objective::Units).then(|| {
                let n_units: usize =
                    self.known.iter().map(|k| self.features_of(&k.track).len()).sum();
                let carriers: BTreeSet<&str> =
                    self.searched_units.iter().map(|(c, _)| c.as_str()).collect();
                let rooms: BTreeSet<usize> = self
                    .known
                    .iter()
                    .filter(|k| carriers.contains(k.track.as_str()))
                    .map(|k| k.room)
                    .collect();
                let info: Vec<(bool, Option<usize>, bool)> = units
                    .iter()
                    .map(|u| {
                        let room = room_of_track.get(&u.0).copied();
                        let searched = self.searched_units.contains(u);
                        (
                            carriers.contains(u.0.as_str()),
                            room.filter(|r| !rooms.contains(r)),
                            searched,
                        )
                    })
                    .collect();
                (
                    w[2] / n_units.max(1) as f64,
                    w[1] / self.known.len().max(1) as f64,
                    w[0] / n_rooms.max(1) as f64,
                    info,
                )
            });
            let osr_cost = |prev: Option<usize>, k: usize| -> f64 {
                let Some((unit_w, carrier_w, room_w, info)) = &osr else { return 0.0 };
                let (carrier_done, new_room, _) = info[k];
                let same_carrier = prev.is_some_and(|j| units[j].0 == units[k].0);
                let same_room = prev.is_some_and(|j| {
                    room_of_track.get(&units[j].0) == room_of_track.get(&units[k].0)
                });
                let mut c = *unit_w;
                if !carrier_done && !same_carrier {
                    c += carrier_w;
                }
                if new_room.is_some() && !same_room {
                    c += room_w;
                }
                c
            };
            if osr.is_some() {
                for (k, c) in cost.iter_mut().enumerate() {
                    *c = osr_cost(None, k) + crate::plus::UNITS_TIME_TIE * *c;
                }
            }
            let mut by_index: Vec<usize> = (0..units.len()).collect();
            by_index.sort_by(|&x, &y| {
                index(p[y], miss[y], cost[y])
                    .total_cmp(&index(p[x], miss[x], cost[x]))
                    .then(x.cmp(&y))
            });
            let cands: Vec<usize> = by_index.iter().copied().take(EXACT_CANDIDATES).collect();
            let seconds = |prev: Option<usize>, k: usize| -> f64 {
                match prev {
                    None => cost[k],
                    Some(j) if units[j].0 == units[k].0 => look_only[k],
                    Some(j) => {
                        let (a, b) = (approach[j], approach[k]);
                        let d = match (a, b) {
                            (Some(a), Some(b)) => (a.x - b.x).hypot(a.y - b.y),
                            _ => f64::INFINITY,
                        };
                        spec.drive_time_s(crate::plus::DETOUR * d, 0.0) + look_only[k]
                    }
                }
            };
            let step = |prev: Option<usize>, k: usize| -> f64 {
                match (&osr, prev) {
                    (None, _) => seconds(prev, k),
                    (Some(_), None) => cost[k],
                    (Some(_), Some(_)) => {
                        osr_cost(prev, k) + crate::plus::UNITS_TIME_TIE * seconds(prev, k)
                    }
                }
            };
            let order = best_order(&cands, &p, &miss, &step);
            let Some(&j) = order.first() else { return };
            let (track, feature) = units[j].clone();
            if !reasoned.contains(&track) {
                // ReasonFeatures splits the carrier's (posterior) mass over its features.
                reasoned.insert(track.clone());
                let feats = self.features_of(&track);
                if feats.len() > 1 {
                    let answer = self.ask_features(&track, &feats);
                    let w = self.answer_probs(&answer);
                    let chosen: Vec<(Feature, f64)> = answer
                        .iter()
                        .zip(w)
                        .filter_map(|(n, w)| Feature::parse(n).map(|f| (f, w)))
                        .collect();
                    let split = feature_split(&feats, Some((&chosen, left_out)));
                    let mass: f64 =
                        units.iter().zip(&p).filter(|(u, _)| u.0 == track).map(|(_, x)| *x).sum();
                    for (i, u) in units.iter().enumerate() {
                        if u.0 == track {
                            if let Some(k) = feats.iter().position(|f| *f == u.1) {
                                p[i] = mass * split[k];
                            }
                        }
                    }
                }
                continue;
            }
            let t_s = self.now();
            self.push(Event::Belief {
                t_s,
                carrier: track.clone(),
                feature: feature.to_string(),
                p: r6(p[j]),
                miss: r6(miss[j]),
                cost_s: r6(cost[j]),
                index: r6(index(p[j], miss[j], cost[j])),
                units: units.len(),
                mass: r6(p.iter().sum()),
                exact: by_index.first() != Some(&j),
            });
            let views_before = self.views;
            let unit = (track.clone(), feature);
            let stop = if again.contains(&unit) {
                self.look_again(&track, feature)
            } else {
                self.look(&track, feature)
            };
            if stop {
                return;
            }
            let looked = self.views > views_before;
            let seen_miss = self.last_look_miss;
            // A look that saw the target once (not confirmed) did not miss: the report is
            // evidence for the unit, which stays in play to be looked at again.
            if looked && self.unconfirmed.contains(&unit) {
                let looks = self.unit_looks.get(&unit).copied().unwrap_or(0);
                if looks < super::MAX_LOOKS {
                    let views = self.views - views_before;
                    let false_report = false_report_chance(&self.robot.spec().detector, views);
                    update_after_report(&mut p, &mut covered, j, seen_miss, false_report);
                    view_miss[j] = seen_miss;
                    again.insert(unit);
                    continue;
                }
            }
            if looked {
                update_after_look(&mut p, &mut covered, j, seen_miss);
                view_miss[j] = seen_miss;
            }
            // Kept for another look while its views can still find something there.
            let looks = self.unit_looks.get(&unit).copied().unwrap_or(0);
            if looked && looks < super::MAX_LOOKS && covered[j] * (1.0 - view_miss[j]) > 1e-9 {
                again.insert(unit);
            } else {
                again.remove(&unit);
                units.remove(j);
                p.remove(j);
                covered.remove(j);
                view_miss.remove(j);
            }
        }
    }
}

/// Removes the units (and their numbers in each of `values`) at the indices `gone` names.
fn drop_where(
    units: &mut Vec<(String, Feature)>,
    values: &mut [&mut Vec<f64>],
    gone: impl Fn(usize) -> bool,
) {
    let mut k = 0;
    units.retain(|_| {
        k += 1;
        !gone(k - 1)
    });
    for v in values.iter_mut() {
        let mut k = 0;
        v.retain(|_| {
            k += 1;
            !gone(k - 1)
        });
    }
}

/// A carrier's feature split: with no answer, [`crate::plus::FEATURE_PRIOR`] over its features;
/// with ReasonFeatures' chosen features and weights and the share left out
/// ([`crate::plus::left_out_share`]), those share all but that share of the mass by weight and
/// the others the rest equally.
fn feature_split(feats: &[Feature], chosen: Option<(&[(Feature, f64)], f64)>) -> Vec<f64> {
    use godhs_reason::feature_prior;
    let mut w: Vec<f64> = match chosen {
        None => feats.iter().map(|f| feature_prior(*f)).collect(),
        Some((ch, left_out)) => {
            let total: f64 = ch.iter().map(|c| c.1).sum::<f64>().max(f64::MIN_POSITIVE);
            let left = feats.iter().filter(|f| !ch.iter().any(|c| c.0 == **f)).count();
            let keep = if left == 0 { 1.0 } else { 1.0 - left_out };
            feats
                .iter()
                .map(|f| match ch.iter().find(|c| c.0 == *f) {
                    Some(c) => keep * c.1 / total,
                    None => left_out / left as f64,
                })
                .collect()
        }
    };
    let s: f64 = w.iter().sum();
    if s > 0.0 {
        w.iter_mut().for_each(|x| *x /= s);
    }
    w
}

#[cfg(test)]
mod tests {
    use super::super::double::{search_with, units, Faults, Prefer};
    use crate::trace::Event;
    use crate::Strategy;

    #[test]
    fn a_carrier_the_sensed_map_walls_off_is_still_chosen_by_the_belief() {
        // The sensed floor has a wall across the room between the start and the cabinet (the
        // orange's); the base drives past it.
        let faults = Faults { sensed_wall: Some((1.5, 4.5)), ..Faults::default() };
        let prefer = vec!["cabinet", "inside", "table", "counter", "top"];
        let r = search_with(faults, Strategy::GodhsPlus, "orange", &Prefer(prefer), 0);
        let chosen: Vec<String> = r
            .trace
            .iter()
            .filter_map(|e| match e {
                Event::Belief { carrier, .. } => Some(carrier.clone()),
                _ => None,
            })
            .collect();
        assert!(chosen.iter().any(|c| c == "cabinet"), "{chosen:?}");
        assert!(!r.trace.iter().any(|e| matches!(e, Event::ExhaustivePass { .. })));
        assert!(r.metrics.success);
    }

    #[test]
    fn godhs_plus_chooses_each_look_by_its_index_and_updates_its_belief_after_a_miss() {
        let prefer = vec!["counter", "table", "cabinet", "top"];
        let r = search_with(Faults::default(), Strategy::GodhsPlus, "orange", &Prefer(prefer), 0);
        let beliefs: Vec<(String, String, f64, f64, f64, f64, f64)> = r
            .trace
            .iter()
            .filter_map(|e| match e {
                Event::Belief { carrier, feature, p, miss, cost_s, index, mass, .. } => {
                    Some((carrier.clone(), feature.clone(), *p, *miss, *cost_s, *index, *mass))
                }
                _ => None,
            })
            .collect();
        // Every look was a belief's choice, in the same order.
        let chosen: Vec<(String, String)> =
            beliefs.iter().map(|b| (b.0.clone(), b.1.clone())).collect();
        assert_eq!(units(&r), chosen);
        for (_, _, p, miss, cost_s, index, mass) in &beliefs {
            assert!((0.0..=1.0).contains(p) && (0.0..=1.0).contains(mass) && *cost_s > 0.0);
            assert!((index - p * (1.0 - miss) / cost_s).abs() <= 1e-5 * index.max(1.0));
        }
        // After each miss the mass still in play shrinks.
        assert!(beliefs.windows(2).all(|w| w[1].6 < w[0].6), "{beliefs:?}");
        // Unit by unit, not carrier by carrier: the second look leaves the first carrier while
        // it still has features to look at.
        assert_eq!(chosen[0].0, "counter");
        assert_ne!(chosen[1].0, "counter");
        assert!(chosen[2..].iter().any(|(c, _)| c == "counter"));
        assert!(r.metrics.success);
    }
}

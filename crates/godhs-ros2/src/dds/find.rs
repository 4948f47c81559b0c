//! `find_object`: the search offered as a ROS 2 action (`godhs_interfaces/action/FindObject`),
//! with RViz markers.
//!
//! One goal at a time: a goal that comes while a search runs, or with an empty target or an
//! unknown strategy, is rejected. The search runs on the serving thread; each event of its trace
//! is sent as feedback (the level being searched: room, carrier, feature, item) and drawn as
//! markers, as it is made.

use std::time::Instant;

use futures::FutureExt;
use godhs_msgs::{
    FindObjectFeedback, FindObjectGoal, FindObjectResult, MarkerArray, Point, RosMessage,
};
use godhs_robot::Robot;
use godhs_search::{Event, Outcome, SearchObserver, SearchReport, Strategy};
use ros2_client::action::GoalEndStatus;
use ros2_client::{ActionTypeName, AsyncActionServer, Publisher};

use super::{
    action_server_qos, mapping, node, ros_name, setup, stream_qos, type_name, Ros2Error, Ros2Robot,
};
use crate::settings::Ros2Settings;

/// How long a client still takes feedback after the result came: feedback and result travel
/// on different topics, which DDS does not order, so the last feedback may come a little after
/// the result (seen once in the interop tests over loopback). A wait, not a deadline: each
/// feedback that comes restarts it.
const FEEDBACK_GRACE_S: f64 = 0.3;

type FindServer = AsyncActionServer<FindObjectGoal, FindObjectResult, FindObjectFeedback>;

/// What serving `find_object` did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FindReport {
    /// Goals taken, and of them rejected.
    pub goals: (usize, usize),
    /// Feedback messages sent.
    pub feedback: usize,
    /// Wall seconds from the first goal's acceptance to its first feedback.
    pub first_feedback_s: Option<f64>,
}

/// The feedback an event gives, if any.
pub fn feedback_of(e: &Event) -> Option<FindObjectFeedback> {
    let fb = |level: &str, t_s: f64, room: &str, carrier: &str, feature: &str, event: String| {
        FindObjectFeedback {
            level: level.to_owned(),
            room: room.to_owned(),
            carrier: carrier.to_owned(),
            feature: feature.to_owned(),
            t_s,
            event,
        }
    };
    Some(match e {
        Event::EnterRoom { t_s, room, room_type } => fb(
            "room",
            *t_s,
            &format!("{room} ({room_type})"),
            "",
            "",
            format!("entering room {room}, a {room_type}"),
        ),
        Event::Scan { t_s, carrier, label, points } => {
            fb("carrier", *t_s, "", carrier, "", format!("scanned the {label} ({points} points)"))
        }
        Event::Plan { t_s, carrier, feature, views, .. } => fb(
            "feature",
            *t_s,
            "",
            carrier,
            feature,
            format!("planned {views} views of its {feature}"),
        ),
        Event::View { t_s, carrier, feature, detections, .. } => {
            fb("feature", *t_s, "", carrier, feature, format!("a view: {detections} detections"))
        }
        Event::Skip { t_s, carrier, feature, reason } => {
            fb("feature", *t_s, "", carrier, feature, format!("skipped: {reason}"))
        }
        Event::Found { t_s, label, carrier, feature, .. } => {
            fb("item", *t_s, "", carrier, feature, format!("found the {label}"))
        }
        _ => return None,
    })
}

/// The action's result for a search's report.
pub fn result_of(r: &SearchReport) -> FindObjectResult {
    let m = &r.metrics;
    let mut out = FindObjectResult {
        found: m.success,
        outcome: r.outcome.name().to_owned(),
        search_time_s: m.time.total_s,
        base_path_m: m.base_path_m,
        views: u32::try_from(m.views).unwrap_or(u32::MAX),
        reasoner_calls: u32::try_from(m.reasoner_calls).unwrap_or(u32::MAX),
        osr: m.osr,
        metrics_json: serde_json::to_string(m).unwrap_or_default(),
        ..Default::default()
    };
    match &r.outcome {
        Outcome::Found { position, carrier, feature, .. } => {
            out.carrier = carrier.clone();
            out.feature = feature.clone();
            out.position = Point { x: position[0], y: position[1], z: position[2] };
        }
        Outcome::RobotFault { reason } => out.reason = reason.clone(),
        Outcome::BudgetExhausted { budget } => out.reason = budget.clone(),
        _ => {}
    }
    out
}

/// Draws each event of a search as RViz markers on the markers topic, as it is made (what
/// `godhs ros2 search` shows in RViz; `FindObjectServer` draws the same).
pub struct MarkerObserver {
    markers: Publisher<MarkerArray>,
    drawn: godhs_record::Markers,
    frame: String,
    _node: ros2_client::Node,
}

fn markers_publisher(
    node: &mut ros2_client::Node,
    settings: &Ros2Settings,
) -> Result<Publisher<MarkerArray>, Ros2Error> {
    let qos = stream_qos(100);
    let t = node
        .create_topic(&ros_name(&settings.markers_topic)?, type_name(MarkerArray::TYPE_NAME), &qos)
        .map_err(setup("markers topic"))?;
    node.create_publisher(&t, Some(qos)).map_err(setup("markers publisher"))
}

impl MarkerObserver {
    /// A publisher of markers on `settings.markers_topic`.
    pub fn new(settings: &Ros2Settings) -> Result<MarkerObserver, Ros2Error> {
        let mut node = node(settings, "markers")?;
        let markers = markers_publisher(&mut node, settings)?;
        Ok(MarkerObserver {
            markers,
            drawn: godhs_record::Markers::default(),
            frame: settings.map_frame.clone(),
            _node: node,
        })
    }
}

fn draw(
    drawn: &mut godhs_record::Markers,
    p: &Publisher<MarkerArray>,
    frame: &str,
    e: &Event,
    robot: &dyn Robot,
) {
    if let Some(mut m) = drawn.on_event(e, robot, robot.time_s()) {
        for x in &mut m.markers {
            x.header.frame_id = frame.to_owned();
        }
        let _ = p.publish(m);
    }
}

impl SearchObserver for MarkerObserver {
    fn event(&mut self, event: &Event, robot: &dyn Robot) {
        draw(&mut self.drawn, &self.markers, &self.frame, event, robot);
    }
}

/// Sends each event as feedback and markers, as the search makes it.
struct Relay<'a> {
    server: &'a FindServer,
    goal: ros2_client::action::ExecutingGoalHandle<FindObjectGoal>,
    markers: &'a Publisher<MarkerArray>,
    drawn: godhs_record::Markers,
    frame: String,
    sent: usize,
    first: Option<Instant>,
}

impl SearchObserver for Relay<'_> {
    fn event(&mut self, event: &Event, robot: &dyn Robot) {
        if let Some(fb) = feedback_of(event) {
            if smol::block_on(self.server.publish_feedback(self.goal.clone(), fb)).is_ok() {
                self.sent += 1;
                self.first.get_or_insert_with(Instant::now);
            }
        }
        draw(&mut self.drawn, self.markers, &self.frame, event, robot);
    }
}

/// The search as a ROS 2 action, over `robot`.
pub struct FindObjectServer {
    server: FindServer,
    markers: Publisher<MarkerArray>,
    settings: Ros2Settings,
    _node: ros2_client::Node,
    report: FindReport,
}

impl FindObjectServer {
    /// Offers `find_object` under `settings` (its name: `find_object_action`).
    pub fn new(settings: Ros2Settings) -> Result<FindObjectServer, Ros2Error> {
        let mut node = node(&settings, "find_object")?;
        let server = AsyncActionServer::new(
            node.create_action_server(
                mapping(settings.mapping),
                &ros_name(&settings.find_object_action)?,
                &ActionTypeName::new("godhs_interfaces", "FindObject"),
                action_server_qos(),
            )
            .map_err(setup("find_object server"))?,
        );
        let qos = stream_qos(100);
        let t = node
            .create_topic(
                &ros_name(&settings.markers_topic)?,
                type_name(MarkerArray::TYPE_NAME),
                &qos,
            )
            .map_err(setup("markers topic"))?;
        let markers = node.create_publisher(&t, Some(qos)).map_err(setup("markers publisher"))?;
        Ok(FindObjectServer {
            server,
            markers,
            settings,
            _node: node,
            report: FindReport::default(),
        })
    }

    /// Serves goals for `max_wall_s` of wall time (`None`: until the process ends), each run by
    /// `search(robot, target, strategy, observer)`.
    pub fn serve<F>(
        &mut self,
        robot: &mut Ros2Robot,
        max_wall_s: Option<f64>,
        mut search: F,
    ) -> FindReport
    where
        F: FnMut(
            &mut Ros2Robot,
            &str,
            Strategy,
            &mut dyn SearchObserver,
        ) -> Result<SearchReport, String>,
    {
        let start = Instant::now();
        smol::block_on(async {
            loop {
                let left = max_wall_s.map(|m| m - start.elapsed().as_secs_f64());
                if left.is_some_and(|l| l <= 0.0) {
                    break;
                }
                let wait =
                    std::time::Duration::from_secs_f64(left.unwrap_or(3600.0).clamp(0.0, 3600.0));
                let next = {
                    let goal = self.server.receive_new_goal().fuse();
                    let timer = smol::Timer::after(wait).fuse();
                    futures::pin_mut!(goal, timer);
                    futures::select! {
                        g = goal => g.ok(),
                        _ = timer => None,
                    }
                };
                let Some(handle) = next else { continue };
                self.report.goals.0 += 1;
                let goal = self.server.get_new_goal(handle.clone()).unwrap_or_default();
                let strategy = if goal.strategy.trim().is_empty() {
                    Ok(Strategy::Godhs)
                } else {
                    Strategy::parse(goal.strategy.trim())
                };
                let (Ok(strategy), false) = (strategy, goal.target.trim().is_empty()) else {
                    self.report.goals.1 += 1;
                    let _ = self.server.reject_goal(handle).await;
                    continue;
                };
                let Ok(accepted) = self.server.accept_goal(handle).await else { continue };
                let accepted_at = Instant::now();
                let Ok(executing) = self.server.start_executing_goal(accepted).await else {
                    continue;
                };
                let mut relay = Relay {
                    server: &self.server,
                    goal: executing.clone(),
                    markers: &self.markers,
                    drawn: godhs_record::Markers::default(),
                    frame: self.settings.map_frame.clone(),
                    sent: 0,
                    first: None,
                };
                let outcome = search(robot, goal.target.trim(), strategy, &mut relay);
                let (sent, first) = (relay.sent, relay.first);
                self.report.feedback += sent;
                if self.report.first_feedback_s.is_none() {
                    self.report.first_feedback_s = first.map(|f| (f - accepted_at).as_secs_f64());
                }
                let (status, result) = match outcome {
                    Ok(r) => (GoalEndStatus::Succeeded, result_of(&r)),
                    Err(e) => (
                        GoalEndStatus::Aborted,
                        FindObjectResult {
                            outcome: "error".into(),
                            reason: e,
                            ..Default::default()
                        },
                    ),
                };
                let _ = self.server.send_result_response(executing, status, result).await;
            }
        });
        self.report.clone()
    }
}

/// What one `find_object` goal gave its caller.
#[derive(Debug, Clone, PartialEq)]
pub struct FindDone {
    /// The result.
    pub result: FindObjectResult,
    /// Wall seconds from sending the goal to the first feedback.
    pub first_feedback_s: Option<f64>,
    /// Wall seconds from sending the goal to the result.
    pub wall_s: f64,
}

/// Sends one `find_object` goal and waits (at most `timeout_s`) for its result, handing each
/// feedback to `on_feedback` as it comes, including feedback that comes just after the result
/// (within [`FEEDBACK_GRACE_S`]).
pub fn find_object(
    settings: &Ros2Settings,
    goal: FindObjectGoal,
    timeout_s: f64,
    mut on_feedback: impl FnMut(&FindObjectFeedback),
) -> Result<FindDone, Ros2Error> {
    use futures::StreamExt;
    let mut node = node(settings, "find_object_client")?;
    let client = node
        .create_action_client::<FindObjectGoal, FindObjectResult, FindObjectFeedback>(
            mapping(settings.mapping),
            &ros_name(&settings.find_object_action)?,
            &ActionTypeName::new("godhs_interfaces", "FindObject"),
            super::action_client_qos(),
        )
        .map_err(setup("find_object client"))?;
    let name = settings.find_object_action.clone();
    let t0 = Instant::now();
    let timeout = |what: &str, after_s: f64| Ros2Error::Timeout {
        topic: name.clone(),
        timeout_s: after_s,
        fix: format!("{what}; is `godhs ros2 serve` running on this ROS_DOMAIN_ID?"),
    };
    let answer_s = settings.response_timeout_s;
    super::within(answer_s, client.goal_client().wait_for_service(&node))
        .ok_or_else(|| timeout("no find_object server was discovered", answer_s))?;
    let sent = super::within(answer_s, client.async_send_goal(goal))
        .ok_or_else(|| timeout("the goal was not answered", answer_s))?
        .map_err(|e| Ros2Error::Setup(format!("{name}: {e:?}")))?;
    let (id, response) = sent;
    if !response.accepted {
        return Err(Ros2Error::Setup(format!(
            "{name} rejected the goal (an empty target, an unknown strategy, or a search already running)"
        )));
    }
    let feedback = client.feedback_stream(id).fuse();
    let result = client.async_request_result(id).fuse();
    futures::pin_mut!(feedback, result);
    let mut first = None;
    let mut take = |fb: &FindObjectFeedback| {
        first.get_or_insert_with(|| t0.elapsed().as_secs_f64());
        on_feedback(fb);
    };
    let waiting = Instant::now();
    let outcome = super::within(timeout_s, async {
        loop {
            futures::select! {
                fb = feedback.select_next_some() => {
                    if let Ok(fb) = fb {
                        take(&fb);
                    }
                }
                r = result => break r,
            }
        }
    })
    .ok_or_else(|| timeout("no result in time", timeout_s))?;
    // Feedback and result travel on different topics, which DDS does not order: the last
    // feedback (the find) may land after the result. Take what is still in flight, within the
    // same `timeout_s`.
    while waiting.elapsed().as_secs_f64() < timeout_s {
        match super::within(FEEDBACK_GRACE_S, feedback.next()) {
            Some(Some(Ok(fb))) => take(&fb),
            Some(Some(Err(_))) => {}
            Some(None) | None => break,
        }
    }
    let (_, result) = outcome
        .map_err(|e| Ros2Error::Setup(format!("{name}: the result could not be read: {e:?}")))?;
    Ok(FindDone { result, first_feedback_s: first, wall_s: t0.elapsed().as_secs_f64() })
}

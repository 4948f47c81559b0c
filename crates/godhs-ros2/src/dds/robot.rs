//! `Ros2Robot`: godhs's [`Robot`] over a robot's standard ROS 2 interfaces.
//!
//! A listener thread keeps the latest of every topic (map, tracked carriers, carrier clouds,
//! tf, joint states, clock, camera views), each message checked ([`crate::convert`]) and a
//! refused one kept as a problem, never used. The robot's actions are calls from the search's
//! thread, each bounded by its timeout: a navigation or arm goal that is rejected, aborted or
//! unanswered is the trait's typed error, and the search goes on with its next unit. After an
//! action succeeds, the robot waits (bounded) until the state topics show its effect: the base
//! at the goal, the joints at the commanded ones, a camera view stamped no earlier than the
//! motion's end.

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use futures::StreamExt;
use godhs_msgs::{
    Clock, Detection3DArray, FollowJointTrajectoryFeedback, FollowJointTrajectoryGoal,
    FollowJointTrajectoryResult, JointState, JointTrajectory, JointTrajectoryPoint,
    NavigateToPoseFeedback, NavigateToPoseGoal, NavigateToPoseResult, OccupancyGrid, PathMsg,
    PointCloud2, PoseStamped, RosMessage, SetCarrierOpenRequest, SetCarrierOpenResponse, TfMessage,
};
use godhs_robot::{
    arm_base_in_world, camera_from_hand, ActionError, ArmCollisionModel, CameraPose,
    CarrierObservation, CarrierSighting, Detection, DoorSighting, ExploreOutcome, ExploreStep,
    LogEntry, NavError, OccupancyMap, PandaModel, Robot, RobotSpec, Travel, HOME_JOINTS,
};
use godhs_scene::{Point2, Point3, Pose2};
use ros2_client::action::GoalStatusEnum;
use ros2_client::{ActionClient, ActionTypeName, Client, ServiceTypeName, Subscription};

use super::{
    action_client_qos, latched_qos, mapping, node, ros_name, setup, stream_qos, type_name, within,
    Ros2Error,
};
use crate::convert::{
    base_of_tf, box_surface, detections_of, joints_of, map_of_grid, points_in_box, seconds_of,
    sightings_of, time_of,
};
use crate::settings::Ros2Settings;

/// How close the base must come to a navigation goal for the robot to take it as reached once
/// the action succeeded, metres (Nav2's default goal checker tolerance is 0.25 m).
pub const ARRIVED_M: f64 = 0.25;

/// How close the joints must come to a commanded configuration, radians.
pub const JOINTS_REACHED_RAD: f64 = 0.01;

/// Wall seconds the robot waits for the state topics to show an action's effect.
pub const SETTLE_S: f64 = 2.0;

/// Wall seconds the robot waits, once its map, carriers, pose and joints are in, for the rest of
/// what a robot sends at start (the route driven, a later map): the route is optional, so it is
/// not waited for by name.
pub const TRAIL_WAIT_S: f64 = 0.2;

/// Wall seconds of silence on every topic after which a robot whose goal went unanswered is
/// taken as gone: a running robot publishes tf and its clock at 10 Hz or more.
pub const LOST_SILENCE_S: f64 = 1.0;

/// The latest of every topic.
#[derive(Default)]
struct Latest {
    map: Option<OccupancyMap>,
    carriers: Vec<CarrierSighting>,
    doors: Vec<DoorSighting>,
    have_carriers: bool,
    cloud: Vec<[f64; 3]>,
    trail: Vec<Point2>,
    base: Option<(f64, Pose2)>,
    joints: Option<[f64; 7]>,
    clock_s: f64,
    view: Option<(f64, Detection3DArray)>,
    problems: Vec<String>,
    messages: usize,
    bytes: usize,
    last_at: Option<Instant>,
}

type Shared = Arc<Mutex<Latest>>;

/// A robot on ROS 2.
pub struct Ros2Robot {
    settings: Ros2Settings,
    spec: RobotSpec,
    panda: PandaModel,
    collision: ArmCollisionModel,
    latest: Shared,
    nav: ActionClient<NavigateToPoseGoal, NavigateToPoseResult, NavigateToPoseFeedback>,
    arm: ActionClient<
        FollowJointTrajectoryGoal,
        FollowJointTrajectoryResult,
        FollowJointTrajectoryFeedback,
    >,
    open: Option<Client<SetCarrierOpenRequest, SetCarrierOpenResponse>>,
    _node: ros2_client::Node,
    // What the search reads by reference, refreshed from `latest` at every action.
    map: OccupancyMap,
    pose: Pose2,
    joints: [f64; 7],
    time_s: f64,
    trail: Vec<Point2>,
    path_m: f64,
    log: Vec<LogEntry>,
    motion_end_s: f64,
    lost: Option<String>,
    goals: GoalCounts,
}

/// Goals and requests sent to the robot, and of them the ones that failed (rejected, aborted,
/// cancelled, unanswered, refused).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct GoalCounts {
    /// `navigate_to_pose` goals: sent, failed.
    pub navigation: [usize; 2],
    /// `follow_joint_trajectory` goals: sent, failed.
    pub arm: [usize; 2],
    /// Open service requests: sent, failed.
    pub open: [usize; 2],
}

fn subscribe<T: RosMessage + ros2_client::Message + 'static>(
    node: &mut ros2_client::Node,
    topic: &str,
    qos: ros2_client::QosProfile,
) -> Result<Subscription<T>, Ros2Error> {
    let t = node
        .create_topic(&ros_name(topic)?, type_name(T::TYPE_NAME), &qos)
        .map_err(setup("topic"))?;
    node.create_subscription(&t, Some(qos)).map_err(setup("subscription"))
}

impl Ros2Robot {
    /// Connects to the robot's graph and waits (at most `map_timeout_s`) for its map, its
    /// tracked carriers, its pose and its joints.
    pub fn connect(settings: Ros2Settings, spec: RobotSpec) -> Result<Ros2Robot, Ros2Error> {
        let panda = PandaModel::load().map_err(setup("arm model"))?;
        let collision = ArmCollisionModel::load(panda.chain(), &spec.base)
            .map_err(setup("arm collision model"))?;
        let mut node = node(&settings, "search")?;
        let s = &settings;
        let kept = if s.map_transient_local {
            latched_qos()
        } else {
            latched_qos().durability(ros2_client::qos::Durability::Volatile)
        };
        let sensor = |depth: usize| {
            if s.sensors_reliable {
                stream_qos(depth)
            } else {
                stream_qos(depth).reliability_best_effort()
            }
        };
        let subs = Subs {
            map: subscribe(&mut node, &s.map_topic, kept.clone())?,
            carriers: subscribe(&mut node, &s.carriers_topic, kept.clone())?,
            clouds: subscribe(&mut node, &s.carrier_clouds_topic, kept.clone())?,
            tf: subscribe(&mut node, &s.tf_topic, sensor(100))?,
            tf_static: subscribe(&mut node, &s.tf_static_topic, latched_qos())?,
            joints: subscribe(&mut node, &s.joint_states_topic, sensor(10))?,
            clock: subscribe(&mut node, &s.clock_topic, sensor(1))?,
            views: subscribe(&mut node, &s.detections_topic, sensor(10))?,
            trail: subscribe(&mut node, &s.trail_topic, kept)?,
        };
        let m = mapping(s.mapping);
        let nav = node
            .create_action_client(
                m,
                &ros_name(&s.navigate_action)?,
                &ActionTypeName::new("nav2_msgs", "NavigateToPose"),
                action_client_qos(),
            )
            .map_err(setup("navigate_to_pose client"))?;
        let arm = node
            .create_action_client(
                m,
                &ros_name(&s.arm_action)?,
                &ActionTypeName::new("control_msgs", "FollowJointTrajectory"),
                action_client_qos(),
            )
            .map_err(setup("follow_joint_trajectory client"))?;
        let open = match &s.open_service {
            None => None,
            Some(name) => {
                let (req, resp) = super::service_qos_pair();
                Some(
                    node.create_client(
                        m,
                        &ros_name(name)?,
                        &ServiceTypeName::new("godhs_interfaces", "SetCarrierOpen"),
                        req,
                        resp,
                    )
                    .map_err(setup("open service client"))?,
                )
            }
        };
        let latest: Shared = Arc::default();
        let l = latest.clone();
        let st = settings.clone();
        std::thread::Builder::new()
            .name("godhs-ros2-listen".into())
            .spawn(move || listen(st, l, subs))
            .map_err(setup("listener thread"))?;
        let deadline = Instant::now() + Duration::from_secs_f64(settings.map_timeout_s);
        loop {
            let missing = {
                let g = latest.lock().map_err(|_| Ros2Error::Setup("listener failed".into()))?;
                [
                    (
                        g.map.is_none(),
                        s.map_topic.as_str(),
                        "is the map server (or the robot's SLAM) running, on this ROS_DOMAIN_ID?",
                    ),
                    (
                        g.base.is_none(),
                        s.tf_topic.as_str(),
                        "publish the map -> base transform (ros2.map_frame, ros2.base_frame)",
                    ),
                    (
                        g.joints.is_none(),
                        s.joint_states_topic.as_str(),
                        "publish the arm's joint states with ros2.joint_names",
                    ),
                    (
                        !g.have_carriers,
                        s.carriers_topic.as_str(),
                        "run the perception that tracks carriers (see docs/ros2.md)",
                    ),
                    (
                        !service_found(&nav, &node),
                        s.navigate_action.as_str(),
                        "start Nav2's bt_navigator (or name its action in ros2.navigate_action)",
                    ),
                    (
                        !service_found(&arm, &node),
                        s.arm_action.as_str(),
                        "start the arm's joint trajectory controller (or name it in ros2.arm_action)",
                    ),
                ]
                .into_iter()
                .find(|(m, _, _)| *m)
                .map(|(_, t, f)| (t.to_owned(), f.to_owned()))
            };
            match missing {
                None => break,
                Some((topic, fix)) if Instant::now() >= deadline => {
                    return Err(Ros2Error::Timeout {
                        topic,
                        timeout_s: settings.map_timeout_s,
                        fix,
                    });
                }
                Some(_) => std::thread::sleep(Duration::from_millis(20)),
            }
        }
        let mut robot = Ros2Robot {
            settings,
            spec,
            panda,
            collision,
            latest,
            nav,
            arm,
            open,
            _node: node,
            map: OccupancyMap::new(godhs_robot::GridGeometry {
                x0: 0.0,
                y0: 0.0,
                resolution_m: 0.05,
                width: 1,
                height: 1,
            }),
            pose: Pose2::new(0.0, 0.0, 0.0),
            joints: HOME_JOINTS,
            time_s: 0.0,
            trail: Vec::new(),
            path_m: 0.0,
            log: Vec::new(),
            motion_end_s: 0.0,
            lost: None,
            goals: GoalCounts::default(),
        };
        // Where the base drove before (its odometry, where the robot gives it), then here.
        std::thread::sleep(Duration::from_secs_f64(TRAIL_WAIT_S));
        robot.refresh();
        let before = robot.latest.lock().map(|g| g.trail.clone()).unwrap_or_default();
        robot.trail = before;
        robot.trail.push(robot.pose.position());
        Ok(robot)
    }

    /// Messages received so far, and the ones refused.
    pub fn received(&self) -> (usize, Vec<String>) {
        self.latest.lock().map(|g| (g.messages, g.problems.clone())).unwrap_or_default()
    }

    /// The goals sent so far and how many failed.
    pub fn goals(&self) -> GoalCounts {
        self.goals
    }

    /// The CDR size of the messages received so far, bytes (payloads, without RTPS headers).
    pub fn received_bytes(&self) -> usize {
        self.latest.lock().map(|g| g.bytes).unwrap_or_default()
    }

    /// After a request went unanswered: takes the robot as gone when nothing has come from it
    /// for [`LOST_SILENCE_S`].
    fn check_lost(&mut self, what: &str) {
        let silent = self
            .latest
            .lock()
            .map(|g| g.last_at.map_or(f64::INFINITY, |t| t.elapsed().as_secs_f64()))
            .unwrap_or(f64::INFINITY);
        if silent > LOST_SILENCE_S && self.lost.is_none() {
            self.lost = Some(format!(
                "{what} went unanswered and nothing has come from the robot for {silent:.1} s"
            ));
        }
    }

    /// Copies the latest state into what the search reads.
    fn refresh(&mut self) {
        let Ok(g) = self.latest.lock() else { return };
        if let Some(m) = &g.map {
            self.map = m.clone();
        }
        if let Some((_, p)) = g.base {
            let here = p.position();
            if let Some(last) = self.trail.last().copied() {
                if last.distance(here) > 1e-9 {
                    self.path_m += last.distance(here);
                    self.trail.push(here);
                }
            }
            self.pose = p;
        }
        if let Some(q) = g.joints {
            self.joints = q;
        }
        self.time_s = if self.settings.use_sim_time { g.clock_s } else { wall_now() };
    }

    /// Waits (at most [`SETTLE_S`]) until `done` holds of the latest state, then refreshes.
    fn settle(&mut self, done: impl Fn(&Latest) -> bool) {
        let deadline = Instant::now() + Duration::from_secs_f64(SETTLE_S);
        while Instant::now() < deadline {
            if self.latest.lock().map(|g| done(&g)).unwrap_or(true) {
                break;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        self.refresh();
    }

    fn record(&mut self, action: &str, t0: f64, base_m: f64, detail: String) {
        self.log.push(LogEntry {
            t_s: t0,
            action: action.to_owned(),
            cost_s: self.time_s - t0,
            base_m,
            detail,
        });
    }
}

/// The robot's topics the listener reads.
struct Subs {
    map: Subscription<OccupancyGrid>,
    carriers: Subscription<Detection3DArray>,
    clouds: Subscription<PointCloud2>,
    tf: Subscription<TfMessage>,
    tf_static: Subscription<TfMessage>,
    joints: Subscription<JointState>,
    clock: Subscription<Clock>,
    views: Subscription<Detection3DArray>,
    trail: Subscription<PathMsg>,
}

/// Seconds since the Unix epoch (the robot's time when it runs without `/clock`).
fn wall_now() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs_f64())
        .unwrap_or(0.0)
}

fn listen(s: Ros2Settings, latest: Shared, subs: Subs) {
    let Subs { map, carriers, clouds, tf, tf_static, joints: js, clock, views, trail } = subs;
    enum In {
        Map(OccupancyGrid),
        Carriers(Detection3DArray),
        Cloud(PointCloud2),
        Tf(TfMessage),
        Joints(JointState),
        Clock(Clock),
        View(Detection3DArray),
        Trail(PathMsg),
        Broken(String),
    }
    fn of<T: RosMessage>(
        r: Result<(T, ros2_client::MessageInfo), ros2_client::ReadError>,
        f: fn(T) -> In,
    ) -> (usize, In) {
        match r {
            Ok((m, _)) => (godhs_msgs::encode(&m).map(|b| b.len()).unwrap_or(0), f(m)),
            Err(e) => (0, In::Broken(format!("{e:?}"))),
        }
    }
    let streams = futures::stream::select_all(vec![
        map.async_stream().map(|r| of(r, In::Map)).boxed(),
        carriers.async_stream().map(|r| of(r, In::Carriers)).boxed(),
        clouds.async_stream().map(|r| of(r, In::Cloud)).boxed(),
        tf.async_stream().map(|r| of(r, In::Tf)).boxed(),
        tf_static.async_stream().map(|r| of(r, In::Tf)).boxed(),
        js.async_stream().map(|r| of(r, In::Joints)).boxed(),
        clock.async_stream().map(|r| of(r, In::Clock)).boxed(),
        views.async_stream().map(|r| of(r, In::View)).boxed(),
        trail.async_stream().map(|r| of(r, In::Trail)).boxed(),
    ]);
    smol::block_on(streams.for_each(|(bytes, msg)| {
        let Ok(mut g) = latest.lock() else { return futures::future::ready(()) };
        g.messages += 1;
        g.bytes += bytes;
        if !s.use_sim_time {
            g.clock_s = wall_now();
        }
        g.last_at = Some(Instant::now());
        let result: Result<(), String> = match msg {
            In::Map(m) => map_of_grid(&m, &s.map_frame, &s.map_topic)
                .map(|m| g.map = Some(m))
                .map_err(|e| e.to_string()),
            In::Carriers(m) => sightings_of(&m, &s.map_frame, &s.carriers_topic)
                .map(|(c, d)| {
                    g.carriers = c;
                    g.doors = d;
                    g.have_carriers = true;
                })
                .map_err(|e| e.to_string()),
            In::Cloud(c) => c
                .points()
                .map(|p| g.cloud = p)
                .map_err(|e| format!("{}: {e}", s.carrier_clouds_topic)),
            In::Tf(t) => base_of_tf(&t, &s.map_frame, &s.base_frame, &s.tf_topic)
                .map(|b| {
                    if let Some(b) = b {
                        g.base = Some(b);
                    }
                })
                .map_err(|e| e.to_string()),
            In::Joints(j) => joints_of(&j, &s.joint_names, &s.joint_states_topic)
                .map(|q| {
                    if let Some(q) = q {
                        g.joints = Some(q);
                    }
                })
                .map_err(|e| e.to_string()),
            In::Clock(c) => {
                if s.use_sim_time {
                    g.clock_s = g.clock_s.max(seconds_of(c.clock));
                }
                Ok(())
            }
            In::View(v) => {
                g.view = Some((seconds_of(v.header.stamp), v));
                Ok(())
            }
            In::Trail(p) => {
                let pts: Vec<Point2> = p
                    .poses
                    .iter()
                    .map(|q| Point2::new(q.pose.position.x, q.pose.position.y))
                    .filter(|q| q.x.is_finite() && q.y.is_finite())
                    .collect();
                if p.header.frame_id == s.map_frame {
                    g.trail = pts;
                    Ok(())
                } else {
                    Err(format!(
                        "{}: the path is in frame `{}`, not `{}`",
                        s.trail_topic, p.header.frame_id, s.map_frame
                    ))
                }
            }
            In::Broken(e) => Err(format!("a message could not be read: {e}")),
        };
        if let Err(e) = result {
            if g.problems.len() < 100 {
                g.problems.push(e);
            }
        }
        futures::future::ready(())
    }));
}

/// Whether the action's goal service has been discovered.
fn service_found<G, R, F>(client: &ActionClient<G, R, F>, node: &ros2_client::Node) -> bool
where
    G: ros2_client::Message + Clone + 'static,
    R: ros2_client::Message + Clone + 'static,
    F: ros2_client::Message,
{
    within(0.001, client.goal_client().wait_for_service(node)).is_some()
}

/// The outcome of one action goal.
enum GoalOutcome<R> {
    Rejected,
    Done(GoalStatusEnum, R),
    NoAnswer(&'static str),
}

fn run_goal<G, R, F>(
    client: &ActionClient<G, R, F>,
    goal: G,
    response_s: f64,
    run_s: f64,
) -> GoalOutcome<R>
where
    G: ros2_client::Message + Clone + 'static,
    R: ros2_client::Message + Clone + 'static,
    F: ros2_client::Message + 'static,
{
    let Some(sent) = within(response_s, client.async_send_goal(goal)) else {
        return GoalOutcome::NoAnswer("the goal was not answered");
    };
    let Ok((id, response)) = sent else {
        return GoalOutcome::NoAnswer("the goal could not be sent");
    };
    if !response.accepted {
        return GoalOutcome::Rejected;
    }
    match within(run_s, client.async_request_result(id)) {
        None => {
            let _ = client.cancel_goal(id);
            GoalOutcome::NoAnswer("no result in time (the goal was cancelled)")
        }
        Some(Err(_)) => GoalOutcome::NoAnswer("the result could not be read"),
        Some(Ok((status, result))) => GoalOutcome::Done(status, result),
    }
}

impl Robot for Ros2Robot {
    fn spec(&self) -> RobotSpec {
        self.spec
    }

    fn panda(&self) -> &PandaModel {
        &self.panda
    }

    fn arm_collision(&self) -> &ArmCollisionModel {
        &self.collision
    }

    fn pose(&self) -> Pose2 {
        self.pose
    }

    fn joints(&self) -> [f64; 7] {
        self.joints
    }

    fn map(&self) -> &OccupancyMap {
        &self.map
    }

    /// The map is taken as given (module docs of the crate).
    fn explore_step(&mut self) -> ExploreStep {
        self.refresh();
        ExploreStep::Finished(ExploreOutcome::Complete)
    }

    fn carriers(&self) -> Vec<CarrierSighting> {
        self.latest.lock().map(|g| g.carriers.clone()).unwrap_or_default()
    }

    fn doors(&self) -> Vec<DoorSighting> {
        self.latest.lock().map(|g| g.doors.clone()).unwrap_or_default()
    }

    fn navigate_to(&mut self, goal: Pose2) -> Result<Travel, NavError> {
        if ![goal.x, goal.y, goal.yaw_rad].iter().all(|v| v.is_finite()) {
            return Err(NavError::NotFinite);
        }
        if let Some(l) = &self.lost {
            return Err(NavError::Aborted(format!("the robot is lost: {l}")));
        }
        self.refresh();
        let (t0, d0) = (self.time_s, self.path_m);
        let s = &self.settings;
        let msg = NavigateToPoseGoal {
            pose: PoseStamped::planar(&s.map_frame, time_of(t0), goal.x, goal.y, goal.yaw_rad),
            behavior_tree: String::new(),
        };
        let outcome = run_goal(&self.nav, msg, s.response_timeout_s, s.navigation_timeout_s);
        let name = s.navigate_action.clone();
        self.goals.navigation[0] += 1;
        if !matches!(outcome, GoalOutcome::Done(GoalStatusEnum::Succeeded, _)) {
            self.goals.navigation[1] += 1;
        }
        let result = match outcome {
            GoalOutcome::Rejected => Err(NavError::Aborted(format!("{name} rejected the goal"))),
            GoalOutcome::NoAnswer(why) => {
                self.check_lost(&name);
                Err(NavError::Aborted(format!("{name}: {why}")))
            }
            GoalOutcome::Done(GoalStatusEnum::Succeeded, _) => Ok(()),
            GoalOutcome::Done(status, r) => Err(NavError::Aborted(format!(
                "{name} ended {status:?}: {} (code {})",
                r.error_msg, r.error_code
            ))),
        };
        match &result {
            Ok(()) => self.settle(|g| {
                g.base.is_some_and(|(_, p)| p.position().distance(goal.position()) <= ARRIVED_M)
                    && (g.clock_s > t0 || !g.base.is_some_and(|(t, _)| t > t0))
            }),
            Err(_) => self.refresh(),
        }
        self.motion_end_s = self.time_s;
        let travel = Travel { length_m: self.path_m - d0, time_s: self.time_s - t0 };
        match result {
            Ok(()) => {
                self.record(
                    "navigate",
                    t0,
                    travel.length_m,
                    format!("to ({:.2}, {:.2}, {:.2})", goal.x, goal.y, goal.yaw_rad),
                );
                Ok(travel)
            }
            Err(e) => {
                self.record("navigate_failed", t0, travel.length_m, e.to_string());
                Err(e)
            }
        }
    }

    fn move_arm(&mut self, q: [f64; 7]) -> Result<f64, ActionError> {
        self.panda.check_limits(&q)?;
        if let Some(l) = &self.lost {
            return Err(ActionError::Failed(format!("the robot is lost: {l}")));
        }
        self.refresh();
        let t0 = self.time_s;
        // The time the motion takes at the joints' rated speeds, as the trajectory's end.
        let speeds = self.panda.max_speeds();
        let dur = q
            .iter()
            .zip(&self.joints)
            .zip(speeds.iter())
            .map(|((a, b), v)| (a - b).abs() / v)
            .fold(0.0_f64, f64::max)
            * self.spec.time.arm_speed_scale;
        let s = &self.settings;
        let goal = FollowJointTrajectoryGoal {
            trajectory: JointTrajectory {
                header: Default::default(),
                joint_names: s.joint_names.to_vec(),
                points: vec![JointTrajectoryPoint {
                    positions: q.to_vec(),
                    time_from_start: godhs_msgs::Duration {
                        sec: dur.floor() as i32,
                        nanosec: ((dur - dur.floor()) * 1e9) as u32,
                    },
                    ..Default::default()
                }],
            },
            ..Default::default()
        };
        let name = s.arm_action.clone();
        let outcome = run_goal(&self.arm, goal, s.response_timeout_s, s.arm_timeout_s);
        self.goals.arm[0] += 1;
        if !matches!(outcome, GoalOutcome::Done(GoalStatusEnum::Succeeded, _)) {
            self.goals.arm[1] += 1;
        }
        let result = match outcome {
            GoalOutcome::Rejected => {
                Err(ActionError::Failed(format!("{name} rejected the trajectory")))
            }
            GoalOutcome::NoAnswer(why) => {
                self.check_lost(&name);
                Err(ActionError::Failed(format!("{name}: {why}")))
            }
            GoalOutcome::Done(GoalStatusEnum::Succeeded, _) => Ok(()),
            GoalOutcome::Done(_, r)
                if r.error_string.contains("collid") || r.error_string.contains("did not move") =>
            {
                let why = r.error_string.strip_prefix("the arm did not move: ");
                Err(ActionError::Collision(why.unwrap_or(&r.error_string).to_owned()))
            }
            GoalOutcome::Done(status, r) => Err(ActionError::Failed(format!(
                "{name} ended {status:?}: {} (code {})",
                r.error_string, r.error_code
            ))),
        };
        match &result {
            Ok(()) => self.settle(|g| {
                g.joints.is_some_and(|j| {
                    j.iter().zip(&q).all(|(a, b)| (a - b).abs() <= JOINTS_REACHED_RAD)
                }) && (dur <= 0.0 || g.clock_s > t0)
                    && g.view.as_ref().is_some_and(|(t, _)| *t >= g.clock_s - 1e-9)
            }),
            Err(_) => self.refresh(),
        }
        self.motion_end_s = self.time_s;
        match result {
            Ok(()) => {
                self.record("move_arm", t0, 0.0, format!("{q:.3?}"));
                Ok(self.time_s - t0)
            }
            Err(e) => Err(e),
        }
    }

    fn set_open(&mut self, track: &str, open: bool) -> Result<(), ActionError> {
        if self.open.is_none() {
            return Err(ActionError::Unsupported(
                "opening carriers (ros2.open_service is empty)".into(),
            ));
        }
        self.refresh();
        let Some(client) = &self.open else {
            return Err(ActionError::Unsupported("opening carriers".into()));
        };
        let t0 = self.time_s;
        let req = SetCarrierOpenRequest { carrier: track.to_owned(), open };
        let name = self.settings.open_service.clone().unwrap_or_default();
        let answer = within(self.settings.response_timeout_s, client.async_call_service(req));
        fn answer_lost(r: &Result<(), ActionError>) -> bool {
            matches!(r, Err(ActionError::Failed(m)) if m.contains("no answer"))
        }
        let r = match answer {
            None => Err(ActionError::Failed(format!(
                "{name}: no answer within {} s",
                self.settings.response_timeout_s
            ))),
            Some(Err(e)) => Err(ActionError::Failed(format!("{name}: {e:?}"))),
            Some(Ok(resp)) if resp.success => Ok(()),
            Some(Ok(resp)) => Err(ActionError::Failed(format!("{name}: {}", resp.message))),
        };
        self.goals.open[0] += 1;
        if r.is_err() {
            self.goals.open[1] += 1;
        }
        if answer_lost(&r) {
            self.check_lost(&name);
        }
        // The clock moves on while the robot opens; wait for it to be published.
        if r.is_ok() {
            self.settle(|g| g.clock_s > t0);
        } else {
            self.refresh();
        }
        if r.is_ok() {
            self.record(if open { "open" } else { "close" }, t0, 0.0, track.to_owned());
        }
        r
    }

    fn look(&mut self) -> Vec<Detection> {
        if self.lost.is_some() {
            return Vec::new();
        }
        let since = self.motion_end_s;
        let deadline = Instant::now() + Duration::from_secs_f64(self.settings.detection_timeout_s);
        let view = loop {
            let v = self
                .latest
                .lock()
                .ok()
                .and_then(|g| g.view.clone())
                .filter(|(t, _)| *t >= since - 1e-9);
            if v.is_some() || Instant::now() >= deadline {
                break v;
            }
            std::thread::sleep(Duration::from_millis(5));
        };
        self.refresh();
        let t0 = self.time_s;
        let cam = self.camera_pose();
        let tracked = self.carriers();
        let (dets, detail) = match view {
            None => (
                Vec::new(),
                format!(
                    "no view on {} within {} s",
                    self.settings.detections_topic, self.settings.detection_timeout_s
                ),
            ),
            Some((_, msg)) => match detections_of(
                &msg,
                &self.settings.map_frame,
                &cam,
                &tracked,
                &self.settings.detections_topic,
            ) {
                Ok(d) => {
                    let n = d.len();
                    (d, format!("{n} detections"))
                }
                Err(e) => (Vec::new(), format!("view refused: {e}")),
            },
        };
        self.record("look", t0, 0.0, detail);
        dets
    }

    fn camera_pose(&self) -> CameraPose {
        arm_base_in_world(self.pose) * camera_from_hand(self.panda.forward(&self.joints))
    }

    fn focused_scan(
        &mut self,
        track: &str,
        viewpoints: &[Point3],
    ) -> Result<CarrierObservation, ActionError> {
        let _ = viewpoints;
        self.refresh();
        let Some(c) = self.carriers().into_iter().find(|c| c.track == track) else {
            return Err(ActionError::UnknownCarrier(track.to_owned()));
        };
        let g = self.map.geometry;
        let cloud = self
            .latest
            .lock()
            .map(|l| points_in_box(&l.cloud, &c, 2.0 * g.resolution_m))
            .unwrap_or_default();
        let points = if cloud.len() >= 10 { cloud } else { box_surface(&c, g.resolution_m) };
        let set: Vec<usize> =
            points.iter().filter_map(|p| g.index(g.cell_of(Point2::new(p[0], p[1])))).collect();
        let footprint_cells =
            godhs_robot::fill_holes_of_cells(&g, &set).into_iter().map(|k| g.cell(k)).collect();
        let t0 = self.time_s;
        self.record("focused_scan", t0, 0.0, format!("{track}: {} points", points.len()));
        Ok(CarrierObservation {
            track: track.to_owned(),
            points,
            footprint_cells,
            resolution_m: g.resolution_m,
        })
    }

    fn time_s(&self) -> f64 {
        self.time_s
    }

    fn base_path_m(&self) -> f64 {
        self.path_m
    }

    fn trail(&self) -> &[Point2] {
        &self.trail
    }

    fn log(&self) -> &[LogEntry] {
        &self.log
    }

    fn fault(&self) -> Option<String> {
        self.lost.clone()
    }
}

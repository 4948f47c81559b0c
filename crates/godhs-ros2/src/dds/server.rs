//! `SimServer`: the built-in simulator behind a robot's standard ROS 2 interfaces.
//!
//! One task does everything in turn (the simulator is one world): it takes a goal or a request,
//! runs it in the simulator (which takes no wall time), publishes what the robot's sensors then
//! report, and only then answers, so that a client that waits for the answer finds the new pose,
//! joints, clock and camera view already sent. Between requests it republishes tf, joint states
//! and the clock every [`TICK_S`] s of wall time.

use std::time::{Duration, Instant};

use futures::FutureExt;
use godhs_msgs::{
    Clock, Detection3DArray, FollowJointTrajectoryFeedback, FollowJointTrajectoryGoal,
    FollowJointTrajectoryResult, JointState, NavigateToPoseFeedback, NavigateToPoseGoal,
    NavigateToPoseResult, OccupancyGrid, PathMsg, PointCloud2, PoseStamped, RosMessage,
    SetCarrierOpenRequest, SetCarrierOpenResponse, TfMessage, FJT_INVALID_GOAL, FJT_INVALID_JOINTS,
    FJT_SUCCESSFUL, NAV_NONE, NAV_UNKNOWN,
};
use godhs_robot::Robot;
use godhs_scene::Pose2;
use godhs_sim::Simulator;
use ros2_client::action::GoalEndStatus;
use ros2_client::{ActionTypeName, AsyncActionServer, Publisher, Server, ServiceTypeName};

use super::{
    action_server_qos, latched_qos, mapping, node, ros_name, setup, stream_qos, type_name,
    Ros2Error,
};
use crate::convert::{carriers_message, grid_of_map, header, joint_state, view_message};
use crate::settings::Ros2Settings;

/// Wall seconds between republications of tf, joint states and the clock.
pub const TICK_S: f64 = 0.1;

/// How far around the base the carriers whose surfaces a navigation publishes lie, metres.
pub const CLOUD_RADIUS_M: f64 = 2.5;

/// Faults the server plays on purpose, to test a client against them (`godhs sim ros2
/// --fault ...`): goals rejected or aborted by number, the robot vanishing, malformed messages.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Faults {
    /// Navigation goals (counted from 1) to reject.
    pub reject_navigation: Vec<usize>,
    /// Arm goals (counted from 1) to accept and then abort.
    pub abort_arm: Vec<usize>,
    /// After this many goals and requests of any kind, stop answering and publishing.
    pub vanish_after: Option<usize>,
    /// Publish, with every tick, a tf with a NaN pose, a joint state whose arrays disagree and a
    /// route in the unknown frame `odom`.
    pub malformed: bool,
}

impl Faults {
    /// Parses `reject-nav:N`, `abort-arm:N`, `vanish-after:N` and `malformed`.
    pub fn parse(specs: &[String]) -> Result<Faults, String> {
        let mut f = Faults::default();
        for spec in specs {
            let (name, n) = match spec.split_once(':') {
                Some((a, b)) => (a, Some(b)),
                None => (spec.as_str(), None),
            };
            let num = || {
                n.and_then(|v| v.parse::<usize>().ok()).filter(|v| *v > 0).ok_or_else(|| {
                    format!("--fault {spec}: not a goal number\n  fix: count goals from 1, for example {name}:2")
                })
            };
            match name {
                "reject-nav" => f.reject_navigation.push(num()?),
                "abort-arm" => f.abort_arm.push(num()?),
                "vanish-after" => f.vanish_after = Some(num()?),
                "malformed" if n.is_none() => f.malformed = true,
                _ => return Err(format!("--fault {spec}: not a fault\n  fix: reject-nav:N, abort-arm:N, vanish-after:N or malformed")),
            }
        }
        Ok(f)
    }
}

/// What a serving did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ServeReport {
    /// Navigation goals taken, and of them refused or failed.
    pub navigations: (usize, usize),
    /// Arm goals taken, and of them refused or failed.
    pub arm_motions: (usize, usize),
    /// Open requests.
    pub opens: usize,
    /// Messages published.
    pub messages: usize,
    /// Their CDR size, bytes (payloads, without the RTPS headers).
    pub bytes: usize,
    /// Whether it stopped because of `Faults::vanish_after`.
    pub vanished: bool,
}

type NavServer =
    AsyncActionServer<NavigateToPoseGoal, NavigateToPoseResult, NavigateToPoseFeedback>;
type ArmServer = AsyncActionServer<
    FollowJointTrajectoryGoal,
    FollowJointTrajectoryResult,
    FollowJointTrajectoryFeedback,
>;

/// The simulator as a ROS 2 robot.
pub struct SimServer {
    sim: Simulator,
    settings: Ros2Settings,
    _node: ros2_client::Node,
    map: Publisher<OccupancyGrid>,
    tf: Publisher<TfMessage>,
    clock: Publisher<Clock>,
    joints: Publisher<JointState>,
    views: Publisher<Detection3DArray>,
    carriers: Publisher<Detection3DArray>,
    clouds: Publisher<PointCloud2>,
    trail: Publisher<PathMsg>,
    nav: NavServer,
    arm: ArmServer,
    open: Option<Server<SetCarrierOpenRequest, SetCarrierOpenResponse>>,
    report: ServeReport,
    faults: Faults,
}

/// Publishes `msg`; its CDR size where it was sent.
fn send<T: RosMessage + ros2_client::Message>(p: &Publisher<T>, msg: T) -> Option<usize> {
    let bytes = godhs_msgs::encode(&msg).map(|b| b.len()).unwrap_or(0);
    p.publish(msg).ok().map(|()| bytes)
}

fn publisher<T: RosMessage + ros2_client::Message>(
    node: &mut ros2_client::Node,
    topic: &str,
    qos: ros2_client::QosProfile,
) -> Result<Publisher<T>, Ros2Error> {
    let t = node
        .create_topic(&ros_name(topic)?, type_name(T::TYPE_NAME), &qos)
        .map_err(setup("topic"))?;
    node.create_publisher(&t, Some(qos)).map_err(setup("publisher"))
}

impl SimServer {
    /// Serves `sim` (explored already: its map is served as given) under `settings`.
    pub fn new(
        sim: Simulator,
        settings: Ros2Settings,
        faults: Faults,
    ) -> Result<SimServer, Ros2Error> {
        let mut node = node(&settings, "sim")?;
        let s = &settings;
        let map = publisher(&mut node, &s.map_topic, latched_qos())?;
        let tf = publisher(&mut node, &s.tf_topic, stream_qos(100))?;
        let clock = publisher(&mut node, &s.clock_topic, stream_qos(1))?;
        let joints = publisher(&mut node, &s.joint_states_topic, stream_qos(10))?;
        let views = publisher(&mut node, &s.detections_topic, stream_qos(10))?;
        let carriers = publisher(&mut node, &s.carriers_topic, latched_qos())?;
        let clouds = publisher(&mut node, &s.carrier_clouds_topic, latched_qos())?;
        let trail = publisher(&mut node, &s.trail_topic, latched_qos())?;
        let m = mapping(s.mapping);
        let nav = AsyncActionServer::new(
            node.create_action_server(
                m,
                &ros_name(&s.navigate_action)?,
                &ActionTypeName::new("nav2_msgs", "NavigateToPose"),
                action_server_qos(),
            )
            .map_err(setup("navigate_to_pose server"))?,
        );
        let arm = AsyncActionServer::new(
            node.create_action_server(
                m,
                &ros_name(&s.arm_action)?,
                &ActionTypeName::new("control_msgs", "FollowJointTrajectory"),
                action_server_qos(),
            )
            .map_err(setup("follow_joint_trajectory server"))?,
        );
        let open = match &s.open_service {
            None => None,
            Some(name) => {
                let (req, resp) = super::service_qos_pair();
                Some(
                    node.create_server(
                        m,
                        &ros_name(name)?,
                        &ServiceTypeName::new("godhs_interfaces", "SetCarrierOpen"),
                        req,
                        resp,
                    )
                    .map_err(setup("open service"))?,
                )
            }
        };
        let mut server = SimServer {
            sim,
            settings,
            _node: node,
            map,
            tf,
            clock,
            joints,
            views,
            carriers,
            clouds,
            trail,
            nav,
            arm,
            open,
            report: ServeReport::default(),
            faults,
        };
        if !Robot::carriers(&server.sim).is_empty() {
            server.publish_world();
        }
        Ok(server)
    }

    /// Explores with the simulator's LiDAR, publishing the map, tf, the clock and the route after
    /// every frontier goal, and the tracked carriers and doorways once it is over (a client takes
    /// the map as given when they come). Returns the share of the reachable floor mapped and the
    /// simulated time it took.
    pub fn explore(&mut self) -> (f64, f64) {
        let t0 = self.sim.time_s();
        while let godhs_robot::ExploreStep::Drove { .. } = Robot::explore_step(&mut self.sim) {
            let t = self.sim.time_s();
            let grid = grid_of_map(t, Robot::map(&self.sim), &self.settings.map_frame);
            let sent = send(&self.map, grid);
            self.count(sent);
            self.publish_trail();
            self.publish_state();
        }
        self.publish_world();
        let (explored, reachable) = self.sim.exploration_areas();
        let coverage = if reachable > 0.0 { explored / reachable } else { 1.0 };
        (coverage, self.sim.time_s() - t0)
    }

    fn count(&mut self, sent: Option<usize>) {
        if let Some(bytes) = sent {
            self.report.messages += 1;
            self.report.bytes += bytes;
        }
    }

    /// The map, the tracked carriers and doors, and the state.
    fn publish_world(&mut self) {
        let t = self.sim.time_s();
        let frame = self.settings.map_frame.clone();
        let grid = grid_of_map(t, Robot::map(&self.sim), &frame);
        let sent = send(&self.map, grid);
        self.count(sent);
        let msg =
            carriers_message(t, &frame, &Robot::carriers(&self.sim), &Robot::doors(&self.sim));
        let sent = send(&self.carriers, msg);
        self.count(sent);
        self.publish_clouds();
        self.publish_trail();
        self.publish_state();
    }

    /// Where the base has driven, as a path in the map frame.
    fn publish_trail(&mut self) {
        let t = self.sim.time_s();
        let frame = self.settings.map_frame.clone();
        let poses = Robot::trail(&self.sim)
            .iter()
            .map(|p| PoseStamped::planar(&frame, crate::convert::time_of(t), p.x, p.y, 0.0))
            .collect();
        let sent = send(&self.trail, PathMsg { header: header(t, &frame), poses });
        self.count(sent);
    }

    /// Malformed messages beside the good ones (`Faults::malformed`).
    fn publish_malformed(&mut self) {
        let t = self.sim.time_s();
        let mut tf = godhs_record::tf_message(t, self.sim.pose(), None);
        for x in &mut tf.transforms {
            x.header.frame_id = self.settings.map_frame.clone();
            x.child_frame_id = self.settings.base_frame.clone();
            x.transform.translation.x = f64::NAN;
        }
        let mut js = joint_state(t, &self.settings.joint_names, &Robot::joints(&self.sim));
        js.position.pop();
        // A route in a frame the robot's map is not in.
        let odom = PathMsg { header: header(t, "odom"), poses: Vec::new() };
        let sent = send(&self.trail, odom);
        self.count(sent);
        let sent = send(&self.tf, tf);
        self.count(sent);
        let sent = send(&self.joints, js);
        self.count(sent);
    }

    /// tf (map -> base, base -> camera), joint states and the clock.
    fn publish_state(&mut self) {
        let t = self.sim.time_s();
        let s = &self.settings;
        let mut tf = godhs_record::tf_message(t, self.sim.pose(), Some(&self.sim.camera_pose()));
        for x in &mut tf.transforms {
            if x.header.frame_id == godhs_record::MAP_FRAME {
                x.header.frame_id = s.map_frame.clone();
            } else {
                x.header.frame_id = s.base_frame.clone();
            }
            x.child_frame_id = if x.child_frame_id == godhs_record::BASE_FRAME {
                s.base_frame.clone()
            } else {
                s.camera_frame.clone()
            };
        }
        let js = joint_state(t, &s.joint_names, &Robot::joints(&self.sim));
        let clock = Clock { clock: crate::convert::time_of(t) };
        let sent = send(&self.tf, tf);
        self.count(sent);
        let sent = send(&self.joints, js);
        self.count(sent);
        let sent = send(&self.clock, clock);
        self.count(sent);
    }

    /// The surfaces of the tracked carriers near the base, as one cloud in the map frame (what
    /// the base's depth camera sees of them from where it stands).
    fn publish_clouds(&mut self) {
        let here = self.sim.pose().position();
        let near: Vec<String> = Robot::carriers(&self.sim)
            .into_iter()
            .filter(|c| {
                godhs_scene::Point2::new(c.position[0], c.position[1]).distance(here)
                    <= CLOUD_RADIUS_M
            })
            .map(|c| c.track)
            .collect();
        // The camera streams beside the actions: the served robot's clock and log stay as they were.
        let mut points = Vec::new();
        for track in near {
            if let Ok(obs) = self.sim.scan_of(&godhs_scene::CarrierId::from(track.as_str()), None) {
                points.extend(obs.points);
            }
        }
        let cloud =
            PointCloud2::from_points(header(self.sim.time_s(), &self.settings.map_frame), &points);
        let sent = send(&self.clouds, cloud);
        self.count(sent);
    }

    /// What the camera sees from where it is now (no simulated time passes).
    fn publish_view(&mut self) {
        let cam = self.sim.camera_pose();
        let dets = self.sim.detect_from(&cam);
        let msg = view_message(
            self.sim.time_s(),
            &self.settings.map_frame,
            &dets,
            &Robot::carriers(&self.sim),
        );
        let sent = send(&self.views, msg);
        self.count(sent);
    }

    async fn navigation(&mut self, handle: ros2_client::action::NewGoalHandle<NavigateToPoseGoal>) {
        self.report.navigations.0 += 1;
        let Some(goal) = self.nav.get_new_goal(handle.clone()) else { return };
        let p = goal.pose.pose;
        if self.faults.reject_navigation.contains(&self.report.navigations.0) {
            self.report.navigations.1 += 1;
            let _ = self.nav.reject_goal(handle).await;
            return;
        }
        let finite = [p.position.x, p.position.y, p.orientation.z, p.orientation.w]
            .iter()
            .all(|v| v.is_finite());
        if goal.pose.header.frame_id != self.settings.map_frame || !finite {
            self.report.navigations.1 += 1;
            let _ = self.nav.reject_goal(handle).await;
            return;
        }
        let Ok(accepted) = self.nav.accept_goal(handle).await else { return };
        let Ok(executing) = self.nav.start_executing_goal(accepted).await else { return };
        let target = Pose2::new(p.position.x, p.position.y, p.orientation.yaw());
        let outcome = self.sim.navigate_to(target);
        self.publish_state();
        self.publish_clouds();
        self.publish_trail();
        let (status, result) = match outcome {
            Ok(_) => (
                GoalEndStatus::Succeeded,
                NavigateToPoseResult { error_code: NAV_NONE, error_msg: String::new() },
            ),
            Err(e) => {
                self.report.navigations.1 += 1;
                (
                    GoalEndStatus::Aborted,
                    NavigateToPoseResult { error_code: NAV_UNKNOWN, error_msg: e.to_string() },
                )
            }
        };
        let _ = self.nav.send_result_response(executing, status, result).await;
    }

    async fn arm_motion(
        &mut self,
        handle: ros2_client::action::NewGoalHandle<FollowJointTrajectoryGoal>,
    ) {
        self.report.arm_motions.0 += 1;
        let Some(goal) = self.arm.get_new_goal(handle.clone()) else { return };
        let names = &goal.trajectory.joint_names;
        let order: Option<Vec<usize>> =
            self.settings.joint_names.iter().map(|n| names.iter().position(|m| m == n)).collect();
        let last = goal.trajectory.points.last();
        let refusal = match (&order, last) {
            (None, _) => Some((
                FJT_INVALID_JOINTS,
                format!("the trajectory names {names:?}, not the arm's joints"),
            )),
            (_, None) => Some((FJT_INVALID_GOAL, "the trajectory has no points".to_owned())),
            (Some(_), Some(pt)) if pt.positions.len() != names.len() => Some((
                FJT_INVALID_GOAL,
                format!("{} names but {} positions", names.len(), pt.positions.len()),
            )),
            _ => None,
        };
        let Ok(accepted) = self.arm.accept_goal(handle).await else { return };
        let Ok(executing) = self.arm.start_executing_goal(accepted).await else { return };
        let injected = self.faults.abort_arm.contains(&self.report.arm_motions.0);
        let result = match (refusal, order, last) {
            (Some((code, msg)), _, _) => Err((code, msg)),
            _ if injected => Err((
                godhs_msgs::FJT_PATH_TOLERANCE_VIOLATED,
                "a fault played on purpose (--fault abort-arm)".to_owned(),
            )),
            (None, Some(order), Some(pt)) => {
                let q: [f64; 7] = std::array::from_fn(|k| pt.positions[order[k]]);
                self.sim.move_arm(q).map(|_| ()).map_err(|e| (FJT_INVALID_GOAL, e.to_string()))
            }
            _ => Err((FJT_INVALID_GOAL, "no trajectory".to_owned())),
        };
        self.publish_state();
        self.publish_view();
        let (status, res) = match result {
            Ok(()) => (
                GoalEndStatus::Succeeded,
                FollowJointTrajectoryResult {
                    error_code: FJT_SUCCESSFUL,
                    error_string: String::new(),
                },
            ),
            Err((code, msg)) => {
                self.report.arm_motions.1 += 1;
                (
                    GoalEndStatus::Aborted,
                    FollowJointTrajectoryResult { error_code: code, error_string: msg },
                )
            }
        };
        let _ = self.arm.send_result_response(executing, status, res).await;
    }

    fn open_request(&mut self, req: SetCarrierOpenRequest) -> SetCarrierOpenResponse {
        self.report.opens += 1;
        let id = godhs_scene::CarrierId::from(req.carrier.as_str());
        let r = self.sim.set_open(&id, req.open);
        self.publish_state();
        match r {
            Ok(()) => SetCarrierOpenResponse { success: true, message: String::new() },
            Err(e) => SetCarrierOpenResponse { success: false, message: e.to_string() },
        }
    }

    /// Serves until `max_wall_s` of wall time have passed (`None`: until the process ends).
    pub fn serve(&mut self, max_wall_s: Option<f64>) -> ServeReport {
        let start = Instant::now();
        smol::block_on(async {
            loop {
                if max_wall_s.is_some_and(|m| start.elapsed().as_secs_f64() >= m) {
                    break;
                }
                let taken =
                    self.report.navigations.0 + self.report.arm_motions.0 + self.report.opens;
                if self.faults.vanish_after.is_some_and(|n| taken >= n) {
                    self.report.vanished = true;
                    break;
                }
                enum Next {
                    Nav(ros2_client::action::NewGoalHandle<NavigateToPoseGoal>),
                    Arm(ros2_client::action::NewGoalHandle<FollowJointTrajectoryGoal>),
                    Open(ros2_client::RmwRequestId, SetCarrierOpenRequest),
                    Tick,
                }
                let next = {
                    let nav = self.nav.receive_new_goal().fuse();
                    let arm = self.arm.receive_new_goal().fuse();
                    let open = async {
                        match &self.open {
                            Some(s) => s.async_receive_request().await.ok(),
                            None => futures::future::pending().await,
                        }
                    }
                    .fuse();
                    let tick = smol::Timer::after(Duration::from_secs_f64(TICK_S)).fuse();
                    futures::pin_mut!(nav, arm, open, tick);
                    futures::select! {
                        g = nav => g.map(Next::Nav).unwrap_or(Next::Tick),
                        g = arm => g.map(Next::Arm).unwrap_or(Next::Tick),
                        r = open => r.map(|(id, req)| Next::Open(id, req)).unwrap_or(Next::Tick),
                        _ = tick => Next::Tick,
                    }
                };
                match next {
                    Next::Nav(h) => self.navigation(h).await,
                    Next::Arm(h) => self.arm_motion(h).await,
                    Next::Open(id, req) => {
                        let resp = self.open_request(req);
                        if let Some(s) = &self.open {
                            let _ = s.async_send_response(id, resp).await;
                        }
                    }
                    Next::Tick => {
                        self.publish_state();
                        if self.faults.malformed {
                            self.publish_malformed();
                        }
                    }
                }
            }
        });
        self.report.clone()
    }
}

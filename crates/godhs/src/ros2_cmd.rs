//! `godhs ros2 search` (the search on a ROS 2 robot), `godhs ros2 serve` and `godhs ros2 find`
//! (the search as the action `find_object`), and `godhs sim ros2` (the simulator served as a
//! ROS 2 robot); feature `ros2`.
//!
//! A search on a robot is scored against the scene's ground truth where `--scene` gives it (a
//! simulated or annotated house). Without it, against what the robot recognised: one room over
//! its map, its tracked carriers and their features, no items: R_c and R_i are the shares of the
//! recognised carriers and features searched, R_r is over that one room, SPL is zero, and a
//! search that does not find the target ends `not_found`.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;

use anyhow::Result;
use clap::Args;

use godhs_robot::Robot;
use godhs_ros2::{Ros2Robot, Ros2Settings, SimServer};
use godhs_search::{account, search_robot_observed, to_jsonl, Explored, SearchConfig, Strategy};
use godhs_sim::{SimConfig, Simulator};

use crate::sim_cmd::load_source;
use crate::{input, write_output, SceneSource, SearchReasonerArgs};

fn settings(config: Option<&PathBuf>) -> Result<Ros2Settings> {
    let section = match config {
        Some(p) => godhs_reason::load_config(p).map_err(|e| input(e.to_string()))?.ros2,
        None => Default::default(),
    };
    Ros2Settings::from_section(&section).map_err(|e| {
        let file = config.map(|p| p.display().to_string()).unwrap_or_else(|| "godhs.toml".into());
        input(format!("{file}: {e}"))
    })
}

#[derive(Debug, Args)]
pub(crate) struct Ros2SearchArgs {
    #[command(flatten)]
    pub common: RobotSearchArgs,
    /// What to find (a label).
    #[arg(long)]
    pub target: String,
    /// godhs, coverage, random, oracle, flat, or godhs-plus.
    #[arg(long, default_value = "godhs")]
    pub strategy: String,
    /// Write the trace (JSON Lines) to this file.
    #[arg(long)]
    pub trace: Option<PathBuf>,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Connects to the robot (the map, carriers, pose and joints all come within the map timeout)
/// and says what it found. `detector` is what the search takes the robot's detector to be (the
/// `[detector]` table of godhs.toml): its misses drive confirmation and looking again.
fn connect(settings: &Ros2Settings, detector: godhs_robot::DetectorModel) -> Result<Ros2Robot> {
    let mut spec = SimConfig::default().spec();
    spec.detector = detector;
    let robot =
        Ros2Robot::connect(settings.clone(), spec).map_err(|e| input(format!("ros2: {e}")))?;
    eprintln!(
        "connected on domain {}: map {} x {} cells, {} carriers, {} doorways, clock {:.1} s",
        settings.domain_id,
        robot.map().geometry.width,
        robot.map().geometry.height,
        robot.carriers().len(),
        robot.doors().len(),
        robot.time_s()
    );
    Ok(robot)
}

/// The robot as it stands, as the explored start of a search (a real robot reports no
/// exploration figures).
fn explored_now(robot: &Ros2Robot, referee: godhs_robot::Referee, seed: u64) -> Explored<()> {
    Explored {
        robot: (),
        referee,
        time_s: robot.time_s(),
        path_m: robot.base_path_m(),
        coverage: 0.0,
        seed,
        plan_cache: Default::default(),
    }
}

/// The flags every search on a robot takes (`ros2 search`, `ros2 serve`): where its scores
/// come from, the reasoner, the seed and the budget.
#[derive(Debug, Args)]
pub(crate) struct RobotSearchArgs {
    /// The scene the robot is in (a simulated or annotated house), whose ground truth scores
    /// the search; the search itself sees only what the robot's topics report. Without it, the
    /// search is scored against what the robot recognised (docs/ros2.md).
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// With a JSONL: which house (0-based).
    #[arg(long, default_value_t = 0)]
    pub index: usize,
    /// With a JSONL: the ProcTHOR asset database.
    #[arg(long)]
    pub assets: Option<PathBuf>,
    #[command(flatten)]
    pub reasoner: SearchReasonerArgs,
    /// Seed of the random strategy.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Budget of search time per search on the robot's clock, seconds.
    #[arg(long, default_value_t = 7200.0)]
    pub max_time_s: f64,
}

/// A robot connected and everything a search on it needs.
struct Prepared {
    settings: Ros2Settings,
    reasoner: Box<dyn godhs_reason::Reasoner>,
    robot: Ros2Robot,
    referee: godhs_robot::Referee,
    /// The search settings (strategy godhs; each command sets its own).
    config: SearchConfig,
}

impl RobotSearchArgs {
    /// Checks the flags and the settings, builds the reasoner, connects to the robot and makes
    /// the referee (flags first: a bad one costs no wait for the robot).
    fn prepare(&self) -> Result<Prepared> {
        if !(self.max_time_s.is_finite() && self.max_time_s > 0.0) {
            return Err(input(format!(
                "--max-time-s {} is not a budget\n  fix: give seconds above 0",
                self.max_time_s
            )));
        }
        let settings = settings(self.reasoner.config())?;
        let (reasoner, _, reasoning_s) = self.reasoner.build(Some(Arc::default()))?;
        // One model: the file's `[detector]` (a perfect one when it has none).
        let detector = self.reasoner.detectors(None)?.pop().map(|(_, m)| m).unwrap_or_default();
        let robot = connect(&settings, detector)?;
        let (referee, ground_truth) = referee_for(self, &robot, self.seed)?;
        let config = SearchConfig {
            seed: self.seed,
            reasoning_s_per_call: reasoning_s,
            max_time_s: self.max_time_s,
            ground_truth,
            ..SearchConfig::default()
        };
        Ok(Prepared { settings, reasoner, robot, referee, config })
    }
}

/// The referee of a search on `robot`: the scene's ground truth where one is given; else what
/// the robot recognised (one room over its map, its tracked carriers and their features, no
/// items), and `ground_truth` false so that a search that does not find the target ends
/// `not_found` (only the truth could say `target_absent`).
fn referee_for(
    truth: &RobotSearchArgs,
    robot: &Ros2Robot,
    seed: u64,
) -> Result<(godhs_robot::Referee, bool)> {
    let (scene, known) = match &truth.scene {
        Some(path) => {
            let src = SceneSource {
                scene: path.clone(),
                index: truth.index,
                assets: truth.assets.clone(),
            };
            (load_source(&src)?, true)
        }
        None => (sensed_scene(robot)?, false),
    };
    let name = truth
        .scene
        .as_ref()
        .map(|p| p.display().to_string())
        .unwrap_or_else(|| "the robot's recognised world".into());
    let referee = Simulator::new(scene, SimConfig::default(), seed)
        .map_err(|e| input(format!("{name}: {e}")))?
        .referee();
    Ok((referee, known))
}

/// What the robot recognised, as a scene: one room over its map, its tracked carriers.
fn sensed_scene(robot: &Ros2Robot) -> Result<godhs_scene::Scene> {
    let g = robot.map().geometry;
    let (x1, y1) =
        (g.x0 + g.width as f64 * g.resolution_m, g.y0 + g.height as f64 * g.resolution_m);
    let carriers: Vec<serde_json::Value> = robot
        .carriers()
        .iter()
        .map(|c| {
            serde_json::json!({
                "id": c.track, "label": c.label, "room": "sensed",
                "pose": {"x": c.position[0], "y": c.position[1], "yaw_rad": c.yaw_rad},
                "size_m": c.size_m, "elevation_m": c.elevation_m, "openable": c.openable,
                "features": c.features.iter().map(|f| f.as_str()).collect::<Vec<_>>(),
            })
        })
        .collect();
    let p = robot.pose();
    let raw = serde_json::json!({
        "format": godhs_scene::FORMAT,
        "name": "what the robot recognised",
        "source": "godhs ros2: the robot's map and tracked carriers (no ground truth)",
        "robot_start": {"x": p.x, "y": p.y, "yaw_rad": p.yaw_rad},
        "rooms": [{"id": "sensed", "type": "living room", "polygon": [[g.x0, g.y0], [x1, g.y0], [x1, y1], [g.x0, y1]]}],
        "doors": [],
        "carriers": carriers,
        "items": [],
    });
    godhs_scene::scene_from_str(&raw.to_string(), "the robot's recognised world").map_err(|e| {
        input(format!("{e}\n  fix: pass the scene with --scene to score the search against it"))
    })
}

pub(crate) fn search(a: &Ros2SearchArgs) -> Result<ExitCode> {
    let strategy = Strategy::parse(&a.strategy).map_err(|e| input(format!("--strategy: {e}")))?;
    if a.target.trim().is_empty() {
        return Err(input(
            "--target is empty; name the object to find (for example --target orange)".into(),
        ));
    }
    let Prepared { settings, reasoner, mut robot, referee, config } = a.common.prepare()?;
    let explored = explored_now(&robot, referee, a.common.seed);
    let cfg = SearchConfig { strategy, ..config };
    let mut markers =
        godhs_ros2::MarkerObserver::new(&settings).map_err(|e| input(format!("ros2: {e}")))?;
    let report = search_robot_observed(
        &mut robot,
        &explored,
        reasoner.as_ref(),
        &a.target,
        &cfg,
        Some(&mut markers),
    )
    .map_err(|e| input(e.to_string()))?;
    let g = robot.goals();
    eprintln!(
        "ros2: goals sent (failed): navigate_to_pose {} ({}), follow_joint_trajectory {} ({}), open {} ({})",
        g.navigation[0], g.navigation[1], g.arm[0], g.arm[1], g.open[0], g.open[1]
    );
    let (messages, problems) = robot.received();
    eprintln!(
        "ros2: {messages} messages received ({} bytes of CDR), {} refused",
        robot.received_bytes(),
        problems.len()
    );
    // Each kind of refusal once, with how often it came (the first 100 are kept).
    let mut kinds: Vec<(String, usize)> = Vec::new();
    for p in &problems {
        match kinds.iter_mut().find(|(k, _)| k == p) {
            Some((_, n)) => *n += 1,
            None => kinds.push((p.clone(), 1)),
        }
    }
    for (p, n) in kinds.iter().take(10) {
        eprintln!("  refused: {p} ({n}x)");
    }
    if let Some(p) = &a.trace {
        write_output(Some(p), &to_jsonl(&report.trace))?;
    }
    if a.json {
        write_output(None, &format!("{:#}\n", serde_json::to_value(&report)?))?;
    } else {
        write_output(None, &account(&report))?;
    }
    Ok(ExitCode::SUCCESS)
}

#[derive(Debug, Args)]
pub(crate) struct SimRos2Args {
    #[command(flatten)]
    pub source: SceneSource,
    /// Seed of the simulator.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// A godhs.toml whose `[ros2]` table names the topics, actions and domain, and whose
    /// `[detector]` table, if any, the served detector follows.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// The served detector: none (perfect, the default), realistic or harsh (docs/noise.md);
    /// overrides `detector.preset` of the config file, whose other `[detector]` keys apply over
    /// it. Give the search the same model (its `[detector]` table) so that it confirms finds.
    #[arg(long, value_name = "PRESET")]
    pub noise: Option<String>,
    /// Stop serving after this many seconds of wall time (default: serve until killed).
    #[arg(long)]
    pub serve_s: Option<f64>,
    /// Play a fault on purpose, to test a client: reject-nav:N (reject the N-th navigation
    /// goal), abort-arm:N (abort the N-th arm goal), vanish-after:N (stop answering and
    /// publishing after N goals), malformed (publish bad tf and joint states beside the good).
    #[arg(long, value_name = "FAULT")]
    pub fault: Vec<String>,
}

/// `--serve-s`, where given, is a positive duration.
fn check_serve_s(serve_s: Option<f64>) -> Result<()> {
    match serve_s {
        Some(s) if !(s.is_finite() && s > 0.0) => {
            Err(input(format!("--serve-s {s} is not a duration\n  fix: give seconds above 0")))
        }
        _ => Ok(()),
    }
}

pub(crate) fn sim(a: &SimRos2Args) -> Result<ExitCode> {
    check_serve_s(a.serve_s)?;
    let faults = godhs_ros2::Faults::parse(&a.fault).map_err(input)?;
    let settings = settings(a.config.as_ref())?;
    if a.noise.as_deref().is_some_and(|n| n.contains(',')) {
        return Err(input(
            "--noise: a served detector follows one preset\n  fix: name one of none, realistic, harsh".into(),
        ));
    }
    let file = match &a.config {
        Some(p) => godhs_reason::load_config(p).map_err(|e| input(e.to_string()))?,
        None => Default::default(),
    };
    let (detector, noise) = crate::detector_models(&file, a.config.as_ref(), a.noise.as_deref())?
        .pop()
        .unwrap_or_else(|| ("none".into(), Default::default()));
    let scene = load_source(&a.source)?;
    let sim = godhs_bench::simulator_with(scene, a.seed, noise).map_err(|e| {
        input(format!(
            "{}: {e}\n  fix: move the scene's robot_start onto free floor",
            a.source.scene.display()
        ))
    })?;
    let mut server =
        SimServer::new(sim, settings.clone(), faults).map_err(|e| input(format!("ros2: {e}")))?;
    eprintln!(
        "exploring {} on domain {} (the map is published as it grows)",
        a.source.scene.display(),
        settings.domain_id
    );
    let (coverage, explore_s) = server.explore();
    eprintln!(
        "serving {} on domain {} (explored: {:.0}% of the floor, {:.1} s; detector {}); {} and {} are up",
        a.source.scene.display(),
        settings.domain_id,
        100.0 * coverage,
        explore_s,
        if noise.is_perfect() { "perfect".to_owned() } else { detector },
        settings.navigate_action,
        settings.arm_action
    );
    let r = server.serve(a.serve_s);
    eprintln!(
        "served: {} navigation goals ({} failed), {} arm goals ({} failed), {} opens, {} messages ({} bytes of CDR)",
        r.navigations.0, r.navigations.1, r.arm_motions.0, r.arm_motions.1, r.opens, r.messages, r.bytes
    );
    if r.vanished {
        eprintln!("vanished on purpose (--fault vanish-after)");
    }
    Ok(ExitCode::SUCCESS)
}

#[derive(Debug, Args)]
pub(crate) struct Ros2ServeArgs {
    #[command(flatten)]
    pub common: RobotSearchArgs,
    /// Stop serving after this many seconds of wall time (default: serve until killed).
    #[arg(long)]
    pub serve_s: Option<f64>,
}

pub(crate) fn serve(a: &Ros2ServeArgs) -> Result<ExitCode> {
    check_serve_s(a.serve_s)?;
    let Prepared { settings, reasoner, mut robot, referee, config } = a.common.prepare()?;
    let mut server = godhs_ros2::FindObjectServer::new(settings.clone())
        .map_err(|e| input(format!("ros2: {e}")))?;
    eprintln!("offering {} (markers on {})", settings.find_object_action, settings.markers_topic);
    let seed = a.common.seed;
    let r = server.serve(&mut robot, a.serve_s, |robot, target, strategy, observer| {
        let explored = explored_now(robot, referee.clone(), seed);
        let cfg = SearchConfig { strategy, ..config.clone() };
        let report = search_robot_observed(
            robot,
            &explored,
            reasoner.as_ref(),
            target,
            &cfg,
            Some(observer),
        )
        .map_err(|e| e.to_string())?;
        eprintln!("{target}: {}", report.outcome.name());
        Ok(report)
    });
    eprintln!(
        "served {} goals ({} rejected), {} feedback messages; first feedback {}",
        r.goals.0,
        r.goals.1,
        r.feedback,
        r.first_feedback_s
            .map(|s| format!("{:.3} s after the goal was accepted", s))
            .unwrap_or_else(|| "none".into())
    );
    Ok(ExitCode::SUCCESS)
}

#[derive(Debug, Args)]
pub(crate) struct Ros2FindArgs {
    /// What to find.
    #[arg(long)]
    pub target: String,
    /// The strategy (default godhs).
    #[arg(long, default_value = "")]
    pub strategy: String,
    /// A godhs.toml whose `[ros2]` table names the action and domain.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// How long to wait for the result, seconds of wall time.
    #[arg(long, default_value_t = 600.0)]
    pub timeout_s: f64,
    /// Print the feedback and result as JSON lines.
    #[arg(long)]
    pub json: bool,
}

pub(crate) fn find(a: &Ros2FindArgs) -> Result<ExitCode> {
    if !(a.timeout_s.is_finite() && a.timeout_s > 0.0) {
        return Err(input(format!(
            "--timeout-s {} is not a duration\n  fix: give seconds above 0",
            a.timeout_s
        )));
    }
    let settings = settings(a.config.as_ref())?;
    let goal =
        godhs_msgs::FindObjectGoal { target: a.target.clone(), strategy: a.strategy.clone() };
    let done = godhs_ros2::find_object(&settings, goal, a.timeout_s, |fb| {
        if a.json {
            println!("{}", serde_json::json!({"feedback": {"level": fb.level, "room": fb.room, "carrier": fb.carrier, "feature": fb.feature, "t_s": fb.t_s, "event": fb.event}}));
        } else {
            println!("{:7.1} s  {:8} {}", fb.t_s, fb.level, fb.event);
        }
    })
    .map_err(|e| input(format!("ros2: {e}")))?;
    let r = &done.result;
    if a.json {
        println!(
            "{}",
            serde_json::json!({"result": {"found": r.found, "outcome": r.outcome, "reason": r.reason, "carrier": r.carrier, "feature": r.feature, "osr": r.osr, "search_time_s": r.search_time_s}, "first_feedback_s": done.first_feedback_s, "wall_s": done.wall_s})
        );
    } else {
        println!("outcome: {} {} {} {}", r.outcome, r.carrier, r.feature, r.reason);
        if let Some(f) = done.first_feedback_s {
            eprintln!(
                "first feedback {f:.3} s after the goal was sent; result after {:.2} s",
                done.wall_s
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

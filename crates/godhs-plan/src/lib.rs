//! # godhs-plan: viewpoint and pose planning (paper Sec. III-B)
//!
//! When the search decides to look at one feature of one carrier, the planner turns it into
//! camera views the robot can take, in a short order (Fig. 4 of the paper):
//!
//! 1. `features`: the feature's surface points from the carrier's scan (eqs. 4 to 6, and the
//!    inside from the carrier's box and openings);
//! 2. `view`: camera (EE) poses and when one covers a point (the paper's horizontal and
//!    vertical angle conditions, range, facing, occlusion);
//! 3. `plan`: EE candidates and a greedy set cover; chassis (CH) candidates on free floor, a
//!    fast geometric reachability test and a deterministic greedy cover; Panda IK for every pair
//!    (`ik`: Levenberg-Marquardt within the official joint limits); the mapping from chassis
//!    poses to their views;
//! 4. `order`: the paper's sorts (lexicographic EE, polar CH by eq. 7) and ours (start-aware
//!    polar, exact Held-Karp up to 12 poses, 2-opt / Or-opt above), over navigation distances
//!    (`nav`) for the base;
//! 5. `aim`: one confirming view aimed at a reported point, from another pose;
//! 6. `exec`: the planner's picture of what a robot sensed, and running an ordered plan on a
//!    [`godhs_robot::Robot`].
//!
//! ```
//! use godhs_plan::{execute, ChOrder, EeOrder, PlanConfig, Planner, SensedWorld};
//! use godhs_scene::Feature;
//! let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/flat.json")).unwrap();
//! let scene = godhs_scene::scene_from_str(&text, "flat.json").unwrap();
//! use godhs_robot::Robot;
//! let mut sim = godhs_sim::Simulator::new(scene, godhs_sim::SimConfig::default(), 1).unwrap();
//! // The planner sees what the robot sensed: explore first.
//! Robot::explore(&mut sim);
//! let world = SensedWorld::of(&sim);
//! let carrier = world.carrier_model("fridge").unwrap();
//! // Go to the fridge and focus-scan it from its free sides.
//! Robot::navigate_to(&mut sim, world.approach_pose(&carrier).unwrap()).unwrap();
//! let views = world.scan_viewpoints(&carrier);
//! let obs = Robot::focused_scan(&mut sim, "fridge", &views).unwrap();
//! let planner = Planner::new(&sim.spec(), PlanConfig::default()).unwrap();
//! let shape = world.own_shape(&carrier, Feature::Inside);
//! let map = planner
//!     .plan(world.world(), &carrier, shape, &obs, Feature::Inside, sim.pose())
//!     .unwrap();
//! assert!(map.coverage > 0.5);
//! let stops = map.ordered(EeOrder::Shortest, ChOrder::Shortest);
//! let run = execute(&mut sim, &carrier, Feature::Inside, &stops, None, |_, _, _| false).unwrap();
//! assert_eq!(run.views, map.view_count());
//! ```

mod aim;
mod cache;
mod exec;
mod features;
mod ik;
mod nav;
mod order;
mod plan;
mod view;

pub use aim::{
    Aim, AimError, AIM_APART_M, AIM_AZIMUTH_STEP_DEG, AIM_CHASSIS_TRIES, AIM_DISTANCES_M,
    AIM_ELEVATIONS_DEG, AIM_IK_TRIES, AIM_TRIES_PER_RING,
};
pub use plan::{ChOrder, EeOrder, PlanConfig, PlanError, PlanTimes, Planner, PoseMap};

pub use cache::{
    CacheStats, PlanCache, MAX_DISTANCES, MAX_ENTRIES, MAX_FIELD_BYTES, MAX_INTERNED_BYTES,
    MAX_PLANS, MAX_STARTS,
};
pub use exec::{execute, ArmGuard, ExecError, Execution, SensedWorld};
pub use features::{
    extract, CarrierModel, FeatureConfig, FeatureError, FeatureRegion, SurfacePoint, PANEL_M,
};
pub use ik::{isometry, IkConfig, IkOutcome, Joints, PandaIk, Residuals};
pub use nav::{NavWindow, WINDOW_MARGIN_M};
pub use order::{
    best, held_karp, lexicographic, local_search, path_length, polar, polar_angle,
    start_aware_polar, EXACT_MAX,
};
pub use plan::{
    reaches, CollisionCounts, Fallback, PathMetrics, PlanStats, PlannerError, Stop, View, World,
};
pub use view::{check_fit_target_m, covers, EePose, Occluders, ViewConfig};
pub use view::{FIT_TARGET_M, MAX_FIT_TARGET_M};

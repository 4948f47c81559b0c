//! # godhs-plan: viewpoint and pose planning (paper Sec. III-B)
//!
//! When the search decides to look at one feature of one carrier, the planner turns it into
//! camera views the robot can take, in a short order (Fig. 4 of the paper):
//!
//! 1. [`features`]: the feature's surface points from the carrier's scan (eqs. 4 to 6, and the
//!    inside from the carrier's box and openings);
//! 2. [`view`]: camera (EE) poses and when one covers a point (the paper's horizontal and
//!    vertical angle conditions, range, facing, occlusion);
//! 3. [`plan`]: EE candidates and a greedy set cover; chassis (CH) candidates on free floor, a
//!    fast geometric reachability test and a deterministic greedy cover; Panda IK for every pair
//!    ([`ik`]: Levenberg-Marquardt within the official joint limits); the mapping from chassis
//!    poses to their views;
//! 4. [`order`]: the paper's sorts (lexicographic EE, polar CH by eq. 7) and ours (start-aware
//!    polar, exact Held-Karp up to 12 poses, 2-opt / Or-opt above), over navigation distances
//!    ([`nav`]) for the base;
//! 5. [`exec`]: running an ordered plan in the simulator.
//!
//! ```
//! use godhs_plan::{exec, plan::{ChOrder, EeOrder, PlanConfig, Planner}};
//! use godhs_scene::Feature;
//! let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/flat.json")).unwrap();
//! let scene = godhs_scene::scene_from_str(&text, "flat.json").unwrap();
//! let mut sim = godhs_sim::Simulator::new(scene, godhs_sim::SimConfig::default(), 1).unwrap();
//! let carrier = exec::carrier_model(&sim, "fridge").unwrap();
//! // Go to the fridge and focus-scan it from its free sides.
//! sim.navigate_to(exec::approach_pose(&sim, &carrier).unwrap()).unwrap();
//! let views = exec::scan_viewpoints(&sim, &carrier);
//! let obs = sim.focused_scan(&"fridge".into(), Some(&views)).unwrap();
//! let planner = Planner::new(sim.config(), PlanConfig::default()).unwrap();
//! let shape = exec::own_shape(&sim, &carrier, Feature::Inside);
//! let map = planner
//!     .plan(exec::world_of(&sim), &carrier, shape, &obs, Feature::Inside, sim.state().base)
//!     .unwrap();
//! assert!(map.coverage > 0.5);
//! let stops = map.ordered(EeOrder::Shortest, ChOrder::Shortest);
//! let run = exec::execute(&mut sim, &carrier, Feature::Inside, &stops, |_| false).unwrap();
//! assert_eq!(run.views, map.view_count());
//! ```

pub mod exec;
pub mod features;
pub mod ik;
pub mod nav;
pub mod order;
pub mod plan;
pub mod view;

pub use plan::{ChOrder, EeOrder, PlanConfig, PlanError, Planner, PoseMap};

//! # godhs-plan: viewpoint and pose planning (to be built; see the planner issue)
//!
//! Paper Sec. III-B: from a carrier's point cloud, extract the feature to inspect (top, sides,
//! bottom, inside), choose end-effector camera poses for coverage, chassis poses that reach them
//! (Panda inverse kinematics on an omnidirectional base), and order both to keep travel short.
//!
//! It may depend on `godhs-scene` and on `godhs-sim` for the robot model and maps. Nothing is
//! implemented yet.

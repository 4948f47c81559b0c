//! # godhs-robot: what a GODHS searcher may sense and do
//!
//! The boundary between the search and a robot. The search and the planner drive a [`Robot`]
//! and learn the house only through it: the base's pose, the occupancy map the robot built
//! (M_S), the carriers and doors its perception recognised (labels, oriented boxes, track ids),
//! camera detections (labels and positions; items never carry an id) and focused scans of
//! carriers. The simulator (`godhs-sim`) is one implementation; a ROS 2 bridge is another.
//! What only an evaluator may see, the scene and its true floor plan, sits behind a separate
//! handle, the [`referee::Referee`], which the planner never receives.
//!
//! What works on any robot's map lives here, so that a real robot's map gets the same
//! processing: occupancy grids and distance fields (`grid`, `map`), frontier exploration
//! (`frontier`), room segmentation (`segment`), the planner's occluders from sensed data (`sensed`). So does the Panda's
//! kinematic model, read from its URDF once (`panda`), the arm's collision model (its links as
//! capsules, the base as a box, a margin: [`ArmCollisionModel`], checking configurations and
//! joint-space motions against solids, the floor, the base and itself), and the camera's
//! geometry and detections (`camera`).
//!
//! What the simulated detector reports, and why a real one could:
//! - carriers: label, oriented box (centre, heading of the front, size, underside height),
//!   whether it has doors or drawers, and the parts that can hold things (top, bottom, sides,
//!   inside) by its structure; an object detector with 3D boxes and an articulation or
//!   category model gives these;
//! - doors and open passages: centre, direction and width of the opening;
//! - items: label and position, from inspection views only, never an id.

mod camera;
mod collision;
mod detector;
mod frontier;
mod grid;
mod map;
mod panda;
mod perception;
mod referee;
mod robot;
mod segment;
mod sensed;
mod solid;
mod spec;

pub use robot::{
    explore_to_completion, ActionError, ExplorationReport, ExploreOutcome, ExploreStep, NavError,
    Robot, Travel, OPEN_REACH_M,
};

pub use camera::{
    camera_looking, camera_looking_at, in_frustum, visibility, visible, CameraPose, Detection,
    DetectionKind, Target, Visibility,
};
pub use collision::{
    ArmCollisionModel, Collision, CollisionModelError, LinkCapsule, WorldCapsule, ARM_RADIUS_M,
    AXIS_TOLERANCE, CAPSULES_FORMAT, DEFAULT_MARGIN_M, LINKS, MOTION_STEP_M, PANDA_CAPSULES,
    SELF_APART,
};
pub use detector::{incidence_to_horizontal, DetectorModel, GRAZING_FROM_RAD, PRESETS};
pub use frontier::{Frontier, FrontierGoal, FrontierSettings, MOVED_M, SENSING_MARGIN_M};
pub use grid::{
    components, descend, dilate, distance_field, distance_field_until, erode, fill_holes,
    fill_holes_of_cells, line_cells, neighbours4, squared_distance_transform, Cell, GridGeometry,
};
pub use map::{count, CellState, OccupancyMap};
pub use panda::{
    arm_base_in_world, camera_from_hand, ChainJoint, PandaChain, PandaModel, RobotModelError,
    RobotState, ARM_MOUNT, CAMERA_OFFSET_M, HOME_JOINTS, PANDA_URDF,
};
pub use perception::{CarrierObservation, CarrierSighting, DoorSighting, LogEntry};
pub use referee::{Referee, TrueMap};
pub use segment::{
    score_segmentation, segment_robot, segment_rooms, Segmentation, SegmentationScore,
    SegmentedRoom, CLOSING_RADIUS_M, MIN_ROOM_M2,
};
pub use sensed::{
    distances_from, field_from, navigable, occluders, shape_of, trail_cells, ESCAPE_M, OFF_FLOOR_M,
    TRAIL_JOIN_M, WALL_HEIGHT_M,
};
pub use solid::{
    body_solid, carrier_optical_shape, open_door_solids, optical_solids, CarrierShape, Owner,
    Solid, SolidSet, SINGLE_DOOR_MAX_M,
};
pub use spec::{BaseConfig, CameraConfig, RobotSpec, TimeModel};

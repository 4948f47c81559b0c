//! The simulator as a [`Robot`]: the searcher's side of it. The referee's side (the scene and
//! the true floor plan) is [`Simulator::referee`].

use godhs_robot::OccupancyMap;
use godhs_robot::PandaModel;
use godhs_robot::Referee;
use godhs_robot::RobotSpec;
use godhs_robot::{ActionError, ExploreStep, NavError, Robot, Travel};
use godhs_robot::{CameraPose, Detection};
use godhs_robot::{CarrierObservation, CarrierSighting, DoorSighting, LogEntry};
use godhs_scene::{Point2, Point3, Pose2};

use crate::Simulator;

impl Simulator {
    /// The evaluator's handle on this episode: the scene and its true floor plan.
    pub fn referee(&self) -> Referee {
        Referee { scene: self.scene().clone(), truth: self.true_map().clone() }
    }
}

impl Robot for Simulator {
    fn spec(&self) -> RobotSpec {
        self.config().spec()
    }

    fn panda(&self) -> &PandaModel {
        Simulator::panda(self)
    }

    fn arm_collision(&self) -> &godhs_robot::ArmCollisionModel {
        Simulator::arm_collision(self)
    }

    fn pose(&self) -> Pose2 {
        self.state().base
    }

    fn joints(&self) -> [f64; 7] {
        self.state().joints
    }

    fn map(&self) -> &OccupancyMap {
        Simulator::map(self)
    }

    fn explore_step(&mut self) -> ExploreStep {
        Simulator::explore_step(self)
    }

    fn exploration_areas(&self) -> Option<(f64, f64)> {
        Some(Simulator::exploration_areas(self))
    }

    fn carriers(&self) -> Vec<CarrierSighting> {
        self.seen_carriers()
    }

    fn doors(&self) -> Vec<DoorSighting> {
        self.seen_doors()
    }

    fn navigate_to(&mut self, goal: Pose2) -> Result<Travel, NavError> {
        let t0 = self.time_s();
        let length_m = Simulator::navigate_to(self, goal)?;
        Ok(Travel { length_m, time_s: self.time_s() - t0 })
    }

    fn move_arm(&mut self, q: [f64; 7]) -> Result<f64, ActionError> {
        Simulator::move_arm(self, q)
    }

    fn set_open(&mut self, track: &str, open: bool) -> Result<(), ActionError> {
        Simulator::set_open(self, &track.into(), open)
    }

    fn look(&mut self) -> Vec<Detection> {
        Simulator::look(self)
    }

    fn look_from(&mut self, camera: &CameraPose) -> Result<Vec<Detection>, ActionError> {
        Ok(self.detect_from(camera))
    }

    fn camera_pose(&self) -> CameraPose {
        Simulator::camera_pose(self)
    }

    fn focused_scan(
        &mut self,
        track: &str,
        viewpoints: &[Point3],
    ) -> Result<CarrierObservation, ActionError> {
        Simulator::focused_scan(self, &track.into(), Some(viewpoints))
    }

    fn time_s(&self) -> f64 {
        Simulator::time_s(self)
    }

    fn base_path_m(&self) -> f64 {
        Simulator::base_path_m(self)
    }

    fn trail(&self) -> &[Point2] {
        Simulator::trail(self)
    }

    fn log(&self) -> &[LogEntry] {
        Simulator::log(self)
    }
}

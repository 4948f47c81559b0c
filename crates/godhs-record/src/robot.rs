//! [`RecordingRobot`]: any robot, with what it reports written to a recording.

use godhs_robot::{
    ActionError, ArmCollisionModel, CameraPose, CarrierObservation, CarrierSighting, Detection,
    DoorSighting, ExploreStep, LogEntry, NavError, OccupancyMap, PandaModel, Robot, RobotSpec,
    Travel,
};
use godhs_scene::{Point2, Point3, Pose2};

use crate::Recorder;

/// Spacing of the `/tf` samples along a drive, metres: the trail the robot reports is thinned
/// to points at least this far apart (the drive's last point always kept).
pub const TF_SPACING_M: f64 = 0.1;

/// A robot whose every action is written to a [`Recorder`]: the route as `/tf` (times spread
/// along each drive in proportion to distance, headings along the way, the robot's own pose at
/// the end), the map during exploration, the detections of each view and the box of each
/// focused scan. It acts exactly as the robot it wraps: the same calls, in the same order,
/// with the same answers.
#[derive(Clone)]
pub struct RecordingRobot<'r, R> {
    inner: R,
    rec: &'r Recorder,
    /// Trail points already written.
    trail_seen: usize,
}

impl<R> std::fmt::Debug for RecordingRobot<'_, R> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RecordingRobot").field("recorder", self.rec).finish_non_exhaustive()
    }
}

impl<'r, R: Robot> RecordingRobot<'r, R> {
    /// Wraps `inner`; its pose and map as they stand are written at once.
    pub fn new(inner: R, rec: &'r Recorder) -> Self {
        let t = inner.time_s();
        rec.tf(t, inner.pose(), Some(&inner.camera_pose()));
        rec.map(t, inner.map(), true);
        let trail_seen = inner.trail().len();
        RecordingRobot { inner, rec, trail_seen }
    }

    /// The robot inside.
    pub fn inner(&self) -> &R {
        &self.inner
    }

    /// The robot inside, leaving the recording.
    pub fn into_inner(self) -> R {
        self.inner
    }

    /// Writes the drive since the last one: `/tf` along the new trail points.
    fn drove(&mut self, t0: f64) {
        let t1 = self.inner.time_s();
        let trail = self.inner.trail();
        let start = self.trail_seen.min(trail.len());
        let new = &trail[start..];
        self.trail_seen = trail.len();
        let end = self.inner.pose();
        let camera = self.inner.camera_pose();
        let Some(first) = start.checked_sub(1).map(|k| trail[k]).or(new.first().copied()) else {
            self.rec.tf(t1, end, Some(&camera));
            return;
        };
        let mut total = 0.0;
        let mut prev = first;
        for p in new {
            total += prev.distance(*p);
            prev = *p;
        }
        let (mut along, mut last, mut prev) = (0.0, first, first);
        for (k, p) in new.iter().enumerate() {
            along += prev.distance(*p);
            let is_last = k + 1 == new.len();
            if is_last || last.distance(*p) >= TF_SPACING_M {
                let share = if total > 0.0 { along / total } else { 1.0 };
                let t = t0 + (t1 - t0) * share;
                let yaw = (p.y - prev.y).atan2(p.x - prev.x);
                let pose = if is_last { end } else { Pose2::new(p.x, p.y, yaw) };
                self.rec.tf(t, pose, is_last.then_some(&camera));
                last = *p;
            }
            prev = *p;
        }
        if new.is_empty() {
            self.rec.tf(t1, end, Some(&camera));
        }
    }

    fn sighting(&self, track: &str) -> Option<CarrierSighting> {
        self.inner.carriers().into_iter().find(|c| c.track == track)
    }
}

impl<R: Robot> Robot for RecordingRobot<'_, R> {
    fn spec(&self) -> RobotSpec {
        self.inner.spec()
    }
    fn panda(&self) -> &PandaModel {
        self.inner.panda()
    }
    fn arm_collision(&self) -> &ArmCollisionModel {
        self.inner.arm_collision()
    }
    fn pose(&self) -> Pose2 {
        self.inner.pose()
    }
    fn joints(&self) -> [f64; 7] {
        self.inner.joints()
    }
    fn map(&self) -> &OccupancyMap {
        self.inner.map()
    }
    fn explore_step(&mut self) -> ExploreStep {
        let t0 = self.inner.time_s();
        let step = self.inner.explore_step();
        self.drove(t0);
        let finished = matches!(step, ExploreStep::Finished(_));
        self.rec.map(self.inner.time_s(), self.inner.map(), finished);
        step
    }
    fn exploration_areas(&self) -> Option<(f64, f64)> {
        self.inner.exploration_areas()
    }
    fn carriers(&self) -> Vec<CarrierSighting> {
        self.inner.carriers()
    }
    fn doors(&self) -> Vec<DoorSighting> {
        self.inner.doors()
    }
    fn navigate_to(&mut self, goal: Pose2) -> Result<Travel, NavError> {
        let t0 = self.inner.time_s();
        let out = self.inner.navigate_to(goal);
        self.drove(t0);
        out
    }
    fn move_arm(&mut self, q: [f64; 7]) -> Result<f64, ActionError> {
        let out = self.inner.move_arm(q);
        if out.is_ok() {
            let t = self.inner.time_s();
            self.rec.tf(t, self.inner.pose(), Some(&self.inner.camera_pose()));
        }
        out
    }
    fn set_open(&mut self, track: &str, open: bool) -> Result<(), ActionError> {
        self.inner.set_open(track, open)
    }
    fn look(&mut self) -> Vec<Detection> {
        let dets = self.inner.look();
        let t = self.inner.time_s();
        self.rec.detections(t, &dets, &self.inner.carriers());
        dets
    }
    /// A view the camera did not take (a simulator's rendering for planning): not recorded.
    fn look_from(&mut self, camera: &CameraPose) -> Result<Vec<Detection>, ActionError> {
        self.inner.look_from(camera)
    }
    fn camera_pose(&self) -> CameraPose {
        self.inner.camera_pose()
    }
    fn focused_scan(
        &mut self,
        track: &str,
        viewpoints: &[Point3],
    ) -> Result<CarrierObservation, ActionError> {
        let out = self.inner.focused_scan(track, viewpoints);
        if out.is_ok() {
            if let Some(c) = self.sighting(track) {
                self.rec.scan(self.inner.time_s(), &c);
            }
        }
        out
    }
    fn time_s(&self) -> f64 {
        self.inner.time_s()
    }
    fn base_path_m(&self) -> f64 {
        self.inner.base_path_m()
    }
    fn trail(&self) -> &[Point2] {
        self.inner.trail()
    }
    fn log(&self) -> &[LogEntry] {
        self.inner.log()
    }
}

//! Connecting the planner to a robot: the planner's picture of the world from what the robot
//! sensed ([`SensedWorld`]: its map, the carriers its perception recognised, the occluders made
//! from both), a carrier's model and own shape, and executing an ordered plan (drive, arm, look)
//! with a stop condition. Nothing here reads a simulator's true map or scene.

use crate::cache::PlanCache;
use godhs_robot::BaseConfig;
use godhs_robot::CarrierSighting;
use godhs_robot::Detection;
use godhs_robot::GridGeometry;
use godhs_robot::OccupancyMap;
use godhs_robot::HOME_JOINTS;
use godhs_robot::{carrier_optical_shape, Owner, Solid, SolidSet};
use godhs_robot::{navigable, occluders, shape_of};
use godhs_robot::{ActionError, NavError, Robot, OFF_FLOOR_M, OPEN_REACH_M};
use godhs_robot::{ArmCollisionModel, PandaChain};
use godhs_scene::{Feature, Point2, Point3, Pose2};
use serde::Serialize;

use crate::features::CarrierModel;
use crate::plan::{Stop, World};

/// What the planner knows of the world, from a robot's sensing only.
#[derive(Debug, Clone)]
pub struct SensedWorld {
    /// The map's grid (M_S).
    pub geometry: GridGeometry,
    /// Where the base's centre may stand on M_S and the carriers' boxes
    /// ([`godhs_robot::navigable`]).
    pub navigable: Vec<bool>,
    /// The carriers perception recognised, in the robot's order.
    pub carriers: Vec<CarrierSighting>,
    solids: Vec<Solid>,
    set: SolidSet,
}

impl SensedWorld {
    /// The picture of what `robot` has sensed so far.
    pub fn of<R: Robot + ?Sized>(robot: &R) -> Self {
        Self::new(robot.map(), robot.carriers(), &robot.spec().base, robot.trail())
    }

    /// The picture of map `map` with the carriers `carriers`, for a base like `base` that has
    /// stood on `trail`.
    pub fn new(
        map: &OccupancyMap,
        carriers: Vec<CarrierSighting>,
        base: &BaseConfig,
        trail: &[Point2],
    ) -> Self {
        let solids = occluders(map, &carriers);
        Self {
            geometry: map.geometry,
            navigable: navigable(map, &carriers, base, trail),
            set: SolidSet::new(solids.clone()),
            solids,
            carriers,
        }
    }

    /// The planner's view of it.
    pub fn world(&self) -> World<'_> {
        World { map: &self.geometry, navigable: &self.navigable, solids: &self.solids }
    }

    /// Whether the base may stand with its centre at `p`.
    pub fn is_navigable(&self, p: Point2) -> bool {
        self.geometry.index(self.geometry.cell_of(p)).is_some_and(|k| self.navigable[k])
    }

    /// Marks the cells of `trail` navigable: the base stood there since the world was built
    /// (a gap between chairs it drove into is a way out again, whatever the inflated map says).
    pub fn extend_trail(&mut self, trail: &[Point2]) {
        for p in trail {
            if let Some(k) = self.geometry.index(self.geometry.cell_of(*p)) {
                self.navigable[k] = true;
            }
        }
    }

    /// The model of tracked carrier `track`, if perception knows it.
    pub fn carrier_model(&self, track: &str) -> Option<CarrierModel> {
        let k = self.carriers.iter().position(|c| c.track == track)?;
        Some(CarrierModel::from_sighting(k, &self.carriers[k]))
    }

    /// The carrier's own optical shape as it will be when `feature` is looked at (open for the
    /// inside of an openable carrier), from its reported box and structure.
    pub fn own_shape(&self, carrier: &CarrierModel, feature: Feature) -> Vec<Solid> {
        let Some(s) = self.carriers.get(carrier.index) else { return Vec::new() };
        let open = feature == Feature::Inside && carrier.openable;
        carrier_optical_shape(carrier.index, &shape_of(s), open)
    }

    /// Where to focus-scan a carrier from: 0.8 m before the middle of each face of its box, and
    /// the approach pose, at the head camera's two heights (0.8 and 1.6 m), where the base can
    /// stand and no wall of the map stands between the spot and the carrier (a face against a
    /// wall is seen from the room, not from the next room).
    pub fn scan_viewpoints(&self, carrier: &CarrierModel) -> Vec<Point3> {
        let (hx, hy) = (carrier.size_m[0] / 2.0, carrier.size_m[1] / 2.0);
        let faces = [[hx + 0.8, 0.0], [-hx - 0.8, 0.0], [0.0, hy + 0.8], [0.0, -hy - 0.8]];
        let mut spots: Vec<Point2> =
            faces.iter().map(|f| carrier.pose.transform(Point2::new(f[0], f[1]))).collect();
        spots.extend(self.approach_pose(carrier).map(|p| p.position()));
        let mut out = Vec::new();
        for p in spots {
            if !self.is_navigable(p) || self.walled_off(carrier, p) {
                continue;
            }
            for z in [0.8, 1.6] {
                out.push(Point3::new(p.x, p.y, z));
            }
        }
        if out.is_empty() {
            // Every spot walled off or blocked: the approach pose, as the robot stands there.
            if let Some(p) = self.approach_pose(carrier) {
                out.extend([0.8, 1.6].map(|z| Point3::new(p.x, p.y, z)));
            }
        }
        out
    }

    /// Whether a wall of the map stands between a spot on the floor (at 1 m) and the carrier's
    /// centre: the spot is in another room than the carrier's face it looks at. For a carrier
    /// off the floor (a painting, a shelf on a wall: its box lies in the wall's cells) the ray
    /// ends 0.1 m before its front instead, in the room it faces.
    fn walled_off(&self, carrier: &CarrierModel, p: Point2) -> bool {
        let mid_z = (carrier.elevation_m + carrier.size_m[2] / 2.0).clamp(0.2, 1.8);
        let c = if carrier.elevation_m > OFF_FLOOR_M {
            carrier.pose.transform(Point2::new(carrier.size_m[0] / 2.0 + 0.1, 0.0))
        } else {
            carrier.pose.position()
        };
        let (from, d) = ([p.x, p.y, 1.0], [c.x - p.x, c.y - p.y, mid_z - 1.0]);
        self.set
            .cast(from, d, 1.0, Some(Owner::Carrier(carrier.index)))
            .is_some_and(|(_, o)| matches!(o, Owner::Wall(_)))
    }

    /// Where the robot goes to see a carrier: the navigable cell within 1.5 m of its box nearest
    /// to the point 0.7 m before its front, facing the carrier's centre, from which no wall of
    /// the map hides the carrier (a sofa 0.75 m from a wall is approached in its own room, not
    /// from the next room, where its focused scan would see nothing: val house 29). `None` when
    /// the base can stand nowhere that close, and the nearest cell when every one is walled off.
    pub fn approach_pose(&self, carrier: &CarrierModel) -> Option<Pose2> {
        self.approach_pose_where(carrier, &|_| true)
    }

    /// Another approach pose where [`SensedWorld::approach_pose`]'s could not be driven to: the
    /// same cells in the same order, only those `allowed` (the caller's test: reachable on its
    /// map, away from the poses that failed), the first not walled off, else the first. `None`
    /// when no allowed cell lies within 1.5 m of the box.
    pub fn approach_pose_where(
        &self,
        carrier: &CarrierModel,
        allowed: &dyn Fn(Point2) -> bool,
    ) -> Option<Pose2> {
        let cells: Vec<Point2> =
            self.approach_cells(carrier).into_iter().filter(|c| allowed(*c)).collect();
        let c = cells.iter().find(|c| !self.walled_off(carrier, **c)).or(cells.first()).copied()?;
        Some(Pose2::new(c.x, c.y, (carrier.pose.y - c.y).atan2(carrier.pose.x - c.x)))
    }

    /// The navigable cells within 1.5 m of a carrier's box, nearest to the point 0.7 m before
    /// its front first (ties in raster order).
    fn approach_cells(&self, carrier: &CarrierModel) -> Vec<Point2> {
        let g = &self.geometry;
        let (hx, hy) = (carrier.size_m[0] / 2.0, carrier.size_m[1] / 2.0);
        let want = carrier.pose.transform(Point2::new(hx + 0.7, 0.0));
        let reach = hx.max(hy) + 1.5;
        let lo = g.cell_of(Point2::new(carrier.pose.x - reach, carrier.pose.y - reach));
        let hi = g.cell_of(Point2::new(carrier.pose.x + reach, carrier.pose.y + reach));
        let mut cells: Vec<(f64, Point2)> = Vec::new();
        for j in lo.1..=hi.1 {
            for i in lo.0..=hi.0 {
                let Some(k) = g.index((i, j)) else { continue };
                if !self.navigable[k] {
                    continue;
                }
                let c = g.center((i, j));
                let l = carrier.to_local([c.x, c.y, 0.0]);
                let d_box = (l[0] - l[0].clamp(-hx, hx)).hypot(l[1] - l[1].clamp(-hy, hy));
                if d_box > 1.5 {
                    continue;
                }
                cells.push((c.distance(want), c));
            }
        }
        // Nearest first, ties in raster order (the sort is stable).
        cells.sort_by(|a, b| a.0.total_cmp(&b.0));
        cells.into_iter().map(|(_, c)| c).collect()
    }
}

/// Why executing a plan stopped short.
#[derive(Debug, Clone, PartialEq, thiserror::Error, Serialize)]
pub enum ExecError {
    /// A stop could not be reached.
    #[error(transparent)]
    Nav(#[from] NavError),
    /// An arm or carrier action failed.
    #[error(transparent)]
    Action(#[from] ActionError),
    /// The carrier must be opened but no stop stands within reach of its front.
    #[error("carrier {0} must be opened, but no stop of the plan is within reach of its front")]
    CannotOpen(String),
}

/// What executing a plan did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Execution {
    /// Views taken.
    pub views: usize,
    /// Whether the stop condition held after some view.
    pub stopped_early: bool,
    /// Time spent, seconds (the robot's clock).
    pub time_s: f64,
    /// Base travel, metres.
    pub base_m: f64,
    /// Arm motions between two views that went through home because the straight one would
    /// have collided.
    pub detours: usize,
    /// Views left out because no checked motion led there.
    pub views_dropped: usize,
}

/// What the arm's motions are checked against: the robot's collision model and kinematic
/// chain, and the obstacles of the feature being looked at ([`crate::Planner::arm_obstacles`]).
#[derive(Debug, Clone, Copy)]
pub struct ArmGuard<'a> {
    /// The collision model.
    pub model: &'a ArmCollisionModel,
    /// The arm's chain.
    pub chain: &'a PandaChain,
    /// The obstacles.
    pub solids: &'a [Solid],
    /// A memo of motion checks and the id of `solids` in it ([`PlanCache::obstacles_id`]):
    /// the same answers, from the cache where it has them.
    pub memo: Option<(&'a PlanCache, u32)>,
}

impl ArmGuard<'_> {
    fn clear(&self, base: Pose2, from: &Joints, to: &Joints) -> bool {
        match self.memo {
            Some((cache, id)) => {
                cache.motion_clear(self.model, self.chain, id, self.solids, base, from, to)
            }
            None => self.model.motion_collision(self.chain, base, from, to, self.solids).is_none(),
        }
    }
}

type Joints = [f64; 7];

/// Executes `stops` in order on `robot`: for each stop, tuck the arm home, drive there, then
/// move the arm to each view and look; `stop_when` sees every view's detections, the robot's
/// clock after the view and which view it was (`(stop, view)` indices into `stops`), and ends
/// the execution when it returns true. For the inside of an
/// openable carrier, the first stop within reach of its front goes first and the carrier is
/// opened there, before any view (the planner adds such a stop, with no views, when none of the
/// views' stops is), and closed again at the end, with the arm home (also when `stop_when`
/// ended it).
///
/// With a `guard`, every arm motion is checked along its joint-space path
/// ([`ArmCollisionModel::motion_collision`]) before it is sent: a blocked motion between two
/// views is replaced by the detour through home when both legs are clear, else the view is
/// dropped; the arm goes back home from a stop straight when that is clear, else by the way it
/// came (each leg already checked). Without one, motions are sent as planned (for robots that
/// check them themselves, and to measure what checking costs).
///
/// The robot has the last word: a motion it refuses ([`ActionError::Collision`], its own check
/// against the world as it is, which the sensed map may place a centimetre off) leaves the arm
/// where it was, and is taken as a blocked motion: the detour through home, else the view
/// dropped; going home, the way it came. When an execution fails (a stop out of reach, a
/// carrier that will not open, the robot's error), the arm is brought home by the way it came
/// and the carrier closed before the error is returned, so that the base never drives on with
/// the arm out; where even that is refused, the arm stands where the error left it (see
/// [`ExecError`]) and the caller must not drive.
pub fn execute<R: Robot + ?Sized>(
    robot: &mut R,
    carrier: &CarrierModel,
    feature: Feature,
    stops: &[Stop],
    guard: Option<ArmGuard<'_>>,
    stop_when: impl FnMut(&[Detection], f64, (usize, usize)) -> bool,
) -> Result<Execution, ExecError> {
    let t0 = robot.time_s();
    let b0 = robot.base_path_m();
    let needs_open = feature == Feature::Inside && carrier.openable;
    let front = carrier.pose.transform(Point2::new(carrier.size_m[0] / 2.0, 0.0));
    if needs_open && !stops.iter().any(|s| s.base.position().distance(front) <= OPEN_REACH_M) {
        return Err(ExecError::CannotOpen(carrier.id.clone()));
    }
    let mut run = Run {
        way: Vec::new(),
        opened: false,
        base: robot.pose(),
        views: 0,
        detours: 0,
        dropped: 0,
    };
    let body = run_stops(robot, carrier, stops, guard, stop_when, needs_open, front, &mut run);
    // The arm home and the carrier closed, whether the views ran to the end or not.
    let ended = finish(robot, guard, run.base, &mut run.way, run.opened.then_some(carrier));
    let stopped_early = body?;
    ended?;
    Ok(Execution {
        views: run.views,
        stopped_early,
        time_s: robot.time_s() - t0,
        base_m: robot.base_path_m() - b0,
        detours: run.detours,
        views_dropped: run.dropped,
    })
}

/// What an execution has done so far.
#[derive(Debug)]
struct Run {
    /// The configurations the arm went through since it left home at this stop.
    way: Vec<Joints>,
    /// Whether the carrier was opened.
    opened: bool,
    /// Where the base stands.
    base: Pose2,
    views: usize,
    detours: usize,
    dropped: usize,
}

/// The stops of [`execute`], up to the end or the stop condition (whether it held); the arm is
/// left where the last view had it, for [`finish`].
#[allow(clippy::too_many_arguments)]
fn run_stops<R: Robot + ?Sized>(
    robot: &mut R,
    carrier: &CarrierModel,
    stops: &[Stop],
    guard: Option<ArmGuard<'_>>,
    mut stop_when: impl FnMut(&[Detection], f64, (usize, usize)) -> bool,
    needs_open: bool,
    front: Point2,
    run: &mut Run,
) -> Result<bool, ExecError> {
    // The carrier is opened at the first stop within reach of its front, so that stop goes
    // first; the others keep their order.
    let first = if needs_open {
        stops.iter().position(|s| s.base.position().distance(front) <= OPEN_REACH_M).unwrap_or(0)
    } else {
        0
    };
    let order = std::iter::once(first).chain((0..stops.len()).filter(|&i| i != first));
    for si in order.take(stops.len()) {
        let s = &stops[si];
        go_home(robot, guard, run.base, &mut run.way)?;
        robot.navigate_to(s.base)?;
        run.base = s.base;
        if needs_open && !run.opened {
            robot.set_open(&carrier.id, true)?;
            run.opened = true;
        }
        for (vi, v) in s.views.iter().enumerate() {
            if !reach_view(robot, guard, s.base, &mut run.way, &v.joints, &mut run.detours)? {
                run.dropped += 1;
                continue;
            }
            let dets = robot.look();
            run.views += 1;
            if stop_when(&dets, robot.time_s(), (si, vi)) {
                return Ok(true);
            }
        }
    }
    Ok(false)
}

/// Moves the arm to a view's configuration `q`: straight where the guard (if any) clears the
/// motion and the robot takes it, else by way of home where the guard clears both legs and the
/// robot takes them. Whether the arm got there; a motion the robot refuses leaves it where it
/// was (`way` records where it went).
fn reach_view<R: Robot + ?Sized>(
    robot: &mut R,
    guard: Option<ArmGuard<'_>>,
    base: Pose2,
    way: &mut Vec<Joints>,
    q: &Joints,
    detours: &mut usize,
) -> Result<bool, ExecError> {
    let here = robot.joints();
    if guard.is_none_or(|g| g.clear(base, &here, q)) && sent(robot, *q)?.is_none() {
        way.push(*q);
        return Ok(true);
    }
    let via_home = here != HOME_JOINTS
        && guard
            .is_none_or(|g| g.clear(base, &here, &HOME_JOINTS) && g.clear(base, &HOME_JOINTS, q));
    if !via_home || sent(robot, HOME_JOINTS)?.is_some() {
        return Ok(false);
    }
    way.clear();
    *detours += 1;
    if sent(robot, *q)?.is_some() {
        return Ok(false);
    }
    way.push(*q);
    Ok(true)
}

/// Sends the arm to `q`: `None` where it got there, the refusal where the robot refused the
/// motion and the arm stands where it stood (the robot's check said it would collide); any
/// other error, and a refusal after which the arm is elsewhere (a controller that stopped
/// partway), is the error.
fn sent<R: Robot + ?Sized>(robot: &mut R, q: Joints) -> Result<Option<ActionError>, ExecError> {
    let before = robot.joints();
    match robot.move_arm(q) {
        Ok(_) => Ok(None),
        Err(e @ ActionError::Collision(_)) if robot.joints() == before => Ok(Some(e)),
        Err(e) => Err(e.into()),
    }
}

/// Ends an execution: the arm home, and the carrier closed again if it was opened.
fn finish<R: Robot + ?Sized>(
    robot: &mut R,
    guard: Option<ArmGuard<'_>>,
    base: Pose2,
    way: &mut Vec<Joints>,
    opened: Option<&CarrierModel>,
) -> Result<(), ExecError> {
    go_home(robot, guard, base, way)?;
    if let Some(c) = opened {
        robot.set_open(&c.id, false)?;
    }
    Ok(())
}

/// Brings the arm home: straight when the guard (if any) clears it and the robot takes it, else
/// back along `way`, the configurations it went through since it left home (each leg made going
/// out). The robot's refusal of a leg back is the error.
fn go_home<R: Robot + ?Sized>(
    robot: &mut R,
    guard: Option<ArmGuard<'_>>,
    base: Pose2,
    way: &mut Vec<Joints>,
) -> Result<(), ExecError> {
    if robot.joints() == HOME_JOINTS {
        way.clear();
        return Ok(());
    }
    let straight = guard.is_none_or(|g| g.clear(base, &robot.joints(), &HOME_JOINTS));
    if straight {
        match sent(robot, HOME_JOINTS)? {
            None => {
                way.clear();
                return Ok(());
            }
            // Refused, the arm where it stood: back the way it came, where it came some way.
            Some(refusal) if way.is_empty() => return Err(refusal.into()),
            Some(_) => {}
        }
    }
    way.pop();
    while let Some(q) = way.pop() {
        robot.move_arm(q)?;
    }
    robot.move_arm(HOME_JOINTS)?;
    way.clear();
    Ok(())
}

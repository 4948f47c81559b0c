"""A ROS 2 peer on Eclipse Cyclone DDS (the `cyclonedds` wheel from PyPI, the DDS that ROS 2's
rmw_cyclonedds runs on), independent of godhs's own DDS stack, for scripts/ros2-interop-tests.

`robot SCENE.json SECONDS`: plays a small robot in the scene's one room for SECONDS: a map of
the room (free inside its polygon, walls around), tf map -> base_link, joint states, the clock,
the scene's carriers on /godhs/carriers, and a camera view with the scene's items after every arm
motion; it serves nav2's navigate_to_pose and the arm's follow_joint_trajectory actions the way
rmw_cyclonedds carries services (topics rq/.../<name>Request and rr/.../<name>Reply, a request
header before each sample). Prints what it was asked, and `robot: N goals` at the end.

`find TARGET SECONDS`: calls godhs's find_object action the same way, prints each feedback as a
JSON line and then the result.

The ROS 2 types are declared under their DDS names (`nav_msgs::msg::dds_::OccupancyGrid_`),
field for field as their .msg files give them.
"""

import json
import math
import os
import sys
import time
from dataclasses import dataclass

from cyclonedds.core import Qos, Policy
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import array, float32, float64, int8, int32, sequence, uint8, uint16, uint32
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration


def t(name):
    return {"typename": name}


@dataclass
class Time(IdlStruct, **t("builtin_interfaces::msg::dds_::Time_")):
    sec: int32
    nanosec: uint32


@dataclass
class Duration(IdlStruct, **t("builtin_interfaces::msg::dds_::Duration_")):
    sec: int32
    nanosec: uint32


@dataclass
class Header(IdlStruct, **t("std_msgs::msg::dds_::Header_")):
    stamp: Time
    frame_id: str


@dataclass
class Point(IdlStruct, **t("geometry_msgs::msg::dds_::Point_")):
    x: float64
    y: float64
    z: float64


@dataclass
class Vector3(IdlStruct, **t("geometry_msgs::msg::dds_::Vector3_")):
    x: float64
    y: float64
    z: float64


@dataclass
class Quaternion(IdlStruct, **t("geometry_msgs::msg::dds_::Quaternion_")):
    x: float64
    y: float64
    z: float64
    w: float64


@dataclass
class Pose(IdlStruct, **t("geometry_msgs::msg::dds_::Pose_")):
    position: Point
    orientation: Quaternion


@dataclass
class PoseStamped(IdlStruct, **t("geometry_msgs::msg::dds_::PoseStamped_")):
    header: Header
    pose: Pose


@dataclass
class Transform(IdlStruct, **t("geometry_msgs::msg::dds_::Transform_")):
    translation: Vector3
    rotation: Quaternion


@dataclass
class TransformStamped(IdlStruct, **t("geometry_msgs::msg::dds_::TransformStamped_")):
    header: Header
    child_frame_id: str
    transform: Transform


@dataclass
class TFMessage(IdlStruct, **t("tf2_msgs::msg::dds_::TFMessage_")):
    transforms: sequence[TransformStamped]


@dataclass
class MapMetaData(IdlStruct, **t("nav_msgs::msg::dds_::MapMetaData_")):
    map_load_time: Time
    resolution: float32
    width: uint32
    height: uint32
    origin: Pose


@dataclass
class OccupancyGrid(IdlStruct, **t("nav_msgs::msg::dds_::OccupancyGrid_")):
    header: Header
    info: MapMetaData
    data: sequence[int8]


@dataclass
class Clock(IdlStruct, **t("rosgraph_msgs::msg::dds_::Clock_")):
    clock: Time


@dataclass
class JointState(IdlStruct, **t("sensor_msgs::msg::dds_::JointState_")):
    header: Header
    name: sequence[str]
    position: sequence[float64]
    velocity: sequence[float64]
    effort: sequence[float64]


@dataclass
class ObjectHypothesis(IdlStruct, **t("vision_msgs::msg::dds_::ObjectHypothesis_")):
    class_id: str
    score: float64


@dataclass
class PoseWithCovariance(IdlStruct, **t("geometry_msgs::msg::dds_::PoseWithCovariance_")):
    pose: Pose
    covariance: array[float64, 36]


@dataclass
class ObjectHypothesisWithPose(IdlStruct, **t("vision_msgs::msg::dds_::ObjectHypothesisWithPose_")):
    hypothesis: ObjectHypothesis
    pose: PoseWithCovariance


@dataclass
class BoundingBox3D(IdlStruct, **t("vision_msgs::msg::dds_::BoundingBox3D_")):
    center: Pose
    size: Vector3


@dataclass
class Detection3D(IdlStruct, **t("vision_msgs::msg::dds_::Detection3D_")):
    header: Header
    results: sequence[ObjectHypothesisWithPose]
    bbox: BoundingBox3D
    id: str


@dataclass
class Detection3DArray(IdlStruct, **t("vision_msgs::msg::dds_::Detection3DArray_")):
    header: Header
    detections: sequence[Detection3D]


@dataclass
class UUID(IdlStruct, **t("unique_identifier_msgs::msg::dds_::UUID_")):
    uuid: array[uint8, 16]


# Every request and reply below starts with rmw_cyclonedds' request header, as ros2-client writes
# it: the client GUID's last 8 bytes, the request's sequence number (high, low). A server echoes it.


@dataclass
class NavGoal(IdlStruct, **t("nav2_msgs::action::dds_::NavigateToPose_Goal_")):
    pose: PoseStamped
    behavior_tree: str


@dataclass
class NavSendGoalRequest(IdlStruct, **t("nav2_msgs::action::dds_::NavigateToPose_SendGoal_Request_")):
    guid: array[uint8, 8]
    seq_high: int32
    seq_low: uint32
    goal_id: UUID
    goal: NavGoal


@dataclass
class NavSendGoalResponse(IdlStruct, **t("nav2_msgs::action::dds_::NavigateToPose_SendGoal_Response_")):
    guid: array[uint8, 8]
    seq_high: int32
    seq_low: uint32
    accepted: bool
    stamp: Time


@dataclass
class GetResultRequestNav(IdlStruct, **t("nav2_msgs::action::dds_::NavigateToPose_GetResult_Request_")):
    guid: array[uint8, 8]
    seq_high: int32
    seq_low: uint32
    goal_id: UUID


@dataclass
class NavResult(IdlStruct, **t("nav2_msgs::action::dds_::NavigateToPose_Result_")):
    error_code: uint16
    error_msg: str


@dataclass
class NavGetResultResponse(IdlStruct, **t("nav2_msgs::action::dds_::NavigateToPose_GetResult_Response_")):
    guid: array[uint8, 8]
    seq_high: int32
    seq_low: uint32
    status: int8
    result: NavResult


@dataclass
class JointTrajectoryPoint(IdlStruct, **t("trajectory_msgs::msg::dds_::JointTrajectoryPoint_")):
    positions: sequence[float64]
    velocities: sequence[float64]
    accelerations: sequence[float64]
    effort: sequence[float64]
    time_from_start: Duration


@dataclass
class JointTrajectory(IdlStruct, **t("trajectory_msgs::msg::dds_::JointTrajectory_")):
    header: Header
    joint_names: sequence[str]
    points: sequence[JointTrajectoryPoint]


@dataclass
class Twist(IdlStruct, **t("geometry_msgs::msg::dds_::Twist_")):
    linear: Vector3
    angular: Vector3


@dataclass
class MultiDOFJointTrajectoryPoint(IdlStruct, **t("trajectory_msgs::msg::dds_::MultiDOFJointTrajectoryPoint_")):
    transforms: sequence[Transform]
    velocities: sequence[Twist]
    accelerations: sequence[Twist]
    time_from_start: Duration


@dataclass
class MultiDOFJointTrajectory(IdlStruct, **t("trajectory_msgs::msg::dds_::MultiDOFJointTrajectory_")):
    header: Header
    joint_names: sequence[str]
    points: sequence[MultiDOFJointTrajectoryPoint]


@dataclass
class JointTolerance(IdlStruct, **t("control_msgs::msg::dds_::JointTolerance_")):
    name: str
    position: float64
    velocity: float64
    acceleration: float64


@dataclass
class JointComponentTolerance(IdlStruct, **t("control_msgs::msg::dds_::JointComponentTolerance_")):
    joint_name: str
    component: uint16
    position: float64
    velocity: float64
    acceleration: float64


@dataclass
class FjtGoal(IdlStruct, **t("control_msgs::action::dds_::FollowJointTrajectory_Goal_")):
    trajectory: JointTrajectory
    multi_dof_trajectory: MultiDOFJointTrajectory
    path_tolerance: sequence[JointTolerance]
    component_path_tolerance: sequence[JointComponentTolerance]
    goal_tolerance: sequence[JointTolerance]
    component_goal_tolerance: sequence[JointComponentTolerance]
    goal_time_tolerance: Duration


@dataclass
class FjtSendGoalRequest(IdlStruct, **t("control_msgs::action::dds_::FollowJointTrajectory_SendGoal_Request_")):
    guid: array[uint8, 8]
    seq_high: int32
    seq_low: uint32
    goal_id: UUID
    goal: FjtGoal


@dataclass
class FjtSendGoalResponse(IdlStruct, **t("control_msgs::action::dds_::FollowJointTrajectory_SendGoal_Response_")):
    guid: array[uint8, 8]
    seq_high: int32
    seq_low: uint32
    accepted: bool
    stamp: Time


@dataclass
class GetResultRequestFjt(IdlStruct, **t("control_msgs::action::dds_::FollowJointTrajectory_GetResult_Request_")):
    guid: array[uint8, 8]
    seq_high: int32
    seq_low: uint32
    goal_id: UUID


@dataclass
class FjtResult(IdlStruct, **t("control_msgs::action::dds_::FollowJointTrajectory_Result_")):
    error_code: int32
    error_string: str


@dataclass
class FjtGetResultResponse(IdlStruct, **t("control_msgs::action::dds_::FollowJointTrajectory_GetResult_Response_")):
    guid: array[uint8, 8]
    seq_high: int32
    seq_low: uint32
    status: int8
    result: FjtResult


# godhs_interfaces/action/FindObject, as ros2/godhs_interfaces defines it.
@dataclass
class FindGoal(IdlStruct, **t("godhs_interfaces::action::dds_::FindObject_Goal_")):
    target: str
    strategy: str


@dataclass
class FindSendGoalRequest(IdlStruct, **t("godhs_interfaces::action::dds_::FindObject_SendGoal_Request_")):
    guid: array[uint8, 8]
    seq_high: int32
    seq_low: uint32
    goal_id: UUID
    goal: FindGoal


@dataclass
class FindSendGoalResponse(IdlStruct, **t("godhs_interfaces::action::dds_::FindObject_SendGoal_Response_")):
    guid: array[uint8, 8]
    seq_high: int32
    seq_low: uint32
    accepted: bool
    stamp: Time


@dataclass
class FindGetResultRequest(IdlStruct, **t("godhs_interfaces::action::dds_::FindObject_GetResult_Request_")):
    guid: array[uint8, 8]
    seq_high: int32
    seq_low: uint32
    goal_id: UUID


@dataclass
class FindResult(IdlStruct, **t("godhs_interfaces::action::dds_::FindObject_Result_")):
    found: bool
    outcome: str
    reason: str
    carrier: str
    feature: str
    position: Point
    search_time_s: float64
    base_path_m: float64
    views: uint32
    reasoner_calls: uint32
    osr: float64
    metrics_json: str


@dataclass
class FindGetResultResponse(IdlStruct, **t("godhs_interfaces::action::dds_::FindObject_GetResult_Response_")):
    guid: array[uint8, 8]
    seq_high: int32
    seq_low: uint32
    status: int8
    result: FindResult


@dataclass
class FindFeedback(IdlStruct, **t("godhs_interfaces::action::dds_::FindObject_Feedback_")):
    level: str
    room: str
    carrier: str
    feature: str
    t_s: float64
    event: str


@dataclass
class FindFeedbackMessage(IdlStruct, **t("godhs_interfaces::action::dds_::FindObject_FeedbackMessage_")):
    goal_id: UUID
    feedback: FindFeedback


STATUS_SUCCEEDED = 4

RELIABLE = Policy.Reliability.Reliable(duration(seconds=1))
XCDR1 = Policy.DataRepresentation(use_cdrv0_representation=True)
STREAM = Qos(RELIABLE, Policy.History.KeepLast(10), Policy.Durability.Volatile, XCDR1)
LATCHED = Qos(RELIABLE, Policy.History.KeepLast(1), Policy.Durability.TransientLocal, XCDR1)
JOINTS = [f"panda_joint{i}" for i in range(1, 8)]
HOME = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]


def stamp(t_s):
    sec = int(t_s)
    return Time(sec=sec, nanosec=int(round((t_s - sec) * 1e9)) % 1_000_000_000)


def quat(yaw):
    return Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))


def yaw_of(q):
    return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))


def hyp(cls, pose):
    return ObjectHypothesisWithPose(
        hypothesis=ObjectHypothesis(class_id=cls, score=1.0),
        pose=PoseWithCovariance(pose=pose, covariance=[0.0] * 36),
    )


def inside(poly, x, y):
    n, c = len(poly), False
    for i in range(n):
        (x1, y1), (x2, y2) = poly[i], poly[(i + 1) % n]
        if (y1 > y) != (y2 > y) and x < (x2 - x1) * (y - y1) / (y2 - y1) + x1:
            c = not c
    return c


class Endpoints:
    def __init__(self, dp):
        self.dp = dp

    def writer(self, name, typ, qos=STREAM):
        return DataWriter(self.dp, Topic(self.dp, name, typ, qos=qos), qos=qos)

    def reader(self, name, typ, qos=STREAM):
        return DataReader(self.dp, Topic(self.dp, name, typ, qos=qos), qos=qos)


def robot(scene_path, seconds):
    scene = json.load(open(scene_path))
    room = scene["rooms"][0]["polygon"]
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    ep = Endpoints(dp)
    res = 0.05
    xs, ys = [p[0] for p in room], [p[1] for p in room]
    x0, y0 = min(xs) - 0.25, min(ys) - 0.25
    w, h = int(round((max(xs) - min(xs) + 0.5) / res)), int(round((max(ys) - min(ys) + 0.5) / res))
    cells = []
    for j in range(h):
        for i in range(w):
            cx, cy = x0 + (i + 0.5) * res, y0 + (j + 0.5) * res
            if inside(room, cx, cy):
                cells.append(0)
            elif any(inside(room, cx + dx, cy + dy) for dx in (-0.1, 0.0, 0.1) for dy in (-0.1, 0.0, 0.1)):
                cells.append(100)
            else:
                cells.append(-1)
    start = scene["robot_start"]
    state = {"t": 10.0, "x": start["x"], "y": start["y"], "yaw": start["yaw_rad"], "q": list(HOME), "goals": 0}

    map_w = ep.writer("rt/map", OccupancyGrid, LATCHED)
    carriers_w = ep.writer("rt/godhs/carriers", Detection3DArray, LATCHED)
    tf_w = ep.writer("rt/tf", TFMessage)
    js_w = ep.writer("rt/joint_states", JointState)
    clock_w = ep.writer("rt/clock", Clock)
    views_w = ep.writer("rt/detections", Detection3DArray)
    nav_req = ep.reader("rq/navigate_to_pose/_action/send_goalRequest", NavSendGoalRequest)
    nav_rep = ep.writer("rr/navigate_to_pose/_action/send_goalReply", NavSendGoalResponse)
    nav_res_req = ep.reader("rq/navigate_to_pose/_action/get_resultRequest", GetResultRequestNav)
    nav_res_rep = ep.writer("rr/navigate_to_pose/_action/get_resultReply", NavGetResultResponse)
    arm = "panda_arm_controller/follow_joint_trajectory/_action"
    fjt_req = ep.reader(f"rq/{arm}/send_goalRequest", FjtSendGoalRequest)
    fjt_rep = ep.writer(f"rr/{arm}/send_goalReply", FjtSendGoalResponse)
    fjt_res_req = ep.reader(f"rq/{arm}/get_resultRequest", GetResultRequestFjt)
    fjt_res_rep = ep.writer(f"rr/{arm}/get_resultReply", FjtGetResultResponse)

    hdr = lambda: Header(stamp=stamp(state["t"]), frame_id="map")
    map_w.write(OccupancyGrid(
        header=hdr(),
        info=MapMetaData(map_load_time=stamp(0.0), resolution=res, width=w, height=h,
                         origin=Pose(position=Point(x=x0, y=y0, z=0.0), orientation=quat(0.0))),
        data=cells))
    dets = []
    for c in scene["carriers"]:
        px, py = c["pose"]["x"], c["pose"]["y"]
        d, wd, ht = c["size_m"]
        center = Pose(position=Point(x=px, y=py, z=c["elevation_m"] + ht / 2), orientation=quat(c["pose"]["yaw_rad"]))
        results = [hyp(c["label"], center)] + [hyp("godhs/feature/" + f, center) for f in c["features"]]
        if c.get("openable"):
            results.append(hyp("godhs/openable", center))
        dets.append(Detection3D(header=hdr(), results=results,
                                bbox=BoundingBox3D(center=center, size=Vector3(x=d, y=wd, z=ht)), id=c["id"]))
    carriers_w.write(Detection3DArray(header=hdr(), detections=dets))

    def publish_state():
        tf = TransformStamped(header=hdr(), child_frame_id="base_link",
                              transform=Transform(translation=Vector3(x=state["x"], y=state["y"], z=0.0),
                                                  rotation=quat(state["yaw"])))
        tf_w.write(TFMessage(transforms=[tf]))
        js_w.write(JointState(header=hdr(), name=JOINTS, position=state["q"], velocity=[], effort=[]))
        clock_w.write(Clock(clock=stamp(state["t"])))

    def publish_view():
        items = []
        for it in scene["items"]:
            x, y, z = it["position"]
            pose = Pose(position=Point(x=x, y=y, z=z), orientation=quat(0.0))
            items.append(Detection3D(header=hdr(), results=[hyp(it["label"], pose)],
                                     bbox=BoundingBox3D(center=pose, size=Vector3(x=0.1, y=0.1, z=0.1)), id=""))
        views_w.write(Detection3DArray(header=hdr(), detections=items))

    results = {}
    end = time.time() + seconds
    last_tick = 0.0
    while time.time() < end:
        busy = False
        for r in nav_req.take(N=10):
            busy = True
            state["goals"] += 1
            g = r.goal.pose
            print(f"robot: navigate_to_pose to ({g.pose.position.x:.2f}, {g.pose.position.y:.2f}) in {g.header.frame_id}", flush=True)
            dist = math.hypot(g.pose.position.x - state["x"], g.pose.position.y - state["y"])
            state.update(x=g.pose.position.x, y=g.pose.position.y, yaw=yaw_of(g.pose.orientation))
            state["t"] += 1.0 + dist / 0.5
            publish_state()
            results[bytes(r.goal_id.uuid)] = ("nav", NavResult(error_code=0, error_msg=""))
            nav_rep.write(NavSendGoalResponse(guid=r.guid, seq_high=r.seq_high, seq_low=r.seq_low,
                                              accepted=True, stamp=stamp(state["t"])))
        for r in fjt_req.take(N=10):
            busy = True
            state["goals"] += 1
            names = list(r.goal.trajectory.joint_names)
            last = r.goal.trajectory.points[-1]
            print(f"robot: follow_joint_trajectory, {len(r.goal.trajectory.points)} point(s) for {len(names)} joints", flush=True)
            state["q"] = [float(last.positions[names.index(n)]) for n in JOINTS]
            state["t"] += 0.5 + last.time_from_start.sec + last.time_from_start.nanosec / 1e9
            publish_state()
            publish_view()
            results[bytes(r.goal_id.uuid)] = ("arm", FjtResult(error_code=0, error_string=""))
            fjt_rep.write(FjtSendGoalResponse(guid=r.guid, seq_high=r.seq_high, seq_low=r.seq_low,
                                              accepted=True, stamp=stamp(state["t"])))
        for r in nav_res_req.take(N=10):
            busy = True
            kind, res_ = results.get(bytes(r.goal_id.uuid), ("nav", NavResult(error_code=9000, error_msg="unknown goal")))
            nav_res_rep.write(NavGetResultResponse(guid=r.guid, seq_high=r.seq_high, seq_low=r.seq_low,
                                                   status=STATUS_SUCCEEDED, result=res_))
        for r in fjt_res_req.take(N=10):
            busy = True
            kind, res_ = results.get(bytes(r.goal_id.uuid), ("arm", FjtResult(error_code=-1, error_string="unknown goal")))
            fjt_res_rep.write(FjtGetResultResponse(guid=r.guid, seq_high=r.seq_high, seq_low=r.seq_low,
                                                   status=STATUS_SUCCEEDED, result=res_))
        if time.time() - last_tick > 0.1:
            publish_state()
            last_tick = time.time()
        if not busy:
            time.sleep(0.005)
    print(f"robot: {state['goals']} goals", flush=True)


def find(target, seconds):
    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    ep = Endpoints(dp)
    act = "godhs/find_object/_action"
    req_w = ep.writer(f"rq/{act}/send_goalRequest", FindSendGoalRequest)
    rep_r = ep.reader(f"rr/{act}/send_goalReply", FindSendGoalResponse)
    res_w = ep.writer(f"rq/{act}/get_resultRequest", FindGetResultRequest)
    res_r = ep.reader(f"rr/{act}/get_resultReply", FindGetResultResponse)
    fb_r = ep.reader(f"rt/{act}/feedback", FindFeedbackMessage)
    goal_id = UUID(uuid=list(range(1, 17)))
    guid = list(b"cyclonep")
    end = time.time() + seconds
    # Wait until godhs's server has matched our request writer and reply reader.
    while time.time() < end and (req_w.get_matched_subscriptions() == [] or rep_r.get_matched_publications() == []):
        time.sleep(0.05)
    t0 = time.time()
    req_w.write(FindSendGoalRequest(guid=guid, seq_high=0, seq_low=1, goal_id=goal_id,
                                    goal=FindGoal(target=target, strategy="")))
    accepted = None
    while time.time() < end and accepted is None:
        for r in rep_r.take(N=10):
            if r.seq_low == 1:
                accepted = r.accepted
        time.sleep(0.01)
    print(json.dumps({"accepted": accepted}), flush=True)
    if not accepted:
        sys.exit(1)
    res_w.write(FindGetResultRequest(guid=guid, seq_high=0, seq_low=2, goal_id=goal_id))

    def show(fb):
        print(json.dumps({"feedback": {"level": fb.level, "room": fb.room, "carrier": fb.carrier,
                                       "feature": fb.feature, "event": fb.event}}), flush=True)

    first = None
    while time.time() < end:
        for f in fb_r.take(N=50):
            if first is None:
                first = time.time() - t0
            show(f.feedback)
        for r in res_r.take(N=10):
            if r.seq_low == 2:
                res = r.result
                # DDS does not order feedback and result (two topics): take the feedback still in
                # flight, as godhs's own client does (FEEDBACK_GRACE_S in dds/find.rs).
                quiet = time.time() + 0.3
                while time.time() < min(quiet, end):
                    for f in fb_r.take(N=50):
                        show(f.feedback)
                        quiet = time.time() + 0.3
                    time.sleep(0.01)
                print(json.dumps({"result": {"status": r.status, "found": res.found, "outcome": res.outcome,
                                             "carrier": res.carrier, "feature": res.feature},
                                  "first_feedback_s": first, "wall_s": time.time() - t0}), flush=True)
                return
        time.sleep(0.01)
    print(json.dumps({"result": None, "error": "no result in time"}), flush=True)
    sys.exit(1)


if __name__ == "__main__":
    mode = sys.argv[1]
    if mode == "robot":
        robot(sys.argv[2], float(sys.argv[3]))
    elif mode == "find":
        find(sys.argv[2], float(sys.argv[3]))
    else:
        sys.exit(f"unknown mode {mode}")

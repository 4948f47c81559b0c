"""Reads a godhs recording with the reference MCAP readers (PyPI `mcap`, `mcap-ros2-support`).

Usage: check-mcap.py FILE.mcap TARGET

Decodes every message with mcap_ros2's decoder, from the schemas the file carries (an
implementation independent of godhs's own), and checks what a recorded search must hold: every
topic of the ROS 2 profile with its type, the detection of TARGET in a view, the find, and the
route ending where the robot stood when it found it. Exits non-zero with a message otherwise.
"""

import json
import math
import sys

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

TOPICS = {
    "/map": "nav_msgs/msg/OccupancyGrid",
    "/tf": "tf2_msgs/msg/TFMessage",
    "/godhs/detections": "vision_msgs/msg/Detection3DArray",
    "/godhs/markers": "visualization_msgs/msg/MarkerArray",
    "/godhs/decisions": "std_msgs/msg/String",
    "/godhs/trace": "std_msgs/msg/String",
}


def main(path, target):
    counts = {}
    seen_target = None
    last_base = None
    found = None
    route_end = None
    find_marker = None
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        header = reader.get_header()
        assert header.profile == "ros2", f"profile {header.profile!r}, want ros2"
        meta = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        assert meta["godhs"]["target"] == target, meta
        for schema, channel, message, msg in reader.iter_decoded_messages(log_time_order=True):
            want = TOPICS.get(channel.topic)
            assert want == schema.name, f"{channel.topic}: schema {schema.name}, want {want}"
            assert schema.encoding == "ros2msg" and channel.message_encoding == "cdr"
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            if channel.topic == "/map":
                assert len(msg.data) == msg.info.width * msg.info.height, "grid size"
                assert set(msg.data) <= {-1, 0, 100}, "cell values"
            elif channel.topic == "/tf":
                t = msg.transforms[0]
                assert (t.header.frame_id, t.child_frame_id) == ("map", "base_link")
                stamp = t.header.stamp.sec * 10**9 + t.header.stamp.nanosec
                assert stamp == message.log_time, "tf stamp is the log time"
                last_base = (t.transform.translation.x, t.transform.translation.y)
            elif channel.topic == "/godhs/detections":
                for d in msg.detections:
                    if d.results and d.results[0].hypothesis.class_id == target:
                        p = d.results[0].pose.pose.position
                        seen_target = (p.x, p.y, p.z)
            elif channel.topic == "/godhs/markers":
                for m in msg.markers:
                    if m.ns == "route" and m.points:
                        route_end = (m.points[-1].x, m.points[-1].y)
                    if m.ns == "find" and m.type == 2:
                        find_marker = (m.pose.position.x, m.pose.position.y, m.pose.position.z)
            elif channel.topic == "/godhs/trace":
                event = json.loads(msg.data)
                if event["event"] == "found":
                    found = event
    missing = [t for t in TOPICS if not counts.get(t)]
    assert not missing, f"topics without messages: {missing}"
    assert meta.get("godhs.end", {}).get("outcome") == "found", meta.get("godhs.end")
    assert found is not None, "no find in the trace"
    assert seen_target is not None, f"no detection of {target}"
    assert find_marker is not None, "no find marker"
    assert math.dist(seen_target, found["position"]) < 1e-6, (seen_target, found["position"])
    assert math.dist(find_marker, found["position"]) < 1e-6, (find_marker, found["position"])
    assert route_end is not None and last_base is not None
    assert math.dist(route_end, last_base) < 0.25, (route_end, last_base)
    total = sum(counts.values())
    print(f"{path}: {total} messages decoded by mcap {__import__('mcap').__version__} / "
          f"mcap_ros2: " + ", ".join(f"{t} {n}" for t, n in sorted(counts.items())))
    print(f"the {target} was detected at ({seen_target[0]:.2f}, {seen_target[1]:.2f}, "
          f"{seen_target[2]:.2f}); the route ends at ({route_end[0]:.2f}, {route_end[1]:.2f}), "
          f"where the base stood at the find")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])

//! CDR layout against bytes worked out by hand, round trips of every message, schema texts and
//! refused bytes.

use godhs_msgs::*;

fn header(t: u64, frame: &str) -> Header {
    Header { stamp: Time::from_nanos(t), frame_id: frame.into() }
}

#[test]
fn transform_stamped_has_the_cdr_layout_ros_2_sends() {
    let msg = TfMessage {
        transforms: vec![TransformStamped {
            header: header(1_000_000_002, "map"),
            child_frame_id: "base_link".into(),
            transform: Transform {
                translation: Vector3 { x: 1.5, y: -2.0, z: 0.0 },
                rotation: Quaternion::from_yaw(0.0),
            },
        }],
    };
    let b = encode(&msg).unwrap();
    // encapsulation: CDR little endian; then the sequence length
    assert_eq!(&b[..8], &[0, 1, 0, 0, 1, 0, 0, 0]);
    let p = &b[4..]; // offsets below count from the payload's start, as CDR aligns them
    assert_eq!(&p[4..12], &[1, 0, 0, 0, 2, 0, 0, 0], "stamp");
    assert_eq!(&p[12..16], &[4, 0, 0, 0], "frame id length with its NUL");
    assert_eq!(&p[16..20], b"map\0");
    assert_eq!(&p[20..24], &[10, 0, 0, 0]);
    assert_eq!(&p[24..34], b"base_link\0");
    assert_eq!(&p[34..40], &[0; 6], "padding to 8 before the first float64");
    assert_eq!(&p[40..48], &1.5f64.to_le_bytes());
    assert_eq!(p.len(), 40 + 7 * 8);
}

#[test]
fn occupancy_grid_aligns_after_its_float32() {
    let grid = OccupancyGrid {
        header: header(0, "map"),
        info: MapMetaData {
            map_load_time: Time::default(),
            resolution: 0.05,
            width: 2,
            height: 1,
            origin: Pose::default(),
        },
        data: vec![-1, 100],
    };
    let b = encode(&grid).unwrap();
    let p = &b[4..];
    // header 0..16, load time 16..24, resolution 24..28, width 28..32, height 32..36, pad to 40
    assert_eq!(&p[24..28], &0.05f32.to_le_bytes());
    assert_eq!(&p[28..36], &[2, 0, 0, 0, 1, 0, 0, 0]);
    assert_eq!(&p[40..48], &0.0f64.to_le_bytes());
    let data = 40 + 7 * 8;
    assert_eq!(&p[data..data + 6], &[2, 0, 0, 0, 0xff, 100]);
    assert_eq!(decode::<OccupancyGrid>(&b).unwrap(), grid);
}

#[test]
fn every_message_reads_back_as_written() {
    let pose =
        Pose { position: Point { x: 1.0, y: 2.0, z: 0.5 }, orientation: Quaternion::from_yaw(1.0) };
    let mut cov = Covariance::default();
    cov.0[35] = 0.25;
    let det = Detection3DArray {
        header: header(7, "map"),
        detections: vec![Detection3D {
            header: header(7, "map"),
            results: vec![ObjectHypothesisWithPose {
                hypothesis: ObjectHypothesis { class_id: "orange".into(), score: 0.9 },
                pose: PoseWithCovariance { pose, covariance: cov },
            }],
            bbox: BoundingBox3D { center: pose, size: Vector3 { x: 0.1, y: 0.1, z: 0.1 } },
            id: "fridge".into(),
        }],
    };
    assert_eq!(decode::<Detection3DArray>(&encode(&det).unwrap()).unwrap(), det);
    let markers = MarkerArray {
        markers: vec![Marker {
            header: header(9, "map"),
            ns: "rooms".into(),
            id: 3,
            kind: MARKER_LINE_STRIP,
            action: MARKER_ADD,
            pose,
            scale: Vector3 { x: 0.05, y: 0.0, z: 0.0 },
            color: ColorRgba { r: 1.0, g: 0.5, b: 0.0, a: 1.0 },
            frame_locked: true,
            points: vec![Point::default(), Point { x: 1.0, y: 0.0, z: 0.0 }],
            text: "kitchen".into(),
            ..Marker::default()
        }],
    };
    assert_eq!(decode::<MarkerArray>(&encode(&markers).unwrap()).unwrap(), markers);
    let s = StringMsg { data: "{\"query\":\"sort_rooms\"}".into() };
    assert_eq!(decode::<StringMsg>(&encode(&s).unwrap()).unwrap(), s);
}

#[test]
fn bytes_cut_short_or_of_another_type_are_refused() {
    let b = encode(&StringMsg { data: "kitchen".into() }).unwrap();
    for n in 0..b.len() - 1 {
        assert!(decode::<StringMsg>(&b[..n]).is_err(), "cut at {n}");
    }
    let e = decode::<TfMessage>(&[0, 1, 0, 0, 0xff, 0xff, 0xff, 0x7f]).unwrap_err();
    assert!(e.to_string().contains("tf2_msgs/msg/TFMessage"), "{e}");
}

#[test]
fn schemas_append_each_nested_type_once() {
    let tf = schema_text::<TfMessage>();
    let want = format!(
        "geometry_msgs/TransformStamped[] transforms\n{eq}\nMSG: geometry_msgs/TransformStamped\n\
         std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform\n\
         {eq}\nMSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n\
         {eq}\nMSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n\
         {eq}\nMSG: geometry_msgs/Transform\ngeometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n\
         {eq}\nMSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n\
         {eq}\nMSG: geometry_msgs/Quaternion\nfloat64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n",
        eq = "=".repeat(80)
    );
    assert_eq!(tf, want);
    let marker = schema_text::<MarkerArray>();
    for name in ["std_msgs/Header", "builtin_interfaces/Time", "geometry_msgs/Point"] {
        assert_eq!(marker.matches(&format!("MSG: {name}\n")).count(), 1, "{name}");
    }
    // every type a definition names is defined in the schema
    for line in marker.lines().filter(|l| !l.starts_with("MSG:") && !l.starts_with('=')) {
        let ty = line.split_whitespace().next().unwrap_or("").trim_end_matches("[]");
        if let Some((ty, _)) = ty.split_once('[').or(Some((ty, ""))) {
            if ty.contains('/') {
                assert!(marker.contains(&format!("MSG: {ty}\n")), "{ty} undefined");
            }
        }
    }
}

#[test]
fn time_and_yaw_convert_both_ways() {
    let t = Time::from_nanos(12_345_678_901);
    assert_eq!((t.sec, t.nanosec), (12, 345_678_901));
    assert_eq!(t.to_nanos(), 12_345_678_901);
    for yaw in [-3.0, -1.0, 0.0, 0.5, 3.1] {
        assert!((Quaternion::from_yaw(yaw).yaw() - yaw).abs() < 1e-12);
    }
}

#[test]
fn a_point_cloud_gives_back_its_points_and_refuses_bad_sizes() {
    use godhs_msgs::{CloudError, Header, PointCloud2};
    let pts = vec![[1.0, 2.0, 0.5], [-3.25, 0.0, 1.75]];
    let cloud = PointCloud2::from_points(Header::default(), &pts);
    assert_eq!((cloud.width, cloud.height, cloud.point_step, cloud.row_step), (2, 1, 12, 24));
    let back = decode::<PointCloud2>(&encode(&cloud).unwrap()).unwrap();
    assert_eq!(back.points().unwrap(), pts);
    let mut short = cloud.clone();
    short.data.truncate(20);
    assert!(matches!(short.points(), Err(CloudError::Sizes(_))));
    let mut no_z = cloud.clone();
    no_z.fields.retain(|f| f.name != "z");
    assert_eq!(no_z.points(), Err(CloudError::MissingField("z")));
    let mut nan = cloud;
    nan.data[0..4].copy_from_slice(&f32::NAN.to_le_bytes());
    assert_eq!(nan.points().unwrap(), vec![[-3.25, 0.0, 1.75]]);
}

#[test]
fn action_parts_keep_their_field_order_on_the_wire() {
    use godhs_msgs::{NavigateToPoseGoal, NavigateToPoseResult, PoseStamped, Time};
    let goal = NavigateToPoseGoal {
        pose: PoseStamped::planar("map", Time { sec: 1, nanosec: 2 }, 1.5, -2.0, 0.0),
        behavior_tree: String::new(),
    };
    let b = cdr::serialize::<_, _, cdr::CdrLe>(&goal, cdr::Infinite).unwrap();
    // header: stamp (8), frame "map" (4 + 4 with its NUL), then the pose at offset 16 + 4 pad.
    assert_eq!(&b[4..12], &[1, 0, 0, 0, 2, 0, 0, 0]);
    assert_eq!(&b[12..16], &4u32.to_le_bytes());
    assert_eq!(&b[16..20], b"map\0");
    assert_eq!(&b[20..28], &1.5f64.to_le_bytes());
    let r = NavigateToPoseResult { error_code: 9000, error_msg: "x".into() };
    let rb = cdr::serialize::<_, _, cdr::CdrLe>(&r, cdr::Infinite).unwrap();
    assert_eq!(&rb[4..6], &9000u16.to_le_bytes());
    assert_eq!(cdr::deserialize::<NavigateToPoseResult>(&rb).unwrap(), r);
}

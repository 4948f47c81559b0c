//! The message structs, field for field in the order of their `.msg` files (ROS 2 Jazzy).

use serde::de::{self, SeqAccess, Visitor};
use serde::ser::SerializeTuple;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::schema::ros_message;

/// `builtin_interfaces/msg/Time`: seconds and nanoseconds.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Time {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds, below 10^9.
    pub nanosec: u32,
}

impl Time {
    /// The time `ns` nanoseconds after zero (seconds saturate at `i32::MAX`, in the year 2038
    /// of a wall clock and 68 years of a simulated one).
    pub fn from_nanos(ns: u64) -> Time {
        let sec = (ns / 1_000_000_000).min(i32::MAX as u64) as i32;
        Time { sec, nanosec: (ns % 1_000_000_000) as u32 }
    }

    /// Nanoseconds since zero (a negative time counts as zero).
    pub fn to_nanos(self) -> u64 {
        u64::try_from(self.sec).unwrap_or(0) * 1_000_000_000 + u64::from(self.nanosec)
    }
}
ros_message!(Time, "builtin_interfaces", "Time", "int32 sec\nuint32 nanosec\n", []);

/// `builtin_interfaces/msg/Duration`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Duration {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds, below 10^9.
    pub nanosec: u32,
}
ros_message!(Duration, "builtin_interfaces", "Duration", "int32 sec\nuint32 nanosec\n", []);

/// `std_msgs/msg/Header`: when and in which frame.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Header {
    /// When.
    pub stamp: Time,
    /// The frame the data is given in.
    pub frame_id: String,
}
ros_message!(
    Header,
    "std_msgs",
    "Header",
    "builtin_interfaces/Time stamp\nstring frame_id\n",
    [Time]
);

/// `std_msgs/msg/String`.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct StringMsg {
    /// The text.
    pub data: String,
}
ros_message!(StringMsg, "std_msgs", "String", "string data\n", []);

/// `std_msgs/msg/ColorRGBA`, each channel in [0, 1].
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ColorRgba {
    /// Red.
    pub r: f32,
    /// Green.
    pub g: f32,
    /// Blue.
    pub b: f32,
    /// Opacity.
    pub a: f32,
}
ros_message!(
    ColorRgba,
    "std_msgs",
    "ColorRGBA",
    "float32 r\nfloat32 g\nfloat32 b\nfloat32 a\n",
    []
);

/// `geometry_msgs/msg/Point`, metres.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}
ros_message!(Point, "geometry_msgs", "Point", "float64 x\nfloat64 y\nfloat64 z\n", []);

/// `geometry_msgs/msg/Vector3`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Vector3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}
ros_message!(Vector3, "geometry_msgs", "Vector3", "float64 x\nfloat64 y\nfloat64 z\n", []);

/// `geometry_msgs/msg/Quaternion`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

impl Default for Quaternion {
    fn default() -> Self {
        Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 1.0 }
    }
}

impl Quaternion {
    /// A rotation by `yaw_rad` about +z.
    pub fn from_yaw(yaw_rad: f64) -> Quaternion {
        let h = yaw_rad / 2.0;
        Quaternion { x: 0.0, y: 0.0, z: h.sin(), w: h.cos() }
    }

    /// The rotation about +z this quaternion makes, radians (its yaw).
    pub fn yaw(&self) -> f64 {
        (2.0 * (self.w * self.z + self.x * self.y))
            .atan2(1.0 - 2.0 * (self.y * self.y + self.z * self.z))
    }
}
ros_message!(
    Quaternion,
    "geometry_msgs",
    "Quaternion",
    "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n",
    []
);

/// `geometry_msgs/msg/Pose`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Position.
    pub position: Point,
    /// Orientation.
    pub orientation: Quaternion,
}
ros_message!(
    Pose,
    "geometry_msgs",
    "Pose",
    "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n",
    [Point, Quaternion]
);

/// The 6x6 row-major covariance of a `PoseWithCovariance` (`float64[36]`, no length on the
/// wire; serde has no arrays that long, hence the type).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Covariance(pub [f64; 36]);

impl Default for Covariance {
    fn default() -> Self {
        Covariance([0.0; 36])
    }
}

impl Serialize for Covariance {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut t = s.serialize_tuple(36)?;
        for v in &self.0 {
            t.serialize_element(v)?;
        }
        t.end()
    }
}

impl<'de> Deserialize<'de> for Covariance {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Cov;
        impl<'de> Visitor<'de> for Cov {
            type Value = Covariance;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("36 float64")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Covariance, A::Error> {
                let mut out = [0.0; 36];
                for (i, v) in out.iter_mut().enumerate() {
                    *v = seq.next_element()?.ok_or_else(|| de::Error::invalid_length(i, &self))?;
                }
                Ok(Covariance(out))
            }
        }
        d.deserialize_tuple(36, Cov)
    }
}

/// `geometry_msgs/msg/PoseWithCovariance`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseWithCovariance {
    /// The pose.
    pub pose: Pose,
    /// Its covariance (x, y, z, rotations about x, y, z).
    pub covariance: Covariance,
}
ros_message!(
    PoseWithCovariance,
    "geometry_msgs",
    "PoseWithCovariance",
    "geometry_msgs/Pose pose\nfloat64[36] covariance\n",
    [Pose]
);

/// `geometry_msgs/msg/Transform`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Transform {
    /// Translation.
    pub translation: Vector3,
    /// Rotation.
    pub rotation: Quaternion,
}
ros_message!(
    Transform,
    "geometry_msgs",
    "Transform",
    "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n",
    [Vector3, Quaternion]
);

/// `geometry_msgs/msg/TransformStamped`: `child_frame_id` in `header.frame_id`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TransformStamped {
    /// When, and the parent frame.
    pub header: Header,
    /// The child frame.
    pub child_frame_id: String,
    /// The child's pose in the parent frame.
    pub transform: Transform,
}
ros_message!(
    TransformStamped,
    "geometry_msgs",
    "TransformStamped",
    "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform\n",
    [Header, Transform]
);

/// `tf2_msgs/msg/TFMessage`, what `/tf` and `/tf_static` carry.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TfMessage {
    /// The transforms.
    pub transforms: Vec<TransformStamped>,
}
ros_message!(
    TfMessage,
    "tf2_msgs",
    "TFMessage",
    "geometry_msgs/TransformStamped[] transforms\n",
    [TransformStamped]
);

/// `nav_msgs/msg/MapMetaData`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct MapMetaData {
    /// When the map was loaded.
    pub map_load_time: Time,
    /// Cell side, metres.
    pub resolution: f32,
    /// Cells along x.
    pub width: u32,
    /// Cells along y.
    pub height: u32,
    /// The pose of cell (0, 0)'s corner in the map frame.
    pub origin: Pose,
}
ros_message!(
    MapMetaData,
    "nav_msgs",
    "MapMetaData",
    "builtin_interfaces/Time map_load_time\nfloat32 resolution\nuint32 width\nuint32 height\ngeometry_msgs/Pose origin\n",
    [Time, Pose]
);

/// `nav_msgs/msg/OccupancyGrid`: row-major cells from (0, 0), 0 free, 100 occupied, -1 unknown.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct OccupancyGrid {
    /// When, and the map frame.
    pub header: Header,
    /// Size, resolution and origin.
    pub info: MapMetaData,
    /// The cells, row by row.
    pub data: Vec<i8>,
}
ros_message!(
    OccupancyGrid,
    "nav_msgs",
    "OccupancyGrid",
    "std_msgs/Header header\nnav_msgs/MapMetaData info\nint8[] data\n",
    [Header, MapMetaData]
);

/// `vision_msgs/msg/ObjectHypothesis`: a class and its score.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ObjectHypothesis {
    /// The class (godhs: the detector's label).
    pub class_id: String,
    /// Confidence in [0, 1].
    pub score: f64,
}
ros_message!(
    ObjectHypothesis,
    "vision_msgs",
    "ObjectHypothesis",
    "string class_id\nfloat64 score\n",
    []
);

/// `vision_msgs/msg/ObjectHypothesisWithPose`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ObjectHypothesisWithPose {
    /// The class and score.
    pub hypothesis: ObjectHypothesis,
    /// The object's pose under this hypothesis.
    pub pose: PoseWithCovariance,
}
ros_message!(
    ObjectHypothesisWithPose,
    "vision_msgs",
    "ObjectHypothesisWithPose",
    "vision_msgs/ObjectHypothesis hypothesis\ngeometry_msgs/PoseWithCovariance pose\n",
    [ObjectHypothesis, PoseWithCovariance]
);

/// `vision_msgs/msg/BoundingBox3D`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct BoundingBox3D {
    /// The box's centre and orientation.
    pub center: Pose,
    /// Its extents along its own axes, metres.
    pub size: Vector3,
}
ros_message!(
    BoundingBox3D,
    "vision_msgs",
    "BoundingBox3D",
    "geometry_msgs/Pose center\ngeometry_msgs/Vector3 size\n",
    [Pose, Vector3]
);

/// `vision_msgs/msg/Detection3D`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Detection3D {
    /// When, and the frame of the box.
    pub header: Header,
    /// Class hypotheses, best first.
    pub results: Vec<ObjectHypothesisWithPose>,
    /// The object's box.
    pub bbox: BoundingBox3D,
    /// A tracking id, empty where there is none.
    pub id: String,
}
ros_message!(
    Detection3D,
    "vision_msgs",
    "Detection3D",
    "std_msgs/Header header\nvision_msgs/ObjectHypothesisWithPose[] results\nvision_msgs/BoundingBox3D bbox\nstring id\n",
    [Header, ObjectHypothesisWithPose, BoundingBox3D]
);

/// `vision_msgs/msg/Detection3DArray`: what one view or scan detected.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Detection3DArray {
    /// When, and the frame.
    pub header: Header,
    /// The detections.
    pub detections: Vec<Detection3D>,
}
ros_message!(
    Detection3DArray,
    "vision_msgs",
    "Detection3DArray",
    "std_msgs/Header header\nvision_msgs/Detection3D[] detections\n",
    [Header, Detection3D]
);

/// `sensor_msgs/msg/CompressedImage` (a marker's texture; godhs leaves it empty).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct CompressedImage {
    /// When, and the camera's frame.
    pub header: Header,
    /// `jpeg` or `png`.
    pub format: String,
    /// The compressed image.
    pub data: Vec<u8>,
}
ros_message!(
    CompressedImage,
    "sensor_msgs",
    "CompressedImage",
    "std_msgs/Header header\nstring format\nuint8[] data\n",
    [Header]
);

/// `visualization_msgs/msg/UVCoordinate` (godhs sends none).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct UvCoordinate {
    /// u in [0, 1].
    pub u: f32,
    /// v in [0, 1].
    pub v: f32,
}
ros_message!(UvCoordinate, "visualization_msgs", "UVCoordinate", "float32 u\nfloat32 v\n", []);

/// `visualization_msgs/msg/MeshFile` (godhs sends none).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct MeshFile {
    /// The mesh's file name.
    pub filename: String,
    /// Its bytes.
    pub data: Vec<u8>,
}
ros_message!(MeshFile, "visualization_msgs", "MeshFile", "string filename\nuint8[] data\n", []);

/// Marker type: an arrow along the pose's x.
pub const MARKER_ARROW: i32 = 0;
/// Marker type: a box.
pub const MARKER_CUBE: i32 = 1;
/// Marker type: a sphere.
pub const MARKER_SPHERE: i32 = 2;
/// Marker type: a cylinder.
pub const MARKER_CYLINDER: i32 = 3;
/// Marker type: a polyline through `points`.
pub const MARKER_LINE_STRIP: i32 = 4;
/// Marker type: a sphere at each of `points`.
pub const MARKER_SPHERE_LIST: i32 = 7;
/// Marker type: `text`, facing the viewer.
pub const MARKER_TEXT_VIEW_FACING: i32 = 9;
/// Marker action: add or modify.
pub const MARKER_ADD: i32 = 0;
/// Marker action: delete every marker (of the namespace, if one is given).
pub const MARKER_DELETEALL: i32 = 3;

/// `visualization_msgs/msg/Marker`: one shape for RViz or Foxglove.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Marker {
    /// When, and the frame of `pose`.
    pub header: Header,
    /// Namespace; with `id`, the marker's name.
    pub ns: String,
    /// Id within the namespace.
    pub id: i32,
    /// Shape ([`MARKER_CUBE`], ...).
    #[serde(rename = "type")]
    pub kind: i32,
    /// [`MARKER_ADD`] or [`MARKER_DELETEALL`].
    pub action: i32,
    /// Pose in the header's frame.
    pub pose: Pose,
    /// Scale (for text, `z` is the letters' height).
    pub scale: Vector3,
    /// Colour.
    pub color: ColorRgba,
    /// How long it lasts; zero: until replaced.
    pub lifetime: Duration,
    /// Whether it moves with its frame.
    pub frame_locked: bool,
    /// Points of line strips and lists.
    pub points: Vec<Point>,
    /// Per-point colours (none, or one per point).
    pub colors: Vec<ColorRgba>,
    /// Texture URI (unused).
    pub texture_resource: String,
    /// Embedded texture (unused).
    pub texture: CompressedImage,
    /// Texture coordinates (unused).
    pub uv_coordinates: Vec<UvCoordinate>,
    /// Text of text markers.
    pub text: String,
    /// Mesh URI (unused).
    pub mesh_resource: String,
    /// Embedded mesh (unused).
    pub mesh_file: MeshFile,
    /// Whether a mesh uses its own materials.
    pub mesh_use_embedded_materials: bool,
}
ros_message!(
    Marker,
    "visualization_msgs",
    "Marker",
    "int32 ARROW=0
int32 CUBE=1
int32 SPHERE=2
int32 CYLINDER=3
int32 LINE_STRIP=4
int32 LINE_LIST=5
int32 CUBE_LIST=6
int32 SPHERE_LIST=7
int32 POINTS=8
int32 TEXT_VIEW_FACING=9
int32 MESH_RESOURCE=10
int32 TRIANGLE_LIST=11
int32 ARROW_STRIP=12
int32 ADD=0
int32 MODIFY=0
int32 DELETE=2
int32 DELETEALL=3
std_msgs/Header header
string ns
int32 id
int32 type
int32 action
geometry_msgs/Pose pose
geometry_msgs/Vector3 scale
std_msgs/ColorRGBA color
builtin_interfaces/Duration lifetime
bool frame_locked
geometry_msgs/Point[] points
std_msgs/ColorRGBA[] colors
string texture_resource
sensor_msgs/CompressedImage texture
visualization_msgs/UVCoordinate[] uv_coordinates
string text
string mesh_resource
visualization_msgs/MeshFile mesh_file
bool mesh_use_embedded_materials
",
    [Header, Pose, Vector3, ColorRgba, Duration, Point, CompressedImage, UvCoordinate, MeshFile]
);

/// `visualization_msgs/msg/MarkerArray`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct MarkerArray {
    /// The markers.
    pub markers: Vec<Marker>,
}
ros_message!(
    MarkerArray,
    "visualization_msgs",
    "MarkerArray",
    "visualization_msgs/Marker[] markers\n",
    [Marker]
);

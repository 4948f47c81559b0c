//! # godhs-msgs: the ROS 2 messages godhs speaks
//!
//! One definition of each ROS 2 message godhs writes or reads, shared by the MCAP recordings
//! (`godhs-record`) and the ROS 2 bridge: a Rust struct whose fields follow the `.msg` file in
//! order (serde derives give the CDR layout, so the same struct goes over DDS), the `.msg` text
//! itself ([`RosMessage::DEFINITION`]) and the schema a recording stores ([`schema_text`]: the
//! text with every nested type appended after a line of 80 `=` and `MSG: pkg/Name`, the layout
//! `ros2 bag` writes and MCAP's `ros2msg` profile reads).
//!
//! The definitions are those of ROS 2 Jazzy (the distribution `ros2-client` targets by
//! default); comments are dropped and every nested type is written with its package
//! (`geometry_msgs/Pose`), which every ROS 2 `.msg` parser accepts.
//!
//! Messages are encoded as ROS 2 does on the wire: CDR, little endian, after the 4-byte
//! encapsulation header `00 01 00 00` ([`encode`], [`decode`]).
//!
//! ```
//! use godhs_msgs::{decode, encode, schema_text, RosMessage, Time, TfMessage};
//! let tf = TfMessage { transforms: vec![] };
//! let bytes = encode(&tf).unwrap();
//! assert_eq!(&bytes[..4], &[0, 1, 0, 0]);
//! assert_eq!(decode::<TfMessage>(&bytes).unwrap(), tf);
//! assert!(schema_text::<TfMessage>().contains("MSG: geometry_msgs/TransformStamped"));
//! assert_eq!(TfMessage::TYPE_NAME, "tf2_msgs/msg/TFMessage");
//! assert_eq!(Time::from_nanos(1_500_000_000), Time { sec: 1, nanosec: 500_000_000 });
//! ```

mod messages;
mod robot;
mod schema;

pub use messages::{
    BoundingBox3D, ColorRgba, CompressedImage, Covariance, Detection3D, Detection3DArray, Duration,
    Header, MapMetaData, Marker, MarkerArray, MeshFile, ObjectHypothesis, ObjectHypothesisWithPose,
    OccupancyGrid, Point, Pose, PoseWithCovariance, Quaternion, StringMsg, TfMessage, Time,
    Transform, TransformStamped, UvCoordinate, Vector3, MARKER_ADD, MARKER_ARROW, MARKER_CUBE,
    MARKER_CYLINDER, MARKER_DELETEALL, MARKER_LINE_STRIP, MARKER_SPHERE, MARKER_SPHERE_LIST,
    MARKER_TEXT_VIEW_FACING,
};
pub use robot::{
    Clock, CloudError, FindObjectFeedback, FindObjectGoal, FindObjectResult,
    FollowJointTrajectoryFeedback, FollowJointTrajectoryGoal, FollowJointTrajectoryResult,
    JointComponentTolerance, JointState, JointTolerance, JointTrajectory, JointTrajectoryPoint,
    MultiDofJointTrajectory, MultiDofJointTrajectoryPoint, NavigateToPoseFeedback,
    NavigateToPoseGoal, NavigateToPoseResult, PathMsg, PointCloud2, PointField, PoseStamped,
    SetCarrierOpenRequest, SetCarrierOpenResponse, Twist, FJT_GOAL_TOLERANCE_VIOLATED,
    FJT_INVALID_GOAL, FJT_INVALID_JOINTS, FJT_OLD_HEADER_TIMESTAMP, FJT_PATH_TOLERANCE_VIOLATED,
    FJT_SUCCESSFUL, NAV_NONE, NAV_UNKNOWN, POINT_FIELD_FLOAT32, POINT_FIELD_FLOAT64,
};
pub use schema::{schema_text, RosMessage};

/// Why a message could not be encoded or decoded.
#[derive(Debug, thiserror::Error)]
pub enum MsgError {
    /// The bytes are not a CDR encoding of this type (cut short, a bad length, bad UTF-8).
    #[error("not a CDR-encoded {type_name}: {message}")]
    Decode {
        /// The ROS type expected.
        type_name: &'static str,
        /// What the decoder said.
        message: String,
    },
    /// The message cannot be encoded (a sequence longer than CDR's 32-bit length).
    #[error("{type_name} cannot be CDR-encoded: {message}")]
    Encode {
        /// The ROS type.
        type_name: &'static str,
        /// What the encoder said.
        message: String,
    },
}

/// The message as ROS 2 sends it: encapsulation header (CDR, little endian), then CDR.
pub fn encode<T: RosMessage>(msg: &T) -> Result<Vec<u8>, MsgError> {
    cdr::serialize::<_, _, cdr::CdrLe>(msg, cdr::Infinite)
        .map_err(|e| MsgError::Encode { type_name: T::TYPE_NAME, message: e.to_string() })
}

/// A message from its CDR bytes (with their encapsulation header; either byte order).
pub fn decode<T: RosMessage>(bytes: &[u8]) -> Result<T, MsgError> {
    cdr::deserialize::<T>(bytes)
        .map_err(|e| MsgError::Decode { type_name: T::TYPE_NAME, message: e.to_string() })
}

//! The `.msg` text of each message and the schema a recording stores.

use serde::de::DeserializeOwned;
use serde::Serialize;

/// A ROS 2 message type: its name, its `.msg` text and the types it nests.
pub trait RosMessage: Serialize + DeserializeOwned {
    /// The full type name, `pkg/msg/Name` (MCAP's schema name and the name in ROS 2 tools).
    const TYPE_NAME: &'static str;
    /// The name a `.msg` file uses for it, `pkg/Name`.
    const MSG_NAME: &'static str;
    /// The `.msg` text, nested types written with their package (`geometry_msgs/Pose`).
    const DEFINITION: &'static str;
    /// Appends `(pkg/Name, definition)` of every type this one nests, depth first, each once.
    fn nested(out: &mut Vec<(&'static str, &'static str)>);
}

/// The schema MCAP's `ros2msg` encoding stores for `T`: its definition, then each nested type
/// after a line of 80 `=` and `MSG: pkg/Name`.
pub fn schema_text<T: RosMessage>() -> String {
    let mut nested = Vec::new();
    T::nested(&mut nested);
    let mut out = T::DEFINITION.trim_end().to_owned();
    out.push('\n');
    for (name, def) in nested {
        out.push_str(&"=".repeat(80));
        out.push_str("\nMSG: ");
        out.push_str(name);
        out.push('\n');
        out.push_str(def.trim_end());
        out.push('\n');
    }
    out
}

/// Implements [`RosMessage`] for a struct:
/// `ros_message!(Type, "pkg", "Name", "text", [Nested, ...])`.
macro_rules! ros_message {
    ($ty:ty, $pkg:literal, $name:literal, $def:expr, [$($dep:ty),* $(,)?]) => {
        impl $crate::schema::RosMessage for $ty {
            const TYPE_NAME: &'static str = concat!($pkg, "/msg/", $name);
            const MSG_NAME: &'static str = concat!($pkg, "/", $name);
            const DEFINITION: &'static str = $def;
            fn nested(out: &mut Vec<(&'static str, &'static str)>) {
                $(
                    let name = <$dep as $crate::schema::RosMessage>::MSG_NAME;
                    if !out.iter().any(|(n, _)| *n == name) {
                        out.push((name, <$dep as $crate::schema::RosMessage>::DEFINITION));
                        <$dep as $crate::schema::RosMessage>::nested(out);
                    }
                )*
                let _ = out;
            }
        }
    };
}
pub(crate) use ros_message;

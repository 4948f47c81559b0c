//! The bridge's settings: the `[ros2]` table of `godhs.toml` with Nav2's and ros2_control's
//! names as defaults, checked (names, frames, timeouts, the service mapping).

use godhs_reason::Ros2Section;

/// How services and actions are carried over DDS: the two ROS 2 middlewares name and frame their
/// request and reply topics differently, and a client must speak its server's way.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mapping {
    /// Fast DDS (`rmw_fastrtps_cpp`, ROS 2's default): request ids in the sample's metadata.
    Enhanced,
    /// Eclipse Cyclone DDS (`rmw_cyclonedds_cpp`): a request header in every sample.
    Cyclone,
    /// The DDS-RPC basic mapping.
    Basic,
}

/// Everything the bridge needs to know about a robot's ROS 2 graph.
#[derive(Debug, Clone, PartialEq)]
pub struct Ros2Settings {
    /// DDS domain.
    pub domain_id: u16,
    /// Service mapping.
    pub mapping: Mapping,
    /// Take time from the clock topic.
    pub use_sim_time: bool,
    /// Read the map, carriers, clouds and route as transient local (else volatile).
    pub map_transient_local: bool,
    /// Read tf, joint states, the clock and views as reliable (else best effort).
    pub sensors_reliable: bool,
    /// Map frame.
    pub map_frame: String,
    /// Base frame.
    pub base_frame: String,
    /// Camera frame.
    pub camera_frame: String,
    /// `/map`.
    pub map_topic: String,
    /// `/tf`.
    pub tf_topic: String,
    /// `/tf_static`.
    pub tf_static_topic: String,
    /// `/joint_states`.
    pub joint_states_topic: String,
    /// Per-view detections.
    pub detections_topic: String,
    /// Tracked carriers and doors.
    pub carriers_topic: String,
    /// Carrier point clouds.
    pub carrier_clouds_topic: String,
    /// The base's driven route.
    pub trail_topic: String,
    /// `/clock`.
    pub clock_topic: String,
    /// RViz markers.
    pub markers_topic: String,
    /// Nav2's `navigate_to_pose`.
    pub navigate_action: String,
    /// The arm controller's `follow_joint_trajectory`.
    pub arm_action: String,
    /// The search's own action, `godhs_interfaces/action/FindObject`.
    pub find_object_action: String,
    /// The open service, `None` where the robot cannot open carriers.
    pub open_service: Option<String>,
    /// Arm joints, base to hand.
    pub joint_names: [String; 7],
    /// Seconds to wait for the first map.
    pub map_timeout_s: f64,
    /// Seconds to wait for a server to answer.
    pub response_timeout_s: f64,
    /// Seconds a navigation may take.
    pub navigation_timeout_s: f64,
    /// Seconds an arm motion may take.
    pub arm_timeout_s: f64,
    /// Seconds to wait for a view's detections.
    pub detection_timeout_s: f64,
}

impl Default for Ros2Settings {
    fn default() -> Self {
        let s = |v: &str| v.to_owned();
        Ros2Settings {
            domain_id: 0,
            mapping: Mapping::Enhanced,
            use_sim_time: true,
            map_transient_local: true,
            sensors_reliable: true,
            map_frame: s("map"),
            base_frame: s("base_link"),
            camera_frame: s("camera"),
            map_topic: s("/map"),
            tf_topic: s("/tf"),
            tf_static_topic: s("/tf_static"),
            joint_states_topic: s("/joint_states"),
            detections_topic: s("/detections"),
            carriers_topic: s("/godhs/carriers"),
            carrier_clouds_topic: s("/godhs/carrier_clouds"),
            trail_topic: s("/godhs/trail"),
            clock_topic: s("/clock"),
            markers_topic: s("/godhs/markers"),
            navigate_action: s("/navigate_to_pose"),
            arm_action: s("/panda_arm_controller/follow_joint_trajectory"),
            find_object_action: s("/godhs/find_object"),
            open_service: Some(s("/godhs/set_carrier_open")),
            joint_names: std::array::from_fn(|i| format!("panda_joint{}", i + 1)),
            map_timeout_s: 30.0,
            response_timeout_s: 10.0,
            navigation_timeout_s: 300.0,
            arm_timeout_s: 60.0,
            detection_timeout_s: 5.0,
        }
    }
}

/// A ROS 2 name as the bridge takes it: absolute, `/`-separated tokens of letters, digits and
/// `_`, each starting with a letter or `_`.
fn check_name(key: &str, v: &str) -> Result<(), String> {
    let ok = v.starts_with('/')
        && v.len() > 1
        && v[1..].split('/').all(|t| {
            !t.is_empty()
                && t.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
                && !t.starts_with(|c: char| c.is_ascii_digit())
        });
    if ok {
        Ok(())
    } else {
        Err(format!("ros2.{key}: `{v}` is not an absolute ROS 2 name\n  fix: give a name like /map or /panda_arm_controller/follow_joint_trajectory (letters, digits, _, tokens not starting with a digit)"))
    }
}

fn check_frame(key: &str, v: &str) -> Result<(), String> {
    if !v.is_empty() && v.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '/') {
        Ok(())
    } else {
        Err(format!("ros2.{key}: `{v}` is not a frame name\n  fix: give a tf frame such as map or base_link"))
    }
}

fn check_timeout(key: &str, v: f64) -> Result<(), String> {
    if v.is_finite() && v > 0.0 && v <= 3600.0 {
        Ok(())
    } else {
        Err(format!(
            "ros2.{key}: {v} is not a timeout\n  fix: give seconds above 0 and at most 3600"
        ))
    }
}

impl Ros2Settings {
    /// The settings of a `[ros2]` table (missing keys take the defaults; `ROS_DOMAIN_ID` gives
    /// the domain where the table does not); errors name the key and the fix.
    pub fn from_section(section: &Ros2Section) -> Result<Ros2Settings, String> {
        let mut s = Ros2Settings::default();
        let env_domain = std::env::var("ROS_DOMAIN_ID").ok();
        match (section.domain_id, env_domain) {
            (Some(d), _) => s.domain_id = d,
            (None, Some(e)) => {
                s.domain_id = e.trim().parse().map_err(|_| {
                    format!("ROS_DOMAIN_ID: `{e}` is not a domain id\n  fix: set it to a number from 0 to 232, or unset it")
                })?
            }
            (None, None) => {}
        }
        if s.domain_id > 232 {
            return Err(format!(
                "ros2.domain_id: {} is out of range\n  fix: give a DDS domain from 0 to 232",
                s.domain_id
            ));
        }
        if let Some(m) = &section.service_mapping {
            s.mapping = match m.as_str() {
                "enhanced" => Mapping::Enhanced,
                "cyclone" => Mapping::Cyclone,
                "basic" => Mapping::Basic,
                other => return Err(format!("ros2.service_mapping: `{other}` is not a mapping\n  fix: enhanced (Fast DDS, ROS 2's default), cyclone (rmw_cyclonedds) or basic")),
            };
        }
        if let Some(v) = section.use_sim_time {
            s.use_sim_time = v;
        }
        if let Some(v) = &section.map_durability {
            s.map_transient_local = match v.as_str() {
                "transient_local" => true,
                "volatile" => false,
                other => return Err(format!("ros2.map_durability: `{other}` is not a durability\n  fix: transient_local (map servers, SLAM) or volatile")),
            };
        }
        if let Some(v) = &section.sensor_reliability {
            s.sensors_reliable = match v.as_str() {
                "reliable" => true,
                "best_effort" => false,
                other => return Err(format!("ros2.sensor_reliability: `{other}` is not a reliability\n  fix: reliable or best_effort")),
            };
        }
        let frames = [
            ("map_frame", &section.map_frame, &mut s.map_frame),
            ("base_frame", &section.base_frame, &mut s.base_frame),
            ("camera_frame", &section.camera_frame, &mut s.camera_frame),
        ];
        for (key, given, field) in frames {
            if let Some(v) = given {
                check_frame(key, v)?;
                *field = v.clone();
            }
        }
        let names = [
            ("map_topic", &section.map_topic, &mut s.map_topic),
            ("tf_topic", &section.tf_topic, &mut s.tf_topic),
            ("tf_static_topic", &section.tf_static_topic, &mut s.tf_static_topic),
            ("joint_states_topic", &section.joint_states_topic, &mut s.joint_states_topic),
            ("detections_topic", &section.detections_topic, &mut s.detections_topic),
            ("carriers_topic", &section.carriers_topic, &mut s.carriers_topic),
            ("carrier_clouds_topic", &section.carrier_clouds_topic, &mut s.carrier_clouds_topic),
            ("trail_topic", &section.trail_topic, &mut s.trail_topic),
            ("clock_topic", &section.clock_topic, &mut s.clock_topic),
            ("markers_topic", &section.markers_topic, &mut s.markers_topic),
            ("navigate_action", &section.navigate_action, &mut s.navigate_action),
            ("arm_action", &section.arm_action, &mut s.arm_action),
            ("find_object_action", &section.find_object_action, &mut s.find_object_action),
        ];
        for (key, given, field) in names {
            if let Some(v) = given {
                check_name(key, v)?;
                *field = v.clone();
            }
        }
        if let Some(v) = &section.open_service {
            if v.is_empty() {
                s.open_service = None;
            } else {
                check_name("open_service", v)?;
                s.open_service = Some(v.clone());
            }
        }
        if let Some(names) = &section.joint_names {
            let arr: [String; 7] = names.clone().try_into().map_err(|v: Vec<String>| {
                format!("ros2.joint_names: {} names given\n  fix: name the arm's 7 joints, base to hand", v.len())
            })?;
            if let Some(bad) = arr.iter().find(|n| n.trim().is_empty()) {
                return Err(format!("ros2.joint_names: `{bad}` is empty\n  fix: name every joint"));
            }
            s.joint_names = arr;
        }
        let timeouts = [
            ("map_timeout_s", section.map_timeout_s, &mut s.map_timeout_s),
            ("response_timeout_s", section.response_timeout_s, &mut s.response_timeout_s),
            ("navigation_timeout_s", section.navigation_timeout_s, &mut s.navigation_timeout_s),
            ("arm_timeout_s", section.arm_timeout_s, &mut s.arm_timeout_s),
            ("detection_timeout_s", section.detection_timeout_s, &mut s.detection_timeout_s),
        ];
        for (key, given, field) in timeouts {
            if let Some(v) = given {
                check_timeout(key, v)?;
                *field = v;
            }
        }
        Ok(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn section(toml: &str) -> Ros2Section {
        godhs_reason::parse_config(toml, "godhs.toml").unwrap().ros2
    }

    #[test]
    fn defaults_are_nav2_and_ros2_control_names() {
        let s = Ros2Settings::from_section(&Ros2Section::default()).unwrap();
        assert_eq!(s.navigate_action, "/navigate_to_pose");
        assert_eq!(s.map_topic, "/map");
        assert_eq!(s.joint_names[6], "panda_joint7");
        assert_eq!(s.mapping, Mapping::Enhanced);
    }

    #[test]
    fn keys_override_and_bad_values_name_the_key_and_fix() {
        let s = Ros2Settings::from_section(&section(
            "[ros2]\nservice_mapping = \"cyclone\"\nmap_topic = \"/robot1/map\"\nopen_service = \"\"\ndomain_id = 7\n",
        ))
        .unwrap();
        assert_eq!(s.mapping, Mapping::Cyclone);
        assert_eq!(s.map_topic, "/robot1/map");
        assert_eq!(s.open_service, None);
        assert_eq!(s.domain_id, 7);
        for (toml, key) in [
            ("[ros2]\nservice_mapping = \"zenoh\"\n", "ros2.service_mapping"),
            ("[ros2]\nmap_topic = \"map\"\n", "ros2.map_topic"),
            ("[ros2]\nmap_topic = \"/1map\"\n", "ros2.map_topic"),
            ("[ros2]\nbase_frame = \"base link\"\n", "ros2.base_frame"),
            ("[ros2]\narm_timeout_s = -1.0\n", "ros2.arm_timeout_s"),
            ("[ros2]\njoint_names = [\"a\", \"b\"]\n", "ros2.joint_names"),
            ("[ros2]\ndomain_id = 300\n", "ros2.domain_id"),
            ("[ros2]\nmap_durability = \"latched\"\n", "ros2.map_durability"),
            ("[ros2]\nsensor_reliability = \"sometimes\"\n", "ros2.sensor_reliability"),
        ] {
            let e = Ros2Settings::from_section(&section(toml)).unwrap_err();
            assert!(e.starts_with(key) && e.contains("fix:"), "{toml}: {e}");
        }
    }

    #[test]
    fn unknown_keys_are_refused_by_the_file_parser() {
        let e = godhs_reason::parse_config("[ros2]\nmap_topc = \"/map\"\n", "godhs.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("map_topc"), "{e}");
    }
}

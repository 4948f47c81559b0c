//! The DDS transport (ros2-client on RustDDS): names, QoS and the node both sides share.

mod find;
mod robot;
mod server;

pub use find::{
    feedback_of, find_object, result_of, FindDone, FindObjectServer, FindReport, MarkerObserver,
};
pub use robot::{
    GoalCounts, Ros2Robot, ARRIVED_M, JOINTS_REACHED_RAD, LOST_SILENCE_S, SETTLE_S, TRAIL_WAIT_S,
};
pub use server::{Faults, ServeReport, SimServer, CLOUD_RADIUS_M, TICK_S};

use std::time::Duration;

use ros2_client::action::{ActionClientQosPolicies, ActionServerQosPolicies};
use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{
    Context, ContextOptions, MessageTypeName, Name, Node, NodeName, NodeOptions, QosProfile,
    ServiceMapping,
};

use crate::settings::{Mapping, Ros2Settings};

/// What went wrong between godhs and the robot's ROS 2 graph.
#[derive(Debug, thiserror::Error)]
pub enum Ros2Error {
    /// DDS could not be set up (no network interface, a bad name).
    #[error("ROS 2 setup: {0}")]
    Setup(String),
    /// Nothing came within the timeout.
    #[error("nothing on {topic} within {timeout_s} s; fix: {fix}")]
    Timeout {
        /// The topic or action waited on.
        topic: String,
        /// The timeout, seconds.
        timeout_s: f64,
        /// What to check.
        fix: String,
    },
    /// A message from the robot was refused.
    #[error(transparent)]
    Bad(#[from] crate::convert::BadMessage),
}

pub(crate) fn setup<E: std::fmt::Display>(what: &str) -> impl Fn(E) -> Ros2Error + '_ {
    move |e| Ros2Error::Setup(format!("{what}: {e}"))
}

/// A node on the settings' domain, with its spinner running on smol's executor.
pub(crate) fn node(settings: &Ros2Settings, name: &str) -> Result<Node, Ros2Error> {
    let ctx = Context::with_options(ContextOptions::new().domain_id(settings.domain_id))
        .map_err(setup("DDS participant"))?;
    let mut node = ctx
        .new_node(
            NodeName::new("/godhs", name).map_err(setup("node name"))?,
            NodeOptions::new().enable_rosout(false).start_parameter_services(false),
        )
        .map_err(setup("node"))?;
    let spinner = node.spinner().map_err(setup("spinner"))?;
    smol::spawn(spinner.spin()).detach();
    Ok(node)
}

/// An absolute ROS 2 name (checked by the settings) as ros2-client's `Name`.
pub(crate) fn ros_name(full: &str) -> Result<Name, Ros2Error> {
    let (ns, base) = match full.rfind('/') {
        Some(0) | None => ("/", full.trim_start_matches('/')),
        Some(i) => (&full[..i], &full[i + 1..]),
    };
    Name::new(ns, base).map_err(|e| Ros2Error::Setup(format!("name `{full}`: {e:?}")))
}

/// `pkg/msg/Name` as ros2-client's type name.
pub(crate) fn type_name(full: &str) -> MessageTypeName {
    let mut parts = full.split('/');
    let pkg = parts.next().unwrap_or_default();
    let name = parts.next_back().unwrap_or_default();
    MessageTypeName::new(pkg, name)
}

pub(crate) fn mapping(m: Mapping) -> ServiceMapping {
    match m {
        Mapping::Enhanced => ServiceMapping::Enhanced,
        Mapping::Cyclone => ServiceMapping::Cyclone,
        Mapping::Basic => ServiceMapping::Basic,
    }
}

/// Reliable, volatile, the last `depth` samples: `/tf`, views, joint states.
pub(crate) fn stream_qos(depth: usize) -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::Wait(Duration::from_millis(200)))
        .history(History::KeepLast { depth })
}

/// Reliable, transient local, the last sample: `/map`, the tracked carriers (a late joiner
/// gets the latest, as map servers publish).
pub(crate) fn latched_qos() -> QosProfile {
    stream_qos(1).durability(Durability::TransientLocal)
}

fn service_qos() -> QosProfile {
    stream_qos(10)
}

/// ROS 2's action QoS: services and feedback volatile, status transient local.
pub(crate) fn action_server_qos() -> ActionServerQosPolicies {
    ActionServerQosPolicies {
        goal_service: service_qos(),
        result_service: service_qos(),
        cancel_service: service_qos(),
        feedback_publisher: service_qos(),
        status_publisher: latched_qos(),
    }
}

pub(crate) fn action_client_qos() -> ActionClientQosPolicies {
    ActionClientQosPolicies {
        goal_service: service_qos(),
        result_service: service_qos(),
        cancel_service: service_qos(),
        feedback_subscription: service_qos(),
        status_subscription: latched_qos(),
    }
}

pub(crate) fn service_qos_pair() -> (QosProfile, QosProfile) {
    (service_qos(), service_qos())
}

/// Runs `fut` for at most `timeout_s`; `None` when it ran out.
pub(crate) fn within<T>(timeout_s: f64, fut: impl std::future::Future<Output = T>) -> Option<T> {
    let d = Duration::from_secs_f64(timeout_s.max(0.0));
    smol::block_on(smol::future::or(async { Some(fut.await) }, async {
        smol::Timer::after(d).await;
        None
    }))
}

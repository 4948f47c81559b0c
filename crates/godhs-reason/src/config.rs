//! `godhs.toml`: the reasoner's settings in a file (every key optional; the command line's
//! `--reasoner` wins over `reasoner.backend`). Its JSON Schema is committed at
//! `schema/godhs.toml.schema.json` and checked against the code by a test.
//!
//! ```toml
//! [reasoner]
//! backend = "ollama:qwen2.5:7b"   # embedded | order | ollama:MODEL | openai:MODEL | replay:DIR | lm:F.gguf | embedded+lm:F.gguf
//! cache = "replay-or-record"      # off | record | replay | replay-or-record
//! cache_dir = "recordings/qwen"
//! seed = 0
//! max_reasks = 2
//! connect_timeout_s = 5
//! request_timeout_s = 120
//! max_attempts = 3                # requests per question, retries included
//! max_calls_per_episode = 500
//! reasoning_s = 2.0               # simulated seconds charged per call in simulated searches
//! api_key_file = "~/.config/godhs/openai.key"   # instead of OPENAI_API_KEY
//! lm_calibrate = false            # lm: subtract the neutral sentence's score
//! lm_per_token = true            # lm: mean log-probability per token (false: the sum)
//! lm_sharpness = 1.0              # lm: softmax of this times the mean token log-probability
//! lm_weight = 1.0                 # embedded+lm: the model's exponent in the product (default per query)
//! lm_store = "recordings/lm-scores.jsonl"   # keep the model's scores between runs
//! ```

use std::path::{Path, PathBuf};
use std::time::Duration;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::assemble::ReasonerSettings;
use crate::cache::CacheMode;
use crate::spec::ReasonerSpec;

/// The whole file.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ConfigFile {
    /// Reasoner settings.
    #[serde(default)]
    pub reasoner: ReasonerSection,
    /// The ROS 2 bridge's names, frames, timeouts and DDS service mapping (`godhs ros2 ...`,
    /// `godhs sim ros2`; checked by `godhs-ros2`, which gives the defaults).
    #[serde(default)]
    pub ros2: Ros2Section,
    /// The simulated detector's error model (`godhs search`, `godhs bench search`): a preset and
    /// keys that override its numbers (checked by `godhs_robot::DetectorModel::validate`).
    #[serde(default)]
    pub detector: DetectorSection,
}

/// The `[detector]` table: a preset (`none`, `realistic`, `harsh`; `--noise` wins) and any of
/// its numbers overridden. Every probability in `[0, 1]`; `false_per_view` in `[0, 20]`;
/// `position_sigma_m` in `[0, 1]` metres.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DetectorSection {
    /// The preset the keys below start from (default `none`, a perfect detector).
    pub preset: Option<String>,
    /// Probability of missing a fully visible item seen head-on at no distance.
    pub miss_probability: Option<f64>,
    /// Miss probability added per metre of distance.
    pub miss_per_m: Option<f64>,
    /// Miss probability of a grazing view (90 degrees to the resting surface; from 60 degrees).
    pub miss_grazing: Option<f64>,
    /// Miss probability of an item hidden entirely, scaled by its hidden share.
    pub miss_occluded: Option<f64>,
    /// Mean number of false detections per view.
    pub false_per_view: Option<f64>,
    /// Probability that a detection carries a similar class's label.
    pub confusion_probability: Option<f64>,
    /// Standard deviation of the reported position along each axis, metres.
    pub position_sigma_m: Option<f64>,
}

/// The `[ros2]` table: every key optional, Nav2's and ros2_control's names by default.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Ros2Section {
    /// DDS domain (0 to 232; default 0, or `ROS_DOMAIN_ID`).
    pub domain_id: Option<u16>,
    /// How services and actions are mapped onto DDS: `enhanced` (Fast DDS, ROS 2's default
    /// middleware), `cyclone` (rmw_cyclonedds) or `basic`.
    pub service_mapping: Option<String>,
    /// Take time from `/clock` (default true).
    pub use_sim_time: Option<bool>,
    /// Durability the map, carriers, clouds and route are read with: `transient_local` (default,
    /// as map servers and SLAM publish) or `volatile`.
    pub map_durability: Option<String>,
    /// Reliability tf, joint states, the clock and camera views are read with: `reliable`
    /// (default) or `best_effort` (for sensors that publish best effort).
    pub sensor_reliability: Option<String>,
    /// The map frame (default `map`).
    pub map_frame: Option<String>,
    /// The base frame (default `base_link`).
    pub base_frame: Option<String>,
    /// The camera frame (default `camera`).
    pub camera_frame: Option<String>,
    /// `nav_msgs/msg/OccupancyGrid`, transient local (default `/map`).
    pub map_topic: Option<String>,
    /// `tf2_msgs/msg/TFMessage` (default `/tf`).
    pub tf_topic: Option<String>,
    /// `tf2_msgs/msg/TFMessage`, transient local (default `/tf_static`).
    pub tf_static_topic: Option<String>,
    /// `sensor_msgs/msg/JointState` (default `/joint_states`).
    pub joint_states_topic: Option<String>,
    /// `vision_msgs/msg/Detection3DArray` of each camera view (default `/detections`).
    pub detections_topic: Option<String>,
    /// `vision_msgs/msg/Detection3DArray`, transient local: the carriers and doors perception
    /// tracks (default `/godhs/carriers`).
    pub carriers_topic: Option<String>,
    /// `sensor_msgs/msg/PointCloud2` of carrier surfaces in the map frame (default
    /// `/godhs/carrier_clouds`; a carrier with no points there is taken as its box).
    pub carrier_clouds_topic: Option<String>,
    /// `nav_msgs/msg/Path`, transient local: where the base has driven (odometry), so that the
    /// planner keeps the doorways it drove through open (default `/godhs/trail`; optional).
    pub trail_topic: Option<String>,
    /// `rosgraph_msgs/msg/Clock` (default `/clock`).
    pub clock_topic: Option<String>,
    /// `visualization_msgs/msg/MarkerArray` for RViz (default `/godhs/markers`).
    pub markers_topic: Option<String>,
    /// `nav2_msgs/action/NavigateToPose` (default `/navigate_to_pose`).
    pub navigate_action: Option<String>,
    /// `control_msgs/action/FollowJointTrajectory` (default
    /// `/panda_arm_controller/follow_joint_trajectory`).
    pub arm_action: Option<String>,
    /// The search offered as `godhs_interfaces/action/FindObject` by `godhs ros2 serve`
    /// (default `/godhs/find_object`).
    pub find_object_action: Option<String>,
    /// `godhs_interfaces/srv/SetCarrierOpen` (default `/godhs/set_carrier_open`; empty: this
    /// robot cannot open carriers, insides are skipped and the account says so).
    pub open_service: Option<String>,
    /// The arm's joint names, base to hand (default `panda_joint1` .. `panda_joint7`).
    pub joint_names: Option<Vec<String>>,
    /// How long to wait for the first map, seconds (default 30).
    pub map_timeout_s: Option<f64>,
    /// How long to wait for an action server or service to answer a request, seconds (default 10).
    pub response_timeout_s: Option<f64>,
    /// How long a navigation may take, seconds of wall time (default 300).
    pub navigation_timeout_s: Option<f64>,
    /// How long an arm motion may take, seconds of wall time (default 60).
    pub arm_timeout_s: Option<f64>,
    /// How long to wait for a camera view's detections after a motion, seconds (default 5).
    pub detection_timeout_s: Option<f64>,
}

/// The `[reasoner]` table.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ReasonerSection {
    /// `embedded`, `order`, `ollama:MODEL`, `openai:MODEL`, `replay:DIR`, `lm:MODEL.gguf` or
    /// `embedded+lm:MODEL.gguf`.
    pub backend: Option<String>,
    /// `off`, `record`, `replay` or `replay-or-record`.
    pub cache: Option<String>,
    /// Directory of recorded answers.
    pub cache_dir: Option<PathBuf>,
    /// Sampling and jitter seed.
    pub seed: Option<u64>,
    /// Re-asks after a bad answer (0 to 5).
    pub max_reasks: Option<u32>,
    /// Connect timeout, seconds.
    pub connect_timeout_s: Option<f64>,
    /// Whole-request timeout, seconds.
    pub request_timeout_s: Option<f64>,
    /// Requests per question, retries included (1 to 10).
    pub max_attempts: Option<u32>,
    /// Most reasoner requests in one search episode.
    pub max_calls_per_episode: Option<u32>,
    /// Simulated seconds a simulated search charges per reasoner call (0 to 600; default 2, the
    /// latency of a 7B model on one consumer GPU as `godhs_search::CHARGED_REASONING_S` argues;
    /// `--reasoning-s` wins).
    pub reasoning_s: Option<f64>,
    /// File holding the API key.
    pub api_key_file: Option<PathBuf>,
    /// Language-model scorer: subtract the score under the neutral prefix.
    pub lm_calibrate: Option<bool>,
    /// Language-model scorer: score by the mean log-probability per token (true) or the sum.
    pub lm_per_token: Option<bool>,
    /// Language-model scorer: probabilities are a softmax of this times the scores (0 to 100).
    pub lm_sharpness: Option<f64>,
    /// `embedded+lm:`: the model's exponent in the product with the tables, for every query (0
    /// to 10; default: 0.5 for InferRoom, 1 for SortRooms, 0.5 for carriers, 0.25 for features).
    pub lm_weight: Option<f64>,
    /// A JSON Lines file that keeps the language model's scores between runs.
    pub lm_store: Option<PathBuf>,
}

/// The JSON Schema of `godhs.toml`, pretty-printed.
pub fn config_schema_json() -> String {
    let mut s =
        serde_json::to_string_pretty(&schemars::schema_for!(ConfigFile)).unwrap_or_default();
    s.push('\n');
    s
}

/// Reads and checks a config file; errors name the file, the key and the fix.
pub fn load_config(path: &Path) -> Result<ConfigFile, crate::SetupError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("{}: cannot read the config: {e}", path.display()))?;
    parse_config(&text, &path.display().to_string())
}

/// Parses config text.
pub fn parse_config(text: &str, file: &str) -> Result<ConfigFile, crate::SetupError> {
    parse_text(text, file).map_err(crate::SetupError)
}

fn parse_text(text: &str, file: &str) -> Result<ConfigFile, String> {
    let cfg: ConfigFile = toml::from_str(text).map_err(|e| {
        format!(
            "{file}: {}\n  fix: see schema/godhs.toml.schema.json for the allowed keys",
            e.to_string().trim()
        )
    })?;
    let r = &cfg.reasoner;
    if let Some(b) = &r.backend {
        ReasonerSpec::parse(b).map_err(|e| format!("{file}: reasoner.backend: {e}"))?;
    }
    if let Some(c) = &r.cache {
        CacheMode::parse(c).ok_or_else(|| format!("{file}: reasoner.cache: `{c}` is not a mode\n  fix: use off, record, replay or replay-or-record"))?;
    }
    for (key, v) in
        [("connect_timeout_s", r.connect_timeout_s), ("request_timeout_s", r.request_timeout_s)]
    {
        if let Some(v) = v {
            if !(v.is_finite() && v > 0.0 && v <= 3600.0) {
                return Err(format!("{file}: reasoner.{key}: {v} is not a timeout\n  fix: give seconds between 0 and 3600"));
            }
        }
    }
    if let Some(v) = r.reasoning_s {
        if !(v.is_finite() && (0.0..=600.0).contains(&v)) {
            return Err(format!("{file}: reasoner.reasoning_s: {v} is out of range\n  fix: give seconds per call from 0 to 600 (0 charges nothing)"));
        }
    }
    if let Some(v) = r.lm_sharpness {
        if !(v.is_finite() && v > 0.0 && v <= 100.0) {
            return Err(format!("{file}: reasoner.lm_sharpness: {v} is out of range\n  fix: give a number above 0 and at most 100"));
        }
    }
    if let Some(v) = r.lm_weight {
        if !(v.is_finite() && (0.0..=10.0).contains(&v)) {
            return Err(format!("{file}: reasoner.lm_weight: {v} is out of range\n  fix: give a number from 0 to 10"));
        }
    }
    if r.max_reasks.is_some_and(|v| v > 5) {
        return Err(format!("{file}: reasoner.max_reasks: at most 5"));
    }
    if r.max_attempts.is_some_and(|v| v == 0 || v > 10) {
        return Err(format!("{file}: reasoner.max_attempts: between 1 and 10"));
    }
    Ok(cfg)
}

impl ConfigFile {
    /// The backend the file names, if any.
    pub fn spec(&self) -> Option<ReasonerSpec> {
        self.reasoner.backend.as_deref().and_then(|b| ReasonerSpec::parse(b).ok())
    }

    /// Settings with the file's values over the defaults.
    pub fn settings(&self) -> ReasonerSettings {
        let r = &self.reasoner;
        let mut s = ReasonerSettings::default();
        if let Some(v) = r.seed {
            s.seed = v;
        }
        if let Some(v) = r.max_reasks {
            s.max_reasks = v;
        }
        if let Some(v) = r.connect_timeout_s {
            s.connect_timeout = Duration::from_secs_f64(v);
        }
        if let Some(v) = r.request_timeout_s {
            s.request_timeout = Duration::from_secs_f64(v);
        }
        if let Some(v) = r.max_attempts {
            s.retry.max_attempts = v;
        }
        if let Some(v) = r.max_calls_per_episode {
            s.budget.max_calls = Some(v);
        }
        if let Some(c) = r.cache.as_deref().and_then(CacheMode::parse) {
            s.cache = c;
        }
        if let Some(d) = &r.cache_dir {
            s.cache_dir = d.clone();
        }
        s.api_key_file = r.api_key_file.clone();
        if let Some(v) = r.lm_calibrate {
            s.lm.calibrate = v;
        }
        if let Some(v) = r.lm_sharpness {
            s.lm.sharpness = v;
        }
        if let Some(v) = r.lm_per_token {
            s.lm.per_token = v;
        }
        if let Some(v) = r.lm_weight {
            s.lm_weight = Some(v);
        }
        s.lm_store = r.lm_store.clone();
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_full_file_parses_into_settings() {
        let cfg = parse_config("[reasoner]\nbackend = \"ollama:qwen2.5:7b\"\ncache = \"record\"\nseed = 3\nrequest_timeout_s = 2.5\n", "godhs.toml").unwrap();
        assert_eq!(cfg.spec(), Some(ReasonerSpec::Ollama("qwen2.5:7b".into())));
        let s = cfg.settings();
        assert_eq!(s.seed, 3);
        assert_eq!(s.cache, CacheMode::Record);
        assert_eq!(s.request_timeout, Duration::from_millis(2500));
    }

    #[test]
    fn bad_files_name_the_key_and_the_fix() {
        for (text, want) in [
            ("[reasoner]\nbackend = \"gpt\"\n", "reasoner.backend"),
            ("[reasoner]\ncache = \"sometimes\"\n", "reasoner.cache"),
            ("[reasoner]\nrequest_timeout_s = -1\n", "request_timeout_s"),
            ("[reasoner]\nbakend = \"order\"\n", "unknown field"),
            ("[reasoner\n", "godhs.toml"),
            ("[reasoner]\nmax_attempts = 0\n", "max_attempts"),
            ("[reasoner]\nlm_weight = -1\n", "lm_weight"),
            ("[reasoner]\nlm_sharpness = 0\n", "lm_sharpness"),
            ("[reasoner]\nreasoning_s = -2\n", "reasoning_s"),
        ] {
            let e = parse_config(text, "godhs.toml").unwrap_err();
            assert!(e.0.contains(want), "{text:?}: {e}");
        }
    }
}

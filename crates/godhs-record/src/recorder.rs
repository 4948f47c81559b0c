//! The recording's writer: one MCAP file, written as the search goes.

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use godhs_msgs::{
    encode, schema_text, Detection3DArray, MarkerArray, OccupancyGrid, RosMessage, StringMsg,
    TfMessage,
};
use godhs_robot::{CameraPose, CarrierSighting, Detection, OccupancyMap, Referee, Robot};
use godhs_scene::Pose2;
use godhs_search::{Event, SearchObserver};

use crate::convert::{detections_message, grid_message, nanos, scan_message, tf_message};
use crate::markers::Markers;

/// Simulated seconds between two snapshots of `/map` during exploration: often enough to watch
/// the map grow, rare enough that a house's recording stays small (a snapshot is the whole grid,
/// and zstd packs its long runs of equal cells).
pub const MAP_PERIOD_S: f64 = 30.0;

/// Why a recording could not be written.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The file cannot be created (before the search starts).
    #[error("{path}: cannot create the recording: {message}\n  fix: give a path in a folder that exists and that you may write to")]
    Create {
        /// The path.
        path: PathBuf,
        /// What the system said.
        message: String,
    },
    /// Writing failed during the search (a full disk, a file removed); the recording is cut at
    /// the last chunk written.
    #[error("{path}: writing the recording failed: {message}")]
    Write {
        /// The path.
        path: PathBuf,
        /// What failed.
        message: String,
    },
}

/// The writer and what the markers remember, behind one `RefCell`: the robot wrapper and the
/// search observer both write while the search runs on one thread.
struct State {
    writer: Option<mcap::Writer<BufWriter<File>>>,
    channels: BTreeMap<&'static str, u16>,
    sequence: u32,
    error: Option<String>,
    markers: Markers,
    last_map_s: Option<f64>,
    outcome: String,
}

/// A recording being written; see the crate docs. Share it by reference between a
/// [`crate::RecordingRobot`] and the search (as its observer: `Some(&mut &recorder)`), then
/// [`Recorder::finish`] it.
pub struct Recorder {
    path: PathBuf,
    state: RefCell<State>,
}

impl std::fmt::Debug for Recorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Recorder").field("path", &self.path).finish_non_exhaustive()
    }
}

fn channel<T: RosMessage>(
    w: &mut mcap::Writer<BufWriter<File>>,
    topic: &str,
) -> mcap::McapResult<u16> {
    let schema = w.add_schema(T::TYPE_NAME, "ros2msg", schema_text::<T>().as_bytes())?;
    w.add_channel(schema, topic, "cdr", &BTreeMap::new())
}

impl Recorder {
    /// Creates the file at `path` and writes its header, channels and `metadata` (name `godhs`:
    /// scene, target, strategy, reasoner, seed, revision, as the caller gives them).
    pub fn create(
        path: &Path,
        metadata: &BTreeMap<String, String>,
    ) -> Result<Recorder, RecordError> {
        let create = |e: &dyn std::fmt::Display| RecordError::Create {
            path: path.to_owned(),
            message: e.to_string(),
        };
        let file = File::create(path).map_err(|e| create(&e))?;
        let opts = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .profile("ros2")
            .library(concat!("godhs ", env!("CARGO_PKG_VERSION")));
        let mut w = opts.create(BufWriter::new(file)).map_err(|e| create(&e))?;
        let mut channels = BTreeMap::new();
        let mut add = |w: &mut mcap::Writer<_>| -> mcap::McapResult<()> {
            channels.insert("/map", channel::<OccupancyGrid>(w, "/map")?);
            channels.insert("/tf", channel::<TfMessage>(w, "/tf")?);
            channels
                .insert("/godhs/detections", channel::<Detection3DArray>(w, "/godhs/detections")?);
            channels.insert("/godhs/markers", channel::<MarkerArray>(w, "/godhs/markers")?);
            channels.insert("/godhs/decisions", channel::<StringMsg>(w, "/godhs/decisions")?);
            channels.insert("/godhs/trace", channel::<StringMsg>(w, "/godhs/trace")?);
            w.write_metadata(&mcap::records::Metadata {
                name: "godhs".into(),
                metadata: metadata.clone(),
            })
        };
        add(&mut w).map_err(|e| create(&e))?;
        let rec = Recorder {
            path: path.to_owned(),
            state: RefCell::new(State {
                writer: Some(w),
                channels,
                sequence: 0,
                error: None,
                markers: Markers::default(),
                last_map_s: None,
                outcome: String::new(),
            }),
        };
        Ok(rec)
    }

    /// Draws the true rooms and their types under `evaluation/` (ground truth, for people
    /// reading the recording; the search never sees them).
    pub fn draw_truth(&self, referee: &Referee, t_s: f64) {
        if let Ok(mut st) = self.state.try_borrow_mut() {
            let types = &referee.scene.ground_truth().room_types;
            st.markers.truth = referee
                .scene
                .layout()
                .rooms
                .iter()
                .map(|r| (r.polygon.clone(), types.get(&r.id).cloned().unwrap_or_default()))
                .collect();
        }
        self.write("/godhs/markers", t_s, &crate::markers::true_rooms(referee));
    }

    /// Writes one message; the first failure is kept for [`Recorder::finish`] and later writes
    /// are dropped (the search goes on: a recording never stops a robot).
    pub(crate) fn write<T: RosMessage>(&self, topic: &'static str, t_s: f64, msg: &T) {
        let Ok(mut st) = self.state.try_borrow_mut() else { return };
        let st = &mut *st;
        if st.error.is_some() {
            return;
        }
        let Some(w) = st.writer.as_mut() else { return };
        let Some(&channel_id) = st.channels.get(topic) else {
            st.error = Some(format!("no channel {topic}"));
            return;
        };
        let data = match encode(msg) {
            Ok(d) => d,
            Err(e) => {
                st.error = Some(e.to_string());
                return;
            }
        };
        st.sequence = st.sequence.wrapping_add(1);
        let t = nanos(t_s);
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence: st.sequence,
            log_time: t,
            publish_time: t,
        };
        if let Err(e) = w.write_to_known_channel(&header, &data) {
            st.error = Some(e.to_string());
        }
    }

    /// The recording's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The base (and, where given, the camera) at `t_s`.
    pub(crate) fn tf(&self, t_s: f64, base: Pose2, camera: Option<&CameraPose>) {
        self.write("/tf", t_s, &tf_message(t_s, base, camera));
    }

    /// A snapshot of the map, unless one was written less than [`MAP_PERIOD_S`] ago
    /// (`force`: write it anyway).
    pub(crate) fn map(&self, t_s: f64, map: &OccupancyMap, force: bool) {
        let due = {
            let Ok(mut st) = self.state.try_borrow_mut() else { return };
            let due = force || st.last_map_s.is_none_or(|l| t_s - l >= MAP_PERIOD_S);
            if due {
                st.last_map_s = Some(t_s);
            }
            due
        };
        if due {
            self.write("/map", t_s, &grid_message(t_s, map));
        }
    }

    /// One view's detections.
    pub(crate) fn detections(&self, t_s: f64, dets: &[Detection], carriers: &[CarrierSighting]) {
        self.write("/godhs/detections", t_s, &detections_message(t_s, dets, carriers));
    }

    /// A focused scan of `carrier`.
    pub(crate) fn scan(&self, t_s: f64, carrier: &CarrierSighting) {
        self.write("/godhs/detections", t_s, &scan_message(t_s, carrier));
    }

    /// Writes the last map and the outcome (metadata `godhs.end`), closes the file and returns
    /// its path; the first write error, if any, instead.
    pub fn finish(&self, robot: &dyn Robot) -> Result<PathBuf, RecordError> {
        self.map(robot.time_s(), robot.map(), true);
        let write_err = |message: String| RecordError::Write { path: self.path.clone(), message };
        let mut st = self.state.try_borrow_mut().map_err(|e| write_err(e.to_string()))?;
        if let Some(e) = st.error.take() {
            return Err(write_err(e));
        }
        let outcome = st.outcome.clone();
        let Some(mut w) = st.writer.take() else {
            return Err(write_err("the recording was finished already".into()));
        };
        let mut end = BTreeMap::new();
        end.insert("outcome".to_owned(), outcome);
        end.insert("end_time_s".to_owned(), format!("{:.6}", robot.time_s()));
        w.write_metadata(&mcap::records::Metadata { name: "godhs.end".into(), metadata: end })
            .and_then(|_| w.finish().map(|_| ()))
            .map_err(|e| write_err(e.to_string()))?;
        Ok(self.path.clone())
    }
}

impl SearchObserver for &Recorder {
    fn event(&mut self, event: &Event, robot: &dyn Robot) {
        let t = robot.time_s();
        let line = serde_json::to_string(event).unwrap_or_default();
        let msg = StringMsg { data: line };
        self.write("/godhs/trace", t, &msg);
        if matches!(event, Event::Decision { .. }) {
            self.write("/godhs/decisions", t, &msg);
        }
        let markers = match self.state.try_borrow_mut() {
            Ok(mut st) => {
                if let Event::End { outcome, .. } = event {
                    st.outcome.clone_from(outcome);
                }
                st.markers.on_event(event, robot, t)
            }
            Err(_) => None,
        };
        if let Some(m) = markers {
            self.write("/godhs/markers", t, &m);
        }
    }
}

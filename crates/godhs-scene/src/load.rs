//! Reading and writing scene files: text -> [`RawScene`] -> [`Scene`], and back.

use std::path::Path;

use crate::error::SceneError;
use crate::model::Scene;
use crate::raw::{RawCarrier, RawDoor, RawItem, RawPose, RawRoom, RawScene, RawWall, FORMAT};
use crate::validate::{limits::MAX_FILE_BYTES, validate};

/// Parses scene JSON into the raw types; `file` names the source in errors.
pub fn parse_raw(text: &str, file: &str) -> Result<RawScene, SceneError> {
    if text.trim().is_empty() {
        return Err(SceneError::Parse {
            file: file.to_owned(),
            line: 0,
            column: 0,
            path: "/".into(),
            message: "the file is empty".into(),
            fix: format!("write a scene document: {{\"format\": \"{FORMAT}\", ...}} (see `godhs scene schema`)"),
        });
    }
    if !text.trim_start().starts_with('{') {
        let line = text.lines().position(|l| !l.trim().is_empty()).map_or(0, |l| l + 1);
        return Err(SceneError::Parse {
            file: file.to_owned(),
            line,
            column: 0,
            path: "/".into(),
            message: "the document is not a JSON object".into(),
            fix: format!("a scene file is one JSON object: {{\"format\": \"{FORMAT}\", ...}} (see `godhs scene schema`)"),
        });
    }
    let mut de = serde_json::Deserializer::from_str(text);
    let result: Result<RawScene, _> = serde_path_to_error::deserialize(&mut de);
    let raw = result.map_err(|e| {
        let path = json_pointer_of(e.path());
        let inner = e.into_inner();
        parse_error(file, path, &inner)
    })?;
    de.end().map_err(|e| parse_error(file, "/".into(), &e))?;
    Ok(raw)
}

fn parse_error(file: &str, path: String, e: &serde_json::Error) -> SceneError {
    use serde_json::error::Category;
    let message = serde_message(e);
    let fix = match e.classify() {
        Category::Eof => "the document ends early: the file may be truncated; close every brace and bracket".to_owned(),
        Category::Syntax if message.contains("recursion limit") => {
            "the document nests too deeply (at most 128 levels); a scene needs only a few".to_owned()
        }
        Category::Syntax => "fix the JSON syntax at that position (numbers must be finite: JSON has no NaN or Infinity)".to_owned(),
        Category::Data if message.starts_with("unknown field") => {
            "remove or correct the field; `godhs scene schema` lists the allowed fields".to_owned()
        }
        Category::Data if message.starts_with("missing field") => "add the field; `godhs scene schema` describes it".to_owned(),
        Category::Data => "give the value the type the schema expects (`godhs scene schema`)".to_owned(),
        Category::Io => "check that the file can be read".to_owned(),
    };
    SceneError::Parse {
        file: file.to_owned(),
        line: e.line(),
        column: e.column(),
        path,
        message,
        fix,
    }
}

/// serde_json's message without the " at line L column C" it appends (reported separately).
pub(crate) fn serde_message(e: &serde_json::Error) -> String {
    let msg = e.to_string();
    match msg.rfind(" at line ") {
        Some(i) => msg[..i].to_owned(),
        None => msg,
    }
}

/// Converts serde_path_to_error's path into a JSON Pointer.
pub(crate) fn json_pointer_of(path: &serde_path_to_error::Path) -> String {
    use serde_path_to_error::Segment;
    let mut out = String::new();
    for seg in path.iter() {
        out.push('/');
        match seg {
            Segment::Seq { index } => out.push_str(&index.to_string()),
            Segment::Map { key } => out.push_str(&key.replace('~', "~0").replace('/', "~1")),
            Segment::Enum { variant } => out.push_str(variant),
            Segment::Unknown => out.push('?'),
        }
    }
    if out.is_empty() {
        out.push('/');
    }
    out
}

/// Parses and validates scene JSON; `file` names the source in errors.
pub fn scene_from_str(text: &str, file: &str) -> Result<Scene, SceneError> {
    validate(&parse_raw(text, file)?, file)
}

/// Reads, parses and validates a scene file.
pub fn load_scene(path: &Path) -> Result<Scene, SceneError> {
    let text = read_text(path)?;
    scene_from_str(&text, &path.display().to_string())
}

/// Reads a text file of at most [`MAX_FILE_BYTES`].
pub fn read_text(path: &Path) -> Result<String, SceneError> {
    let io = |source| SceneError::Io { path: path.to_owned(), source };
    let meta = std::fs::metadata(path).map_err(io)?;
    if meta.len() > MAX_FILE_BYTES {
        return Err(SceneError::TooLarge {
            file: path.display().to_string(),
            bytes: meta.len(),
            limit: MAX_FILE_BYTES,
        });
    }
    let bytes = std::fs::read(path).map_err(io)?;
    String::from_utf8(bytes).map_err(|e| SceneError::Parse {
        file: path.display().to_string(),
        line: 0,
        column: 0,
        path: "/".into(),
        message: format!(
            "the file is not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        ),
        fix: "save the file as UTF-8 JSON".into(),
    })
}

/// The raw form of a validated scene, ready to be written. Walls and doors are written out
/// explicitly; polygons are counter-clockwise.
pub fn to_raw(scene: &Scene) -> RawScene {
    let l = scene.layout();
    let t = scene.ground_truth();
    let pose = |p: crate::geom::Pose2| RawPose { x: p.x, y: p.y, yaw_rad: p.yaw_rad };
    RawScene {
        format: FORMAT.to_owned(),
        name: scene.name().to_owned(),
        source: None,
        robot_start: pose(l.robot_start),
        rooms: l
            .rooms
            .iter()
            .map(|r| RawRoom {
                id: r.id.0.clone(),
                room_type: t.room_types.get(&r.id).cloned().unwrap_or_default(),
                polygon: r.polygon.iter().map(|p| [p.x, p.y]).collect(),
            })
            .collect(),
        walls: Some(
            l.walls
                .iter()
                .map(|w| RawWall {
                    id: w.id.0.clone(),
                    start: [w.start.x, w.start.y],
                    end: [w.end.x, w.end.y],
                    thickness_m: w.thickness_m,
                    height_m: w.height_m,
                })
                .collect(),
        ),
        doors: l
            .doors
            .iter()
            .map(|d| RawDoor {
                id: d.id.0.clone(),
                rooms: d.rooms.iter().map(|r| r.0.clone()).collect(),
                center: [d.center.x, d.center.y],
                width_m: d.width_m,
                kind: d.kind,
            })
            .collect(),
        carriers: l
            .carriers
            .iter()
            .map(|c| RawCarrier {
                id: c.id.0.clone(),
                label: c.label.clone(),
                room: c.room.0.clone(),
                pose: pose(c.pose),
                size_m: c.size_m,
                elevation_m: c.elevation_m,
                openable: c.openable,
                features: c.features.iter().collect(),
            })
            .collect(),
        items: t
            .items
            .iter()
            .map(|i| RawItem {
                id: i.id.0.clone(),
                label: i.label.clone(),
                carrier: i.carrier.0.clone(),
                feature: i.feature,
                position: [i.position.x, i.position.y, i.position.z],
                size_m: Some(i.size_m),
            })
            .collect(),
    }
}

/// Pretty JSON of a raw scene, with a trailing newline.
pub fn raw_to_json(raw: &RawScene) -> String {
    let mut s = serde_json::to_string_pretty(raw).unwrap_or_default();
    s.push('\n');
    s
}

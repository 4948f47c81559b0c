//! Seeded generator (placeholder while being written).
use crate::error::SceneError;
use crate::raw::RawScene;
/// Generator settings.
pub struct GenerateConfig { /// rooms
pub rooms: usize, /// seed
pub seed: u64 }
/// Generates.
pub fn generate_raw(_c: &GenerateConfig) -> Result<RawScene, SceneError> { todo!() }

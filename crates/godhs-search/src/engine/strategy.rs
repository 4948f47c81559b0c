//! The strategies behind one trait: each lives in its own module of [`super`] and is registered
//! once, in [`of`] (with its name in [`crate::config::Strategy`]). A strategy orders the search
//! units; the engine's primitives (look at a unit, scan a carrier, ask the reasoner, distances on
//! the robot's map) and its state are the engine's own.

use super::{coverage, flat, godhs, godhs_plus, oracle, random, Engine};
use crate::config::Strategy;

/// One order of the search units.
pub(crate) trait SearchStrategy {
    /// Runs the strategy's own order on `e` until it is done (found, budget spent or its order
    /// exhausted); the engine's exhaustive pass follows.
    fn search(&self, e: &mut Engine<'_>);
}

/// The registered strategy of each name.
pub(super) fn of(s: Strategy) -> &'static dyn SearchStrategy {
    match s {
        Strategy::Godhs => &godhs::Godhs,
        Strategy::Coverage => &coverage::Coverage,
        Strategy::Random => &random::Random,
        Strategy::Oracle => &oracle::Oracle,
        Strategy::Flat => &flat::Flat,
        Strategy::GodhsPlus => &godhs_plus::GodhsPlus,
    }
}

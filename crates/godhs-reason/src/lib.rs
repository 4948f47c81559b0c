//! # godhs-reason: the language reasoner layer (to be built; see the reasoner issues)
//!
//! Every level of the GODHS hierarchy asks a question (paper Algorithm 1, eqs. 1-3): InferRoom,
//! SortRooms, ClassifyCarrier, SortCarriers, ReasonFeatures. This crate will hold one small
//! reasoner trait, structured prompts, the clean / reason / correct pipeline of Fig. 3 that only
//! lets validated decisions out, the embedded offline reasoner (the default), and the Ollama and
//! OpenAI-compatible backends behind Cargo features.
//!
//! It may depend on `godhs-scene` only (for labels and the [`godhs_scene::Feature`] set); it
//! never sees ground truth. Nothing is implemented yet.

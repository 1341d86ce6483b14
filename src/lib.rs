//! # quadron
//!
//! The shared data model and MCAP record format of the quadron toolkit: what a run, a frame, a
//! contact and a wall state are, and how they go to and from MCAP. The simulator (`sim`) writes
//! through [`record`]; the independent analysis (`cells`) reads through [`load`].
//!
//! Pipeline: simulate → **record** → **load** → cells → stress → ellipse → statistics → figures.

pub mod error;
pub mod schema;
pub mod model;
pub mod record;
pub mod load;
pub mod scene;

pub use error::{Error, Result};
pub use schema::{Contacts, Particles, Phase, Run, Stats, Walls, SCHEMA_VERSION};

//! The data model shared by the simulator and the analysis.
//!
//! The per-frame tables are the schema types themselves ([`Particles`], [`Contacts`],
//! [`Walls`]): each is a set of packed columns, so the simulator fills vectors and the analysis
//! moves them into dataframes without row-by-row objects.

mod frame;
mod ids;
pub mod synthetic;

pub use frame::{time_to_ns, Frame};
pub use ids::{is_wall, Wall, WALL_BOTTOM, WALL_LEFT, WALL_RIGHT, WALL_TOP};

pub use crate::schema::{Contacts, Particles, Phase, PhaseSpec, Run, Stats, Walls};

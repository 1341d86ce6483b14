//! One recorded instant: the grains, their contacts and the walls.

use crate::schema::{Contacts, Particles, Walls};

/// An analysis frame: `/particles`, `/contacts` and `/walls` messages that share a frame index
/// and a time. Columns are packed vectors (see the schema docs for units).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Frame {
    pub particles: Particles,
    pub contacts: Contacts,
    pub walls: Walls,
}

impl Frame {
    /// Frame index.
    pub fn index(&self) -> u64 {
        self.particles.frame
    }

    /// Simulation time t \[s\].
    pub fn time(&self) -> f64 {
        self.particles.time
    }

    /// Number of grains.
    pub fn grain_count(&self) -> usize {
        self.particles.id.len()
    }

    /// Number of contacts (grain-grain and grain-wall).
    pub fn contact_count(&self) -> usize {
        self.contacts.i.len()
    }
}

/// Simulation time \[s\] to MCAP log time \[ns\]. Log time is always simulation time, never the
/// wall clock. Negative or non-finite times map to 0.
pub fn time_to_ns(t: f64) -> u64 {
    if t.is_finite() && t > 0.0 {
        (t * 1e9).round() as u64
    } else {
        0
    }
}

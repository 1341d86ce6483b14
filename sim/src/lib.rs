//! quadron-sim: the soft-contact polygon DEM of the paper's appendix (after Matuttis & Chen,
//! *Understanding the Discrete Element Method*, 2014) and the biaxial protocol that drives it.
//!
//! Engine: [`geometry`] (regular polygons and their exact overlap), [`contact`] (the force
//! law), [`world`] (grains, walls, time step), [`mod@bench`] (the reference workload).

pub mod bench;
pub mod contact;
pub mod geometry;
pub mod world;

pub use world::{SimError, World};

// Protocol, config, CLI and recording (owned by the protocol helper).
pub mod campaign;
pub mod cli;
pub mod commands;
pub mod config;
pub mod protocol;

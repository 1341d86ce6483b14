//! # quadron
//!
//! The shared data model and MCAP record format of the quadron toolkit: what a run, a frame, a
//! contact and a wall state are, and how they go to and from MCAP. The simulator (`sim`) writes
//! through [`record`]; the independent analysis (`cells`) reads through [`load`].
//!
//! Pipeline: simulate → **record** → **load** → cells → stress → ellipse → statistics → figures.
//!
//! ```
//! use quadron::model::synthetic::synthetic_frame;
//! use quadron::record::{RecordWriter, WriteOptions};
//! use quadron::load::RecordReader;
//!
//! let dir = tempfile::tempdir()?;
//! let path = dir.path().join("run.mcap");
//!
//! // Write: the run once, then analysis frames (packed columns, SI units).
//! let mut w = RecordWriter::create(&path, WriteOptions::default())?;
//! w.write_run(&quadron::Run { schema_version: quadron::SCHEMA_VERSION, seed: 7, ..Default::default() })?;
//! let frame = synthetic_frame(100, 240, 0, 1);
//! w.write_frame(&frame)?;
//! w.finish()?;
//!
//! // Read back, streaming: every f32 column is bit-identical.
//! let r = RecordReader::open(&path)?;
//! assert_eq!(r.run().seed, 7);
//! let frames: Vec<_> = r.frames()?.collect::<quadron::Result<_>>()?;
//! assert_eq!(frames, vec![frame]);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod error;
pub mod schema;
pub mod model;
pub mod record;
pub mod load;
pub mod scene;

pub use error::{Error, Result};
pub use schema::{Contacts, Particles, Phase, Run, Stats, Walls, SCHEMA_VERSION};

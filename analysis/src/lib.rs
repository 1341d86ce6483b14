//! # quadron-analysis
//!
//! Independent cell analysis of quadron MCAP recordings (paper Sections II.B and III): it reads
//! `/run`, `/particles`, `/contacts` and `/walls` through [`quadron::load`] and never links the
//! simulator. Modules in pipeline order:
//!
//! 1. [`load`] — a recorded [`quadron::model::Frame`] → validated column slices (hot path) and
//!    Polars DataFrames (inspection).
//! 2. [`rattlers`] — iterative removal of grains with fewer than `min_contacts` contacts.
//! 3. [`network`] — the planar contact graph (CSR half-edges, each vertex's contacts ordered by
//!    angle; the four walls are vertices joined at the box corners).
//! 4. [`cells`] — the faces of that graph: interior cells of order k, wall cells, outer faces,
//!    Euler's relation, ⟨k⟩ with its boundary terms.
//! 5. [`quadrons`] — Blumenfeld quadron areas A_pc and grain areas A_p.
//! 6. [`stress`] — grain stresses σ_p (paper Eq. 2), cell stresses σ_c (Eq. 3), principal values,
//!    the boundary (wall) stress identity.
//! 7. [`ellipse`] — the ellipse closest to a cell's contacts: aspect ratio α, angle θc.
//! 8. [`orientation`] — Δθ = θc − θs and the stability measure τ.
//! 9. [`frame_analysis`] — one frame → column outputs ([`frame_columns`]).
//! 10. [`tables`] — columns → Polars DataFrames → Parquet; [`summary`] — `summary.json`.
//! 11. [`scene`] — Foxglove `SceneUpdate` of the cells and their ellipses.
//! 12. [`mod@bench`] — synthetic disordered packings and the stage-split throughput benchmark.
//!
//! Sign convention throughout: **compression positive**. Angles in outputs are in degrees.

pub mod error;
pub mod cpu_clock;
pub mod cpu;
pub mod heap;
pub mod load;
pub mod rattlers;
pub mod union_find;
pub mod network;
pub mod cells;
pub mod quadrons;
pub mod atan2;
pub mod stress;
pub mod ellipse;
pub mod orientation;
pub mod frame_columns;
pub mod frame_analysis;
pub mod delta_packed;
pub mod float_nulls;
pub mod table_pages;
pub mod tables;
pub mod summary;
pub mod scene;
pub mod bench;
pub mod cli;
pub mod commands;
pub mod statistics;
pub mod figures;

pub use error::{Error, Result};

//! Figures 1–3 and 10: drawn over real recorded frames (placeholder until wired).

use std::path::Path;

use super::{DrawErr, Drawn, Inputs};

/// Draw a geometry figure.
pub fn render(n: u32, inp: &Inputs, out: &Path) -> Drawn {
    let _ = (n, inp, out);
    Err(DrawErr::Missing("geometry figures are not wired yet".into()))
}

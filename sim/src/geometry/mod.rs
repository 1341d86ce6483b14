//! Geometry of regular polygons and of their exact overlap.
//!
//! * [`shape`]: a regular N-gon of circum-radius r — vertices, exact area, moment of inertia.
//! * [`angle`]: angle wrapping and a cheap bounded-error `atan2` used only to *select* edges.
//! * [`clip`]: labelled Sutherland–Hodgman clipping of a convex polygon and the summary of the
//!   overlap polygon (area A, centroid P, boundary intersection points, tangent t).
//! * [`overlap`]: polygon–polygon overlap restricted to the local edge chains (no O(N²) loop).
//! * [`separation`]: separating-axis rejection on the edges facing the other polygon.
//! * [`topology`]: the edge cycle of an overlap, computed from again without clipping
//!   while a certificate says it holds.
//! * [`halfplane`]: polygon–wall (half-plane) overlap.
//! * [`naive`]: the O(N·M) full-polygon reference used by the tests.

pub mod angle;
pub mod clip;
pub mod halfplane;
pub mod naive;
pub mod overlap;
pub mod separation;
pub mod shape;
pub mod topology;

pub use clip::{ClipPoly, Overlap};
pub use halfplane::{halfplane_overlap, WallOverlap};
pub use overlap::{polygon_overlap, PolygonRef, Scratch};
pub use shape::{polygon_area, polygon_inertia, UnitPolygon};

//! quadron-sim: soft-contact polygon DEM (work in progress).

//! quadron-analysis (work in progress).

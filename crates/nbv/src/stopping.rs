//! `stopping` (under construction).

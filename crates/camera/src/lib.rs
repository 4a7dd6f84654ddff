//! `camera` (under construction).

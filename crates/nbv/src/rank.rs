//! `rank` (under construction).

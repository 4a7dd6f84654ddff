//! `select` (under construction).

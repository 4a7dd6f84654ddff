//! `scene` (under construction).

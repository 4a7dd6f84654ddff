//! `nbv` (under construction).

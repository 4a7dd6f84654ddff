//! `viewpoints` (under construction).

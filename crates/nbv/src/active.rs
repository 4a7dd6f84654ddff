//! `active` (under construction).

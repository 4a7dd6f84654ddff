//! `cost` (under construction).

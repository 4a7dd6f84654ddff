//! `fisher` (under construction).

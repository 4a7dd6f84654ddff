//! `simulate` (under construction).

//! `estimate` (under construction).

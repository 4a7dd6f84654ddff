//! `generate` (under construction).

//! `problem` (under construction).

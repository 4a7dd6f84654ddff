//! `fisher` (under construction): Fisher information and information gain.

pub mod accumulate;

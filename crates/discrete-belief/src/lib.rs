//! `discrete_belief` (under construction).

//! Streaming accumulation of Fisher information (under construction).

//! Per-policy summary statistics.

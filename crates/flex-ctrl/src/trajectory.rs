//! Reference trajectories (in progress)

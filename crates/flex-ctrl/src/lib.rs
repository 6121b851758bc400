//! # flex-ctrl — controllers and trajectories for flexible robot arms, `no_std`, no heap
//!
//! Every law separates its configuration (gains, a model copy for model-based terms, set up once
//! and read through `&self`) from its state (integrators, previous values, behind `&mut`), and
//! does bounded, constant work per `update`.
#![cfg_attr(not(feature = "std"), no_std)]

pub mod law;
pub mod laws;
pub mod trajectory;

pub use law::{ControlLaw, Output, TorqueLimits};

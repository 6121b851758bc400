//! The experiments the real-time figures of `docs/performance.md` measure, by shipped scenario
//! name (`flexarm::shipped`; `python/flexarm/scenarios/<name>.toml` is their one definition):
//! the closed-loop benches, the instruction counts and the sub-step sweep. Shared by
//! `benches/closed_loop.rs` and the measurement examples (`#[path]`).
//!
//! One loop per plant and law the paper experiments run (the old `flexarm::experiments` names
//! in brackets): the stretched-time and 20 rad/s variants of the seed 004 loops step the same
//! code with other numbers; the rigid-model laws alone and the seed 002 inversion law run away
//! by design (the inversion law's `update` is measured on its own).
#![allow(dead_code)] // each user takes what it needs

/// The measured experiments, in the order of the tables.
pub const EXPERIMENTS: &[&str] = &[
    // De Luca–Siciliano, two-link flexible arm [deluca_siciliano_pd, deluca_siciliano_eq30]
    "deluca_siciliano_eq8",
    "deluca_siciliano_eq30",
    // Cheong–Chung–Youm eq. 5, ε = 0.5, same arm horizontal [cheong_chung_youm]
    "cheong_chung_youm_regulation_eps05",
    // De Luca–Lanari–Ulivi, two-segment arm, quintic [dlu_linear, dlu_direct, dlu_indirect,
    // dlu_mixed]
    "deluca_lanari_ulivi_linear",
    "deluca_lanari_ulivi_direct",
    "deluca_lanari_ulivi_indirect_quintic",
    "deluca_lanari_ulivi_mixed",
    // Feliu–Rattan–Brown, one-link arm + joint friction [feliu_nested, feliu_joint_pd]
    "feliu_nested_loops",
    "feliu_joint_pd",
    // Taghirad–Khosravi §6.1, single elastic joint, dη/dt [spong_nominal, spong_worst,
    // robust_worst]; the old robust_nominal (the robust law on the nominal plant: the same
    // step as robust_worst with other numbers) has no shipped scenario.
    "taghirad_khosravi_spong_nominal",
    "taghirad_khosravi_spong_worst_case_real_time",
    "taghirad_khosravi_robust_worst_case_real_time",
    // Taghirad–Khosravi §6.2, two-link elastic joint, ±100 N m [tk_two_link]
    "taghirad_khosravi_two_link_composite",
];

/// The seed 002 inversion law (eq. 37): its closed loop runs away by design, so its `update`
/// is measured alone, at the state of [`INVERSION_STATE_FROM`] warmed up (mid-motion).
pub const INVERSION: &str = "deluca_lanari_ulivi_inversion";
/// The loop whose warmed-up state the inversion law's `update` is measured at.
pub const INVERSION_STATE_FROM: &str = "deluca_lanari_ulivi_linear";

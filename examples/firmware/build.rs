//! The design half, at build time on the host (`flexarm_firmware_support::design`): reads the
//! shipped scenario `python/flexarm/scenarios/deluca_siciliano_eq8.toml` (anything in it this
//! firmware cannot run fails the build naming the field), designs eq. 8 on the f64 model (δ_des
//! from eq. 9, the gravity feedforward g_θ(θ_des, δ_des)) and writes every number to
//! `$OUT_DIR/scenario.rs`, which src/main.rs `include!`s. memory.x reaches the linker from the
//! support crate.
use flexarm_firmware_support::design::{fail, Constants, Experiment};

const FIRMWARE: &str = "firmware";

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    let experiment = Experiment::read(FIRMWARE);
    let eq8 = experiment.eq8().unwrap_or_else(|e| fail(FIRMWARE, &e));
    let mut constants = Constants::new("examples/firmware/build.rs");
    constants.experiment(&experiment, &eq8);
    constants.write("scenario.rs");
}

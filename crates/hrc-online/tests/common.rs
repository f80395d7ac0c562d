//! Shared helpers of the integration tests.
#![allow(dead_code)]
use std::path::PathBuf;

use hrc_online::OnlineConfig;
use hrc_scenario::Scenario;

/// The bundled scenario.
pub fn scenario_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/handover_change.toml")
}

/// The bundled scenario, loaded.
pub fn handover() -> Scenario {
    Scenario::load(&scenario_path()).expect("handover_change.toml loads")
}

/// Its online configuration.
pub fn handover_config() -> OnlineConfig {
    OnlineConfig::from_scenario(&handover()).unwrap()
}

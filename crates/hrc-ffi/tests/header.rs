//! `include/hrc.h` is what cbindgen 0.29 generates from this crate: regenerated to a string and
//! compared, so that CI needs no cbindgen binary. `HRC_UPDATE_HEADER=1 cargo test --release -p
//! hrc-ffi --test suite header::` rewrites it.

use std::path::PathBuf;

fn generate() -> String {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).expect("cbindgen.toml");
    // From lib.rs, cbindgen follows the `mod` declarations (no `cargo metadata` run needed).
    let bindings = cbindgen::Builder::new()
        .with_config(config)
        .with_src(dir.join("src/lib.rs"))
        .generate()
        .expect("cbindgen generates the header");
    let mut out = Vec::new();
    bindings.write(&mut out);
    String::from_utf8(out).expect("UTF-8 header")
}

#[test]
fn committed_header_is_up_to_date() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../include/hrc.h");
    let fresh = generate();
    if std::env::var_os("HRC_UPDATE_HEADER").is_some() {
        std::fs::write(&path, &fresh).expect("write include/hrc.h");
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == fresh,
        "include/hrc.h is out of date: run `HRC_UPDATE_HEADER=1 cargo test --release -p hrc-ffi --test suite header::`"
    );
    for f in ["hrc_online_free(", "hrc_robot_free(", "hrc_scenario_free("] {
        assert_eq!(fresh.matches(f).count(), 1, "{f} declared more than once");
    }
    for f in [
        "hrc_online_step",
        "hrc_online_set_param",
        "hrc_online_reset",
        "hrc_robot_rnea",
        "hrc_robot_jacobian",
        "hrc_scenario_from_toml",
        "hrc_last_error",
        "HRC_STATUS_ERR_UNKNOWN_PARAMETER = -4",
    ] {
        assert!(fresh.contains(f), "{f} missing from the header");
    }
}

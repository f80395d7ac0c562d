//! `run.mcap` from the facade: written in the same result set as the CSVs, one message per logged
//! sample, the URDF on `/robot_description`; no bag for a streamed report.
//! (The readers rosbags and mcap-ros2-support check the contents: tests/ros2, scripts/ros_ci.sh.)

use std::path::Path;

fn panda() -> hrc::Scenario {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/panda_handover.toml");
    hrc::Scenario::load(&p).unwrap()
}

#[test]
fn panda_bag_is_written_with_the_run() {
    let sc = panda();
    let r = hrc::run(&sc, &hrc::RunOptions::default()).unwrap();
    assert!(r.status().is_ok());
    let dir = tempfile::tempdir().unwrap();
    let opts = hrc::WriteOptions { figures: false };
    let files = hrc::write_run_with_bag(&sc, &r, dir.path(), &opts).unwrap();
    let names: Vec<String> = files
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert!(names.contains(&"run.mcap".to_string()) && names.contains(&"tracking.csv".into()));
    let bytes = std::fs::read(dir.path().join(hrc::MCAP_FILE)).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let n = r.closed_loop.as_ref().unwrap().result.series.len() as u64;
    let counts = &summary.stats.as_ref().unwrap().channel_message_counts;
    for c in summary.channels.values() {
        let once = ["/robot_description", "/hrc/plan", "/hrc/status"].contains(&c.topic.as_str());
        assert_eq!(counts[&c.id], if once { 1 } else { n }, "{}", c.topic);
    }
    let description = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(Result::unwrap)
        .find(|m| m.channel.topic == "/robot_description")
        .unwrap();
    // CDR header, uint32 length, then the vendored URDF text.
    let urdf = hrc_robot::sample_models::PANDA_URDF.as_bytes();
    assert_eq!(&description.data[8..8 + urdf.len()], urdf);
    // /hrc/plan: Time (8 bytes), frame_id (uint32 length, bytes, NUL), padding to 4, pose count.
    let plan = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(Result::unwrap)
        .find(|m| m.channel.topic == "/hrc/plan")
        .unwrap();
    let u32_at = |i: usize| u32::from_le_bytes(plan.data[i..i + 4].try_into().unwrap()) as usize;
    let frame_len = u32_at(12);
    let count_at = 4 + (12 + frame_len).div_ceil(4) * 4;
    let planned = r.plan.as_ref().unwrap().samples();
    assert!(planned > hrc::MAX_PLAN_POSES);
    assert_eq!(u32_at(count_at), hrc::MAX_PLAN_POSES);
    assert_eq!(&plan.data[16..16 + frame_len - 1], b"panda_link0");
    // A later plain write_run replaces the whole set: the bag goes with it.
    hrc::write_run(&r, dir.path(), &opts).unwrap();
    assert!(!dir.path().join(hrc::MCAP_FILE).exists());
}

#[test]
fn a_streamed_report_has_no_bag() {
    let sc = panda();
    let dir = tempfile::tempdir().unwrap();
    let r = hrc::run_streamed(
        &hrc::resolve(&sc).unwrap(),
        &hrc::RunOptions::default(),
        dir.path(),
    )
    .unwrap();
    let e = hrc::run_bag(&sc, &r).unwrap_err();
    assert!(e.is_input(), "{e}");
    assert!(e.to_string().contains("--mcap"), "{e}");
}

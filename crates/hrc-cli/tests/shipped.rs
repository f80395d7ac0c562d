//! Every shipped scenario passes `hrc check` and runs with `hrc run` (exit 0, status ok), and with
//! `hrc run --online` where it has an online section.

use std::path::Path;
use std::process::Command;

#[test]
fn every_shipped_scenario_checks_and_runs() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 4, "{files:?}");
    let out = tempfile::tempdir().unwrap();
    let mut online_runs = 0;
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let stem = f.file_stem().unwrap().to_str().unwrap();
        let mut modes = vec![vec![]];
        if text.lines().any(|l| l.trim() == "[online]") {
            modes.push(vec!["--online"]);
            online_runs += 1;
        }
        let check = Command::new(env!("CARGO_BIN_EXE_hrc"))
            .arg("check")
            .arg(f)
            .output()
            .unwrap();
        assert!(
            check.status.success(),
            "check {stem}: {}",
            String::from_utf8_lossy(&check.stderr)
        );
        for extra in modes {
            let o = out.path().join(format!("{stem}{}", extra.join("")));
            let r = Command::new(env!("CARGO_BIN_EXE_hrc"))
                .arg("run")
                .arg(f)
                .args(&extra)
                .args(["--no-report", "-q", "--out"])
                .arg(&o)
                .output()
                .unwrap();
            let err = String::from_utf8_lossy(&r.stderr);
            assert_eq!(r.status.code(), Some(0), "run {stem} {extra:?}: {err}");
            let summary = std::fs::read_to_string(o.join("summary.json")).unwrap();
            let v: serde_json::Value = serde_json::from_str(&summary).unwrap();
            assert_eq!(v["status"], "ok", "run {stem} {extra:?}: {summary}");
        }
    }
    assert!(online_runs >= 1);
}

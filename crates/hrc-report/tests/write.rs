//! The atomic writer.

use hrc_report::*;

fn tmpdir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("hrc-report-test-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn writes_all_files_and_leaves_no_temporaries() {
    let d = tmpdir("ok");
    let files = vec![
        ("a.txt".to_string(), b"alpha".to_vec()),
        ("b.bin".to_string(), vec![0u8; 1000]),
    ];
    write_report_files(&d.join("sub"), &files).unwrap();
    assert_eq!(std::fs::read(d.join("sub/a.txt")).unwrap(), b"alpha");
    assert_eq!(std::fs::read(d.join("sub/b.bin")).unwrap().len(), 1000);
    let names: Vec<String> = std::fs::read_dir(d.join("sub"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| !n.starts_with('.'))
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
    // Overwrite in place.
    write_report_files(&d.join("sub"), &[("a.txt".to_string(), b"beta".to_vec())]).unwrap();
    assert_eq!(std::fs::read(d.join("sub/a.txt")).unwrap(), b"beta");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn bad_names_are_rejected_before_writing() {
    let d = tmpdir("bad");
    for bad in ["", ".", "..", "../x", "a/b", ".hidden"] {
        let r = write_report_files(&d, &[("ok.txt".into(), vec![1]), (bad.into(), vec![2])]);
        assert!(
            matches!(r, Err(ReportError::InvalidFileName { .. })),
            "{bad:?}"
        );
    }
    let dup = write_report_files(&d, &[("x".into(), vec![1]), ("x".into(), vec![2])]);
    assert!(matches!(dup, Err(ReportError::InvalidFileName { .. })));
    assert!(!d.join("ok.txt").exists(), "nothing written");
}

#[test]
fn a_failure_leaves_no_half_written_file() {
    let d = tmpdir("fail");
    std::fs::create_dir_all(d.join("report.html")).unwrap(); // a directory blocks the rename
    let r = write_report_files(
        &d,
        &[
            ("fig.png".into(), vec![1, 2, 3]),
            ("report.html".into(), b"<html>".to_vec()),
        ],
    );
    assert!(matches!(r, Err(ReportError::Io { .. })));
    let leftovers: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.ends_with(".hrc-tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    std::fs::remove_dir_all(&d).unwrap();
}

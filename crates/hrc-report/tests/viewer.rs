//! The 3-D viewer is inlined in report.html (three.js bundle, viewer script, arm data) and the
//! page still references no URL.

mod common;
use hrc_report::*;
use hrc_report::{THREE_JS, VIEWER_JS};

/// A planar arm trace from the common test arm: joints lifted to z = 0, identity orientation.
fn trace(n: usize) -> ArmTrace {
    let (p, _, a) = common::big_inputs(n);
    let frames =
        a.t.iter()
            .zip(&a.joints)
            .zip(&a.tip_force)
            .map(|((&t, ch), f)| ArmFrame {
                t,
                joints: ch.iter().map(|p| [p.x, p.y, 0.0]).collect(),
                ee_rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
                force: [f.x, f.y, 0.0],
            })
            .collect();
    ArmTrace {
        frames,
        path: a.desired_path.iter().map(|p| [p.x, p.y, 0.0]).collect(),
        goal: [p.goal[0], p.goal[1], 0.0],
        planar: true,
    }
}

fn page(tr: Option<ArmTrace>) -> String {
    report_html(&ReportInput {
        arm_trace: tr,
        ..common::meta()
    })
    .unwrap()
}

/// The JSON block the viewer reads.
fn data_block(html: &str) -> serde_json::Value {
    let open = "<script type=\"application/json\" id=\"hrc-arm-data\">";
    let i = html.find(open).expect("data block") + open.len();
    let j = i + html[i..].find("</script>").expect("end of data block");
    serde_json::from_str(&html[i..j]).expect("data block is JSON")
}

#[test]
fn viewer_is_inlined_and_the_page_references_no_url() {
    let html = page(Some(trace(2001)));
    assert!(html.contains("<canvas id=\"hrc-viewer-canvas\""));
    assert!(html.contains("id=\"hrc-viewer-play\"") && html.contains("id=\"hrc-viewer-time\""));
    assert!(html.contains(&format!("<script>{THREE_JS}</script>")));
    assert!(html.contains(&format!("<script>{VIEWER_JS}</script>")));
    assert!(THREE_JS.contains("Copyright 2010-2026 Three.js Authors"));
    assert!(THREE_JS.contains("HRC_THREE") && THREE_JS.contains("OrbitControls"));
    assert_eq!(
        html.matches("<script").count(),
        3,
        "data block, three.js, viewer"
    );
    let lower = html.to_ascii_lowercase();
    for bad in [
        "http://",
        "https://",
        "//cdn",
        "<link",
        "@import",
        "importscripts(",
    ] {
        assert!(!lower.contains(bad), "found {bad:?} in report.html");
    }
    // No call of the fetch API (GLSL's texelFetch is fine).
    for call in ["fetch(", "XMLHttpRequest", "WebSocket(", "sendBeacon("] {
        for (i, _) in html.match_indices(call) {
            let before = html[..i].chars().next_back().unwrap_or(' ');
            assert!(
                before.is_alphanumeric() || before == '_',
                "found a call of {call:?} in report.html"
            );
        }
    }
    common::assert_local_attributes(&lower, &[" src=\"", " href=\"", " src='", " href='"]);
    assert!(html.contains("<a href=\"#viewer\">3-D viewer</a>"));
    assert!(html.contains("shown in the arm's plane (x–y)"));
    assert!(html.contains("1 m = "), "the force arrow's scale is stated");
}

#[test]
fn viewer_data_is_decimated_and_complete() {
    let tr = trace(2001);
    let html = page(Some(tr.clone()));
    let d = data_block(&html);
    let t = d["t"].as_array().unwrap();
    assert_eq!(t.len(), MAX_VIEWER_FRAMES);
    assert_eq!(t[0].as_f64(), Some(tr.frames[0].t));
    assert_eq!(
        t.last().and_then(|v| v.as_f64()),
        tr.frames.last().map(|f| f.t)
    );
    let nj = d["n_joints"].as_u64().unwrap() as usize;
    assert_eq!(nj, tr.frames[0].joints.len());
    assert_eq!(d["joints"].as_array().unwrap().len(), 3 * nj * t.len());
    assert_eq!(d["rot"].as_array().unwrap().len(), 9 * t.len());
    assert_eq!(d["force"].as_array().unwrap().len(), 3 * t.len());
    assert_eq!(d["planar"], serde_json::Value::Bool(true));
    assert!(d["force_n_per_m"].as_f64().unwrap() > 0.0);
    // The last frame's tip, rounded to 0.01 mm.
    let last = tr.frames.last().unwrap().joints[nj - 1];
    let j = d["joints"].as_array().unwrap();
    for k in 0..3 {
        let v = j[3 * nj * (t.len() - 1) + 3 * (nj - 1) + k]
            .as_f64()
            .unwrap();
        assert!((v - last[k]).abs() <= 5e-6, "{v} vs {}", last[k]);
    }
}

#[test]
fn no_trace_no_viewer_and_bad_trace_is_an_error() {
    let html = page(None);
    assert!(!html.contains("<script") && !html.contains("hrc-viewer"));
    let mut bad = trace(50);
    bad.frames[7].joints[1][0] = f64::NAN;
    let e = report_html(&ReportInput {
        arm_trace: Some(bad),
        ..common::meta()
    })
    .unwrap_err()
    .to_string();
    assert!(e.contains("frames[7].joints"), "{e}");
}

/// The size the viewer adds to report.html (README of hrc-report): the three.js bundle (about
/// 571 kB), the viewer script and, for 500 frames of a 2-link arm, the arm data.
#[test]
fn viewer_size_increase() {
    let without = page(None).len();
    let with = page(Some(trace(2001))).len();
    let added = with - without;
    let data = added - THREE_JS.len() - VIEWER_JS.len();
    eprintln!(
        "viewer adds {added} bytes: three.js {} + viewer {} + data and markup {data}",
        THREE_JS.len(),
        VIEWER_JS.len()
    );
    assert!(
        (560_000..585_000).contains(&THREE_JS.len()),
        "{}",
        THREE_JS.len()
    );
    assert!(VIEWER_JS.len() < 20_000);
    assert!(data < 120_000, "{data}");
}

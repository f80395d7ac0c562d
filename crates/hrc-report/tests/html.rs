//! report.html is self-contained and shows every figure, the metrics, status and warnings.

mod common;
use hrc_report::*;

fn assert_no_external(html: &str) {
    let lower = html.to_ascii_lowercase();
    for bad in [
        "http:", "https:", "ftp:", "file:", "//", "<script", "<link", "@import", "url(",
    ] {
        // "//" may appear inside base64 data; check it outside data URIs only.
        let stripped: String = strip_data_uris(&lower);
        assert!(!stripped.contains(bad), "found {bad:?} in report.html");
    }
    common::assert_local_attributes(&lower, &["src=\"", "href=\"", "xlink:href=\""]);
}

fn strip_data_uris(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut rest = s;
    while let Some(i) = rest.find("\"data:") {
        out.push_str(&rest[..i]);
        let after = &rest[i + 1..];
        let end = after.find('"').unwrap_or(after.len());
        rest = &after[end..];
    }
    out.push_str(rest);
    out
}

#[test]
fn report_contains_everything_and_loads_nothing_external() {
    let (p, tr, a) = common::big_inputs(2001);
    let compare = vec![
        NamedTracking::new("neuro-PID", tr.clone()),
        NamedTracking::new("PD", common::scaled(&tr, 2.0)),
    ];
    let files = common::full_report(&p, &tr, &compare, &a);
    let names: Vec<&str> = files.iter().map(|f| f.name.as_str()).collect();
    for stem in [
        "fig1_xy",
        "fig2_positions",
        "fig3_force",
        "fig4_joint1",
        "fig5_joint2",
        "fig6_ec",
        "compare_tracking",
    ] {
        assert!(
            names.contains(&format!("{stem}.png").as_str()),
            "{stem}.png"
        );
        assert!(
            names.contains(&format!("{stem}.svg").as_str()),
            "{stem}.svg"
        );
    }
    assert!(names.contains(&"arm.gif"));
    assert_eq!(names.last(), Some(&"report.html"));
    let html = String::from_utf8(files.last().unwrap().bytes.clone()).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    // Every figure inline, by id and by its title text.
    for t in [
        "Planned task-space path",
        "Planned positions",
        "Human force",
        "Joint 1: desired and actual angle",
        "Joint 2: desired and actual angle",
        "Commutative error",
        "Controller comparison",
    ] {
        assert!(html.contains(t), "figure {t:?} missing");
    }
    assert_eq!(html.matches("<svg").count(), 7);
    assert!(
        html.contains("src=\"data:image/gif;base64,R0lGOD"),
        "animation inline"
    );
    // Metrics, status, warnings and the scenario text, escaped.
    assert!(html.contains("<td>cost E</td><td class=\"v\">12.5</td>"));
    assert!(html.contains("rms_e_joint1 [rad]"));
    assert!(html.contains("converged"));
    assert!(html.contains("torque saturated &lt;5 ms"));
    assert!(html.contains("paper &lt;planar2&gt; &amp; co"));
    assert!(html.contains("goal = [0.8, 0.6]"));
    assert_no_external(&html);
    if let Ok(dir) = std::env::var("HRC_REPORT_DUMP") {
        std::fs::create_dir_all(&dir).unwrap();
        for f in &files {
            std::fs::write(std::path::Path::new(&dir).join(&f.name), &f.bytes).unwrap();
        }
    }
}

#[test]
fn metrics_from_json_flattens() {
    let v = serde_json::json!({
        "cost": 7.707806225660287, "status": "ok", "rms": {"e": [0.1, 0.2]}, "n": null,
        "final_ee_error_m": 0.11749, "tracking": {"peak_torque": [85.918, 27.95]}, "steps": 10001,
        "tiny": 1.23456e-7, "runs": [{"a": "x"}]
    });
    let m = metrics_from_json(&v);
    assert!(m.contains(&MetricRow::new("cost", "7.708")), "{m:?}");
    assert!(m.contains(&MetricRow::new("status", "ok")));
    assert!(m.contains(&MetricRow::new("rms.e", "0.1, 0.2")), "{m:?}");
    assert!(m.contains(&MetricRow::new("n", "none")));
    assert!(
        m.contains(&MetricRow::new("final_ee_error_m", "0.1175 m")),
        "{m:?}"
    );
    assert!(
        m.contains(&MetricRow::new("tracking.peak_torque", "85.92, 27.95 N·m")),
        "{m:?}"
    );
    assert!(m.contains(&MetricRow::new("steps", "10001")));
    assert!(m.contains(&MetricRow::new("tiny", "1.235e-7")), "{m:?}");
    assert!(m.contains(&MetricRow::new("runs[0].a", "x")));
    assert!(m
        .iter()
        .all(|r| !r.value.contains("null") && !r.value.contains("NaN")));
}

#[test]
fn empty_report_is_still_a_page() {
    let html = report_html(&ReportInput::default()).unwrap();
    assert!(html.contains("No figures.") && html.contains("No metrics."));
    assert_no_external(&html);
}

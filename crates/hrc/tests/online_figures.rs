//! The report of a 3-D online run (`hrc run --online scenarios/panda_handover_change.toml`): the
//! path projections onto x–y, x–z and y–z with axes labelled by the plane shown, the interaction
//! force, the joint tracking of all 7 joints, the arm animation and the 3-D viewer of the online run.

use std::path::Path;

/// The texts of an SVG's `<text>` elements, trimmed, with the XML entities plotters writes decoded.
fn svg_texts(svg: &str) -> Vec<String> {
    let decode = |t: &str| {
        t.replace("&apos;", "'")
            .replace("&quot;", "\"")
            .replace("&lt;", "<")
            .replace("&gt;", ">")
            .replace("&amp;", "&")
    };
    svg.split("</text>")
        .filter_map(|piece| piece.rfind('>').map(|i| decode(piece[i + 1..].trim())))
        .filter(|t| !t.is_empty())
        .collect()
}

fn read(dir: &Path, name: &str) -> Vec<u8> {
    std::fs::read(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The SVG `name` and its PNG exist and are non-trivial; returns the SVG's texts.
fn figure(dir: &Path, name: &str) -> Vec<String> {
    let png = read(dir, &format!("{name}.png"));
    assert!(
        png.starts_with(b"\x89PNG") && png.len() > 20_000,
        "{name}.png: {} B",
        png.len()
    );
    let svg = String::from_utf8(read(dir, &format!("{name}.svg"))).unwrap();
    let lines = svg.matches("<polyline").count() + svg.matches("<path").count();
    assert!(
        lines > 5 && svg.len() > 20_000,
        "{name}.svg: {lines} lines, {} B",
        svg.len()
    );
    svg_texts(&svg)
}

#[test]
fn spatial_online_report_has_projections_force_joints_and_arm() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let sc = hrc::load(Some(&root.join("scenarios/panda_handover_change.toml"))).unwrap();
    let opts = hrc::RunOptions {
        online: true,
        ..Default::default()
    };
    let report = hrc::run(&sc, &opts).unwrap();
    let dir = tempfile::tempdir().unwrap();
    hrc::write_run(&report, dir.path(), &hrc::WriteOptions::default()).unwrap();
    let d = dir.path();
    // One figure per coordinate plane, its axes named by the plane, the third axis absent.
    for (a, b, other) in [("x", "y", "z"), ("x", "z", "y"), ("y", "z", "x")] {
        let texts = figure(d, &format!("online_vs_offline_{a}{b}"));
        let has = |s: &str| texts.iter().any(|t| t == s);
        assert!(
            has(&format!("{a} [m]")) && has(&format!("{b} [m]")),
            "{a}{b}: {texts:?}"
        );
        assert!(
            !has(&format!("{other} [m]")),
            "{a}{b} labels {other}: {texts:?}"
        );
        assert!(
            has(&format!("End-effector paths, {a}–{b} projection")),
            "{texts:?}"
        );
        for label in ["human's initial target", "human's new target"] {
            assert!(has(label), "{a}{b}: no {label}");
        }
    }
    let force = figure(d, "online_force");
    for s in [
        "f_x [N]",
        "f_y [N]",
        "f_z [N]",
        "measured, online",
        "human force, offline",
    ] {
        assert!(
            force.iter().any(|t| t == s),
            "online_force: no {s:?} in {force:?}"
        );
    }
    let joints = figure(d, "online_joints");
    for j in 1..=7 {
        assert!(
            joints.iter().any(|t| *t == format!("q{j} [rad]")),
            "online_joints: q{j}"
        );
    }
    assert!(!joints.iter().any(|t| t == "q8 [rad]"));
    let intent = figure(d, "online_intent");
    assert!(intent.iter().any(|t| t == "z [m]"));
    // The animation and the 3-D viewer of the online run.
    let gif = read(d, "arm.gif");
    assert!(
        gif.starts_with(b"GIF89a") && gif.len() > 50_000,
        "arm.gif: {} B",
        gif.len()
    );
    let html = String::from_utf8(read(d, "report.html")).unwrap();
    assert!(html.contains("data:image/gif;base64,"));
    assert!(
        html.contains("(y–z plane)"),
        "the animation's title names its plane"
    );
    let open = "<script type=\"application/json\" id=\"hrc-arm-data\">";
    let i = html.find(open).expect("the report has the viewer") + open.len();
    let j = i + html[i..].find("</script>").unwrap();
    let v: serde_json::Value = serde_json::from_str(&html[i..j]).unwrap();
    assert_eq!(v["planar"].as_bool(), Some(false));
    // Base, 7 joint origins and the end-effector frame.
    assert_eq!(v["n_joints"].as_u64(), Some(9));
    let xyz: Vec<f64> = v["joints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(xyz.len(), 9 * 3 * hrc_report::MAX_VIEWER_FRAMES);
    // The last frame's end effector is the online run's last logged x (rounded to 0.01 mm).
    let online = &report.online.as_ref().unwrap().online;
    let x = online.series.last().unwrap().x;
    for k in 0..3 {
        let e = (xyz[xyz.len() - 3 + k] - x[k]).abs();
        assert!(e <= 5e-6, "axis {k}: {e}");
    }
}

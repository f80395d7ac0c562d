//! Every figure is a valid PNG and SVG of the expected size with real content.
//! Set `HRC_REPORT_DUMP=/some/dir` to also write the files for a look.

mod common;
use hrc_report::*;
use std::collections::HashSet;

struct Decoded {
    w: u32,
    h: u32,
    rgb: Vec<u8>,
}

fn decode_png(bytes: &[u8]) -> Decoded {
    assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"), "PNG signature");
    let dec = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut r = dec.read_info().expect("PNG header");
    let mut buf = vec![0; r.output_buffer_size().expect("size")];
    let info = r.next_frame(&mut buf).expect("PNG data");
    assert_eq!(info.color_type, png::ColorType::Rgb);
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    buf.truncate(info.buffer_size());
    Decoded {
        w: info.width,
        h: info.height,
        rgb: buf,
    }
}

/// Checks the PNG: size, ≥ 3 distinct colours overall, and a decent share of non-white pixels
/// inside the central region (where the plotting area is).
fn check_png(f: &Figure) {
    let d = decode_png(&f.png);
    assert_eq!((d.w, d.h), (f.width, f.height), "{}", f.name);
    let colours: HashSet<[u8; 3]> = d.rgb.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    assert!(
        colours.len() >= 3,
        "{}: only {} colours",
        f.name,
        colours.len()
    );
    // Saturated (non-grey) colours come from the data lines and markers.
    let coloured = colours
        .iter()
        .filter(|c| {
            let (mx, mn) = (c.iter().max().unwrap(), c.iter().min().unwrap());
            mx - mn > 60
        })
        .count();
    assert!(coloured >= 2, "{}: {} saturated colours", f.name, coloured);
    let (w, h) = (d.w as usize, d.h as usize);
    let mut ink = 0usize;
    let mut data_ink = 0usize;
    for y in h / 8..h * 7 / 8 {
        for x in w / 8..w * 7 / 8 {
            let c = &d.rgb[(y * w + x) * 3..(y * w + x) * 3 + 3];
            if c != [255, 255, 255] {
                ink += 1;
            }
            let (mx, mn) = (*c.iter().max().unwrap(), *c.iter().min().unwrap());
            if mx - mn > 60 {
                data_ink += 1;
            }
        }
    }
    assert!(ink > 2000, "{}: only {ink} non-background pixels", f.name);
    assert!(
        data_ink > 300,
        "{}: only {data_ink} coloured data pixels",
        f.name
    );
}

/// Parses the SVG as XML and checks size attributes and that the texts are there.
fn check_svg(f: &Figure, texts: &[&str]) {
    let doc = roxmltree::Document::parse(&f.svg).unwrap_or_else(|e| panic!("{}: {e}", f.name));
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "svg");
    assert_eq!(root.attribute("width"), Some(f.width.to_string().as_str()));
    assert_eq!(
        root.attribute("height"),
        Some(f.height.to_string().as_str())
    );
    let all: String = doc
        .descendants()
        .filter(|n| n.is_text())
        .filter_map(|n| n.text())
        .collect::<Vec<_>>()
        .join("\n");
    assert!(
        all.contains(&f.title),
        "{}: title {:?} missing",
        f.name,
        f.title
    );
    for t in texts {
        assert!(all.contains(t), "{}: text {t:?} missing", f.name);
    }
    let drawn = doc
        .descendants()
        .filter(|n| {
            matches!(
                n.tag_name().name(),
                "polyline" | "path" | "circle" | "line" | "polygon"
            )
        })
        .count();
    assert!(drawn > 10, "{}: only {drawn} drawn elements", f.name);
}

fn dump_files(dir: &str, files: &[ReportFile]) {
    std::fs::create_dir_all(dir).unwrap();
    for f in files {
        std::fs::write(std::path::Path::new(dir).join(&f.name), &f.bytes).unwrap();
    }
}

fn dump(figs: &[Figure]) {
    if let Ok(dir) = std::env::var("HRC_REPORT_DUMP") {
        dump_files(&dir, &figure_files(figs));
    }
}

#[test]
fn the_six_paper_figures_are_valid_png_and_svg() {
    let p = common::plan(10_001);
    let tr = common::tracking(&p, 0.05);
    let specs = standard_figures(Some(&p), Some(&tr), &[], &FigureOptions::default()).unwrap();
    let names: Vec<&str> = specs.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "fig1_xy",
            "fig2_positions",
            "fig3_force",
            "fig4_joint1",
            "fig5_joint2",
            "fig6_ec"
        ]
    );
    let figs = render_all(&specs).unwrap();
    let texts: [&[&str]; 6] = [
        &["x [m]", "y [m]", "start", "goal", "planned path x_imp"],
        &["t [s]", "position x_imp [m]", "x_imp", "y_imp", "x goal"],
        &["t [s]", "human force f_h [N]", "f_h,x", "f_h,y"],
        &[
            "t [s]",
            "joint angle q_1 [rad]",
            "desired q_d,1",
            "actual q_1",
        ],
        &[
            "t [s]",
            "joint angle q_2 [rad]",
            "desired q_d,2",
            "actual q_2",
        ],
        &["t [s]", "commutative error e_c [rad/s]", "e_c,1", "e_c,2"],
    ];
    for (f, t) in figs.iter().zip(texts) {
        assert_eq!((f.width, f.height), (800, 500));
        check_png(f);
        check_svg(f, t);
    }
    dump(&figs);
}

#[test]
fn three_d_plan_and_three_joints_and_comparison() {
    let p = common::plan3(2001);
    let mut tr = common::tracking(&p, 0.05);
    for c in [&mut tr.q, &mut tr.q_d, &mut tr.e, &mut tr.e_c, &mut tr.tau] {
        let extra: Vec<f64> = c[0].iter().map(|v| 0.5 * v).collect();
        c.push(extra);
    }
    let compare = vec![
        NamedTracking::new("neuro-PID", tr.clone()),
        NamedTracking::new("PID", common::scaled(&tr, 2.0)),
        NamedTracking::new("PD", common::scaled(&tr, 3.0)),
    ];
    let o = FigureOptions {
        width: 900,
        height: 450,
        ..FigureOptions::default()
    };
    let specs = standard_figures(Some(&p), Some(&tr), &compare, &o).unwrap();
    let names: Vec<&str> = specs.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "fig1_xy",
            "fig2_positions",
            "fig3_force",
            "fig4_joint1",
            "fig5_joint2",
            "fig_joint3",
            "fig6_ec",
            "compare_tracking"
        ]
    );
    assert_eq!(specs[0].panels.len(), 2, "x–y and x–z panels");
    let figs = render_all(&specs).unwrap();
    for f in &figs {
        assert_eq!((f.width, f.height), (900, 450));
        check_png(f);
    }
    check_svg(&figs[0], &["x–y plane", "x–z plane", "z [m]"]);
    check_svg(&figs[2], &["f_h,z"]);
    check_svg(&figs[6], &["e_c,3"]);
    check_svg(
        &figs[7],
        &["‖e‖ [rad]", "‖τ‖ [N·m]", "neuro-PID", "PID", "PD"],
    );
    dump(&figs);
}

#[test]
fn one_d_plan_draws_against_time() {
    let mut p = common::plan(300);
    p.n_e = 1;
    p.x.truncate(1);
    p.v.truncate(1);
    p.u.truncate(1);
    p.f.truncate(1);
    p.start.truncate(1);
    p.goal.truncate(1);
    let f = render(&fig1_xy(&p, &FigureOptions::default()).unwrap()).unwrap();
    check_png(&f);
    check_svg(&f, &["t [s]", "x [m]"]);
}

#[test]
fn decimation_keeps_extremes() {
    let pts: Vec<Point> = (0..10_001)
        .map(|i| {
            Point::new(
                i as f64,
                if i == 4321 {
                    9.0
                } else if i == 777 {
                    -9.0
                } else {
                    (i as f64 * 0.01).sin()
                },
            )
        })
        .collect();
    let d = decimate_min_max(&pts, 2000);
    assert!(d.len() <= 2000);
    assert_eq!(d.first(), pts.first());
    assert_eq!(d.last(), pts.last());
    assert!(d.contains(&Point::new(4321.0, 9.0)) && d.contains(&Point::new(777.0, -9.0)));
    assert!(d.windows(2).all(|w| w[0].x < w[1].x), "time order kept");
}

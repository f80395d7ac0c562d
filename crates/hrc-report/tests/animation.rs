//! The arm animation decodes as a looping GIF with many frames of the expected size.

mod common;
use hrc_report::*;

/// Decodes all frames and composites them onto a canvas; returns (width, height, frame count,
/// RGB canvas after the frame with index `snap`).
fn decode(bytes: &[u8], snap: usize) -> (u16, u16, usize, Vec<u8>) {
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::Indexed);
    let mut d = opts
        .read_info(std::io::Cursor::new(bytes))
        .expect("GIF header");
    let (w, h) = (d.width(), d.height());
    let pal = d.global_palette().expect("global palette").to_vec();
    let mut canvas = vec![255u8; w as usize * h as usize * 3];
    let mut snapshot = Vec::new();
    let mut n = 0;
    while let Some(f) = d.read_next_frame().expect("frame") {
        for y in 0..f.height as usize {
            for x in 0..f.width as usize {
                let i = f.buffer[y * f.width as usize + x] as usize;
                let (cx, cy) = (f.left as usize + x, f.top as usize + y);
                let o = (cy * w as usize + cx) * 3;
                canvas[o..o + 3].copy_from_slice(&pal[i * 3..i * 3 + 3]);
            }
        }
        if n == snap {
            snapshot = canvas.clone();
        }
        n += 1;
    }
    (w, h, n, snapshot)
}

#[test]
fn gif_decodes_with_100_frames_and_is_small() {
    let (p, tr, a) = common::big_inputs(10_001);
    let _ = (p, tr);
    let gif = arm_gif(&a, &AnimationOptions::default()).unwrap();
    assert!(gif.starts_with(b"GIF89a"));
    assert!(gif.len() < 2 * 1024 * 1024, "{} bytes", gif.len());
    let (w, h, n, snap) = decode(&gif, 60);
    assert_eq!((w, h), (480, 480));
    assert_eq!(n, 100);
    // The snapshot shows the link colour, the force arrow red and the path grey.
    let has = |c: [u8; 3]| snap.chunks_exact(3).filter(|p| *p == c).count();
    assert!(has([0, 51, 153]) > 200, "links drawn");
    assert!(has([204, 0, 0]) > 50, "force arrow drawn");
    assert!(has([153, 153, 153]) > 100, "desired path drawn");
    if let Ok(dir) = std::env::var("HRC_REPORT_DUMP") {
        let mut png = Vec::new();
        {
            let mut e = png::Encoder::new(&mut png, w as u32, h as u32);
            e.set_color(png::ColorType::Rgb);
            e.write_header().unwrap().write_image_data(&snap).unwrap();
        }
        std::fs::create_dir_all(&dir).unwrap();
        let dir = std::path::Path::new(&dir);
        std::fs::write(dir.join("arm.gif"), gif).unwrap();
        std::fs::write(dir.join("arm_frame60.png"), png).unwrap();
    }
}

#[test]
fn few_samples_give_one_frame_each_and_custom_size() {
    let p = common::plan(7);
    let tr = common::tracking(&p, 0.1);
    let a = common::arm(&p, &tr);
    let o = AnimationOptions {
        width: 320,
        height: 240,
        force_scale: Some(0.01),
        ..AnimationOptions::default()
    };
    let (w, h, n, _) = decode(&arm_gif(&a, &o).unwrap(), 0);
    assert_eq!((w, h, n), (320, 240, 7));
}

#[test]
fn three_link_arm_and_projection() {
    let t: Vec<f64> = (0..50).map(|i| i as f64 * 0.1).collect();
    let joints: Vec<Vec<Point>> = t
        .iter()
        .map(|&t| {
            let c = [
                [0.0, 0.0, 0.0],
                [0.3, 0.0, 0.3],
                [0.5 + 0.05 * t, 0.1, 0.5],
                [0.7, 0.2, 0.4 - 0.02 * t],
            ];
            project(&c, Plane::XZ)
        })
        .collect();
    let a = ArmFrames {
        t,
        joints,
        desired_path: vec![],
        tip_force: vec![],
        plane: Plane::XZ,
    };
    let (_, _, n, _) = decode(&arm_gif(&a, &AnimationOptions::default()).unwrap(), 0);
    assert_eq!(n, 50);
}

#[test]
fn planar_chain_is_forward_kinematics() {
    let p = planar_chain(
        Point::new(0.0, 0.0),
        &[1.0, 0.5],
        &[std::f64::consts::FRAC_PI_2, -std::f64::consts::FRAC_PI_2],
    )
    .unwrap();
    assert!((p[1].x).abs() < 1e-12 && (p[1].y - 1.0).abs() < 1e-12);
    assert!((p[2].x - 0.5).abs() < 1e-12 && (p[2].y - 1.0).abs() < 1e-12);
    assert!(matches!(
        planar_chain(Point::new(0.0, 0.0), &[1.0], &[0.0, 1.0]),
        Err(ReportError::DimensionMismatch {
            expected: 1,
            found: 2,
            ..
        })
    ));
}

#[test]
fn bad_animation_inputs_are_errors() {
    let p = common::plan(20);
    let tr = common::tracking(&p, 0.1);
    let mut a = common::arm(&p, &tr);
    assert!(matches!(
        arm_gif(
            &a,
            &AnimationOptions {
                max_frames: 1,
                ..AnimationOptions::default()
            }
        ),
        Err(ReportError::InvalidSetting {
            field: "AnimationOptions::max_frames",
            ..
        })
    ));
    a.joints[5][1].x = f64::NAN;
    assert!(matches!(
        arm_gif(&a, &AnimationOptions::default()),
        Err(ReportError::NonFinite { index: 1, .. })
    ));
    let skip = AnimationOptions {
        non_finite: NonFinitePolicy::Skip,
        ..AnimationOptions::default()
    };
    let (_, _, n, _) = decode(&arm_gif(&a, &skip).unwrap(), 0);
    assert_eq!(n, 19, "the non-finite frame is dropped");
    a.tip_force.pop();
    assert!(matches!(
        arm_gif(&a, &AnimationOptions::default()),
        Err(ReportError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        arm_gif(&ArmFrames::default(), &AnimationOptions::default()),
        Err(ReportError::Empty { .. })
    ));
}

//! Bad input is an error, never a panic.

mod common;
use hrc_report::*;
use proptest::prelude::*;

#[test]
fn empty_series_are_errors() {
    let o = FigureOptions::default();
    let empty = PlanSeries::default();
    assert!(matches!(
        fig1_xy(&empty, &o),
        Err(ReportError::Empty { .. })
    ));
    assert!(matches!(
        fig2_positions(&empty, &o),
        Err(ReportError::Empty { .. })
    ));
    assert!(matches!(
        fig3_force(&empty, &o),
        Err(ReportError::Empty { .. })
    ));
    let tr = TrackingSeries::default();
    assert!(matches!(
        fig_joint(&tr, 1, &o),
        Err(ReportError::Empty { .. })
    ));
    assert!(matches!(fig6_ec(&tr, &o), Err(ReportError::Empty { .. })));
    assert!(matches!(
        compare_tracking(&[], &o),
        Err(ReportError::Empty { .. })
    ));
    let spec = FigureSpec {
        name: "x".into(),
        title: "x".into(),
        caption: String::new(),
        width: 800,
        height: 500,
        layout: PanelLayout::Columns,
        panels: vec![],
        non_finite: NonFinitePolicy::Error,
        max_points: 0,
    };
    assert!(matches!(render(&spec), Err(ReportError::Empty { .. })));
    let mut with_empty_series = spec.clone();
    with_empty_series.panels.push(Panel {
        series: vec![Series {
            label: "s".into(),
            points: vec![],
            color: palette(0),
            style: LineStyle::Solid,
        }],
        ..Panel::default()
    });
    assert!(matches!(
        render(&with_empty_series),
        Err(ReportError::Empty { .. })
    ));
}

#[test]
fn nan_is_an_error_by_default_and_skipped_on_request() {
    let mut p = common::plan(200);
    p.x[1][17] = f64::NAN;
    let o = FigureOptions::default();
    match fig1_xy(&p, &o) {
        Err(ReportError::NonFinite { what, index, value }) => {
            assert_eq!(what, "plan.x[1]");
            assert_eq!(index, 17);
            assert!(value.is_nan());
        }
        other => panic!("{other:?}"),
    }
    let skip = FigureOptions {
        non_finite: NonFinitePolicy::Skip,
        ..o
    };
    let f = render(&fig2_positions(&p, &skip).unwrap()).unwrap();
    assert!(f.png.starts_with(b"\x89PNG"));
    // All samples non-finite: nothing to draw.
    let mut tr = common::tracking(&common::plan(50), 0.1);
    tr.e_c.iter_mut().flatten().for_each(|v| *v = f64::INFINITY);
    assert!(matches!(
        render(&fig6_ec(&tr, &skip).unwrap()),
        Err(ReportError::NoFiniteData { .. })
    ));
    assert!(matches!(
        fig6_ec(&tr, &o),
        Err(ReportError::NonFinite { .. })
    ));
}

#[test]
fn wrong_sizes_are_dimension_errors() {
    let o = FigureOptions::default();
    let p = common::plan(100);
    let mut a = p.clone();
    a.x[0].pop();
    assert!(matches!(
        fig1_xy(&a, &o),
        Err(ReportError::DimensionMismatch {
            expected: 100,
            found: 99,
            ..
        })
    ));
    let mut b = p.clone();
    b.f.pop();
    assert!(matches!(
        fig3_force(&b, &o),
        Err(ReportError::DimensionMismatch {
            expected: 2,
            found: 1,
            ..
        })
    ));
    let mut c = p.clone();
    c.goal.push(1.0);
    assert!(matches!(
        fig1_xy(&c, &o),
        Err(ReportError::DimensionMismatch { .. })
    ));
    let mut d = p.clone();
    d.n_e = 4;
    assert!(matches!(
        fig1_xy(&d, &o),
        Err(ReportError::InvalidSetting {
            field: "PlanSeries::n_e",
            ..
        })
    ));
    let tr = common::tracking(&p, 0.1);
    let mut e = tr.clone();
    e.tau[1].push(0.0);
    assert!(matches!(
        fig6_ec(&e, &o),
        Err(ReportError::DimensionMismatch { .. })
    ));
    let mut k = tr.clone();
    k.k_r.pop();
    assert!(matches!(
        fig_joint(&k, 1, &o),
        Err(ReportError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        fig_joint(&tr, 3, &o),
        Err(ReportError::InvalidSetting { .. })
    ));
    assert!(matches!(
        fig_joint(&tr, 0, &o),
        Err(ReportError::InvalidSetting { .. })
    ));
    let small = FigureOptions { width: 10, ..o };
    assert!(matches!(
        fig1_xy(&p, &small),
        Err(ReportError::InvalidSetting {
            field: "FigureOptions::width",
            ..
        })
    ));
    let dec = FigureOptions { max_points: 2, ..o };
    assert!(matches!(
        fig6_ec(&tr, &dec),
        Err(ReportError::InvalidSetting {
            field: "FigureOptions::max_points",
            ..
        })
    ));
    let mut spec = fig1_xy(&p, &o).unwrap();
    spec.height = 9000;
    assert!(matches!(
        render(&spec),
        Err(ReportError::InvalidSetting {
            field: "FigureSpec::height",
            ..
        })
    ));
}

#[test]
fn constant_and_tiny_data_still_render() {
    let mut p = common::plan(10);
    for c in p.x.iter_mut().chain(p.f.iter_mut()) {
        c.iter_mut().for_each(|v| *v = 0.0);
    }
    p.start = vec![0.0, 0.0];
    p.goal = vec![0.0, 0.0];
    for f in [
        fig1_xy(&p, &FigureOptions::default()),
        fig3_force(&p, &FigureOptions::default()),
    ] {
        assert!(render(&f.unwrap()).is_ok());
    }
    let one = PlanSeries {
        t: vec![0.0],
        n_e: 2,
        x: vec![vec![1e-9], vec![1e12]],
        v: vec![],
        f: vec![vec![f64::MIN_POSITIVE], vec![-1e300]],
        u: vec![],
        start: vec![0.0, 0.0],
        goal: vec![1.0, 1.0],
    };
    for f in [
        fig1_xy(&one, &FigureOptions::default()),
        fig2_positions(&one, &FigureOptions::default()),
        fig3_force(&one, &FigureOptions::default()),
    ] {
        let _ = render(&f.unwrap()); // must not panic; an error is acceptable
    }
}

#[test]
fn huge_finite_values_are_an_error_not_a_panic() {
    let mut p = common::plan(20);
    p.x[0][3] = f64::MAX;
    p.x[0][4] = -f64::MAX;
    p.f[1][5] = f64::MAX;
    for f in [
        fig1_xy(&p, &FigureOptions::default()),
        fig3_force(&p, &FigureOptions::default()),
    ] {
        assert!(matches!(
            render(&f.unwrap()),
            Err(ReportError::RangeOverflow { .. })
        ));
    }
    let tr = common::tracking(&common::plan(20), 0.1);
    let mut a = common::arm(&common::plan(20), &tr);
    a.joints[2][1] = Point::new(f64::MAX, -f64::MAX);
    assert!(matches!(
        arm_gif(&a, &AnimationOptions::default()),
        Err(ReportError::RangeOverflow { .. })
    ));
    a.joints[2][1] = Point::new(0.5, 0.5);
    a.tip_force[3] = Point::new(f64::MAX, 0.0);
    let _ = arm_gif(&a, &AnimationOptions::default()); // must not panic
}

fn value() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => -10.0f64..10.0,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
        1 => -1e300f64..1e300,
        1 => Just(f64::MAX),
        1 => Just(-f64::MAX),
        1 => Just(f64::MIN_POSITIVE),
    ]
}

/// Equal-length columns most of the time (so rendering is reached), sometimes ragged.
fn columns() -> impl Strategy<Value = (Vec<f64>, Vec<f64>, Vec<f64>)> {
    (0usize..40, any::<bool>()).prop_flat_map(|(n, ragged)| {
        let m = if ragged { 0..40 } else { n..n + 1 };
        (
            proptest::collection::vec(value(), n),
            proptest::collection::vec(value(), n),
            proptest::collection::vec(value(), m),
        )
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]

    #[test]
    fn random_series_never_panic(
        (t, a, b) in columns(),
        skip in any::<bool>(),
        n_e in 0usize..4,
    ) {
        let o = FigureOptions {
            width: 200,
            height: 150,
            non_finite: if skip { NonFinitePolicy::Skip } else { NonFinitePolicy::Error },
            ..FigureOptions::default()
        };
        let cols = |n: usize| -> Vec<Vec<f64>> {
            (0..n).map(|i| if i % 2 == 0 { a.clone() } else { b.clone() }).collect()
        };
        let plan = PlanSeries {
            t: t.clone(),
            n_e,
            x: cols(n_e),
            v: vec![],
            f: cols(n_e),
            u: vec![],
            start: a.iter().copied().chain([0.0; 3]).take(n_e).collect(),
            goal: b.iter().copied().chain([1.0; 3]).take(n_e).collect(),
        };
        for spec in [fig1_xy(&plan, &o), fig2_positions(&plan, &o), fig3_force(&plan, &o)].into_iter().flatten() {
            let _ = render(&spec);
        }
        let tr = TrackingSeries {
            t: t.clone(),
            q: cols(2),
            q_d: cols(2),
            e: cols(2),
            e_c: cols(2),
            tau: cols(2),
            k_r: vec![],
        };
        for spec in [fig_joint(&tr, 1, &o), fig6_ec(&tr, &o), compare_tracking(&[NamedTracking::new("c", tr.clone())], &o)]
            .into_iter()
            .flatten()
        {
            let _ = render(&spec);
        }
        let arm = ArmFrames {
            t: t.clone(),
            joints: (0..t.len())
                .map(|i| {
                    vec![
                        Point::new(0.0, 0.0),
                        Point::new(a[i], b.get(i).copied().unwrap_or(0.5)),
                    ]
                })
                .collect(),
            desired_path: a.iter().zip(&b).map(|(&x, &y)| Point::new(x, y)).collect(),
            tip_force: b.iter().map(|v| Point::new(*v, 1.0)).collect(),
            plane: Plane::XY,
        };
        let anim = AnimationOptions {
            width: 120,
            height: 100,
            max_frames: 5,
            non_finite: o.non_finite,
            ..AnimationOptions::default()
        };
        let _ = arm_gif(&arm, &anim);
    }
}

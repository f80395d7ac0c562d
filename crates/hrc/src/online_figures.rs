//! The figures of an online run: the online and offline paths, and the human's intent over time.

use hrc_online::{OnlineResult, OnlineSample};
use hrc_report::{FigureSpec, LineStyle, Marker, MarkerShape, Panel, PanelLayout, Series, PALETTE};

fn path(
    r: &OnlineResult,
    (a, b): (usize, usize),
    f: impl Fn(&OnlineSample) -> [f64; 3],
) -> Vec<(f64, f64)> {
    // Decimated to at most ~2000 points for drawing.
    let step = (r.series.len() / 2000).max(1);
    r.series
        .iter()
        .step_by(step)
        .map(|s| {
            let p = f(s);
            (p[a], p[b])
        })
        .collect()
}

fn series(label: &str, points: Vec<(f64, f64)>, color: usize, style: LineStyle) -> Series {
    Series {
        label: label.into(),
        points,
        color: PALETTE[color % PALETTE.len()],
        style,
    }
}

/// The overlay of the online and offline paths with the human's intended targets, and the human's
/// intent against the robot's motion over time.
pub fn overlay_figures(online: &OnlineResult, offline: &OnlineResult) -> Vec<FigureSpec> {
    let last = |r: &OnlineResult, f: fn(&OnlineSample) -> [f64; 3]| {
        r.series.last().map(f).unwrap_or([f64::NAN; 3])
    };
    let first_intent = online
        .series
        .first()
        .map(|s| s.intent)
        .unwrap_or([f64::NAN; 3]);
    let final_intent = last(online, |s| s.intent);
    let names = ["x", "y", "z"];
    // The projection on the plane of axes (a, b) (x–y for the planar arm; x–y and x–z in 3-D).
    let plane = |(a, b): (usize, usize)| Panel {
        title: if online.task_dim == 2 {
            "End-effector paths".into()
        } else {
            format!("End-effector paths, {}–{} projection", names[a], names[b])
        },
        x_label: format!("{} [m]", names[a]),
        y_label: format!("{} [m]", names[b]),
        series: vec![
            series(
                "online (replans from measured force)",
                path(online, (a, b), |s| s.x),
                0,
                LineStyle::Solid,
            ),
            series(
                "offline replay of the initial plan",
                path(offline, (a, b), |s| s.x),
                1,
                LineStyle::Dashed,
            ),
        ],
        markers: vec![
            Marker {
                label: "human's initial target".into(),
                at: (first_intent[a], first_intent[b]),
                color: PALETTE[2],
                shape: MarkerShape::Circle,
            },
            Marker {
                label: "human's new target".into(),
                at: (final_intent[a], final_intent[b]),
                color: PALETTE[3],
                shape: MarkerShape::Cross,
            },
        ],
        equal_aspect: true,
    };
    // Component `axis` of `f` over time, decimated to at most ~2000 points.
    let t = |r: &OnlineResult, axis: usize, f: fn(&OnlineSample) -> [f64; 3]| -> Vec<(f64, f64)> {
        let step = (r.series.len() / 2000).max(1);
        r.series
            .iter()
            .step_by(step)
            .map(|s| (s.t, f(s)[axis]))
            .collect()
    };
    let time = |axis: usize, name: &str| Panel {
        title: format!("{name} over time"),
        x_label: "t [s]".into(),
        y_label: format!("{name} [m]"),
        series: vec![
            series(
                &format!("human intent {name}"),
                t(online, axis, |s| s.intent),
                3,
                LineStyle::Dashed,
            ),
            series(
                &format!("robot {name}, online"),
                t(online, axis, |s| s.x),
                0,
                LineStyle::Solid,
            ),
            series(
                &format!("robot {name}, offline"),
                t(offline, axis, |s| s.x),
                1,
                LineStyle::Solid,
            ),
            series(
                &format!("planner goal {name}"),
                t(online, axis, |s| s.goal),
                4,
                LineStyle::Dashed,
            ),
        ],
        markers: vec![],
        equal_aspect: false,
    };
    vec![
        FigureSpec {
            name: "online_vs_offline_xy".into(),
            title: "Online adaptation against the offline plan".into(),
            caption: "The robot's end-effector path with online replanning from the measured human force, and the replay of the initial offline plan; the human changes intent mid-task.".into(),
            width: 800,
            height: 500,
            layout: PanelLayout::Columns,
            panels: if online.task_dim == 2 {
                vec![plane((0, 1))]
            } else {
                vec![plane((0, 1)), plane((0, 2))]
            },
            non_finite: hrc_report::NonFinitePolicy::Error,
            max_points: 2000,
        },
        FigureSpec {
            name: "online_intent".into(),
            title: "The human's intent against the robot's motion".into(),
            caption: "The human's intended target (unknown to the robot), the planner's goal after each re-sweep, and the robot's position, online and offline.".into(),
            width: 1000,
            height: 500,
            layout: PanelLayout::Columns,
            panels: (0..online.task_dim.min(3)).map(|i| time(i, names[i])).collect(),
            non_finite: hrc_report::NonFinitePolicy::Error,
            max_points: 2000,
        },
    ]
}

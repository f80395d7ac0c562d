//! The figures of an online run: the online and offline paths, and the human's intent over time.

use hrc_online::{OnlineResult, OnlineSample};
use hrc_report::{FigureSpec, LineStyle, Marker, MarkerShape, Panel, PanelLayout, Series, PALETTE};

fn path(r: &OnlineResult, f: impl Fn(&OnlineSample) -> [f64; 2]) -> Vec<(f64, f64)> {
    // Decimated to at most ~2000 points for drawing.
    let step = (r.series.len() / 2000).max(1);
    r.series
        .iter()
        .step_by(step)
        .map(|s| {
            let p = f(s);
            (p[0], p[1])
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
    let last = |r: &OnlineResult, f: fn(&OnlineSample) -> [f64; 2]| {
        r.series.last().map(f).unwrap_or([f64::NAN; 2])
    };
    let first_intent = online
        .series
        .first()
        .map(|s| s.intent)
        .unwrap_or([f64::NAN; 2]);
    let final_intent = last(online, |s| s.intent);
    let xy = Panel {
        title: "End-effector paths".into(),
        x_label: "x [m]".into(),
        y_label: "y [m]".into(),
        series: vec![
            series(
                "online (replans from measured force)",
                path(online, |s| s.x),
                0,
                LineStyle::Solid,
            ),
            series(
                "offline replay of the initial plan",
                path(offline, |s| s.x),
                1,
                LineStyle::Dashed,
            ),
        ],
        markers: vec![
            Marker {
                label: "human's initial target".into(),
                at: (first_intent[0], first_intent[1]),
                color: PALETTE[2],
                shape: MarkerShape::Circle,
            },
            Marker {
                label: "human's new target".into(),
                at: (final_intent[0], final_intent[1]),
                color: PALETTE[3],
                shape: MarkerShape::Cross,
            },
        ],
        equal_aspect: true,
    };
    // Component `axis` of `f` over time, decimated to at most ~2000 points.
    let t = |r: &OnlineResult, axis: usize, f: fn(&OnlineSample) -> [f64; 2]| -> Vec<(f64, f64)> {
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
            panels: vec![xy],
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
            panels: vec![time(0, "x"), time(1, "y")],
            non_finite: hrc_report::NonFinitePolicy::Error,
            max_points: 2000,
        },
    ]
}

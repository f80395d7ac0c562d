//! The paper's figures built from [`PlanSeries`] and [`TrackingSeries`].
//!
//! Naming scheme (file stems):
//!
//! | stem | content | paper |
//! |---|---|---|
//! | `fig1_xy` | planned path `x_imp` in the plane, start and goal (n_e = 3: x–y and x–z panels; n_e = 1: x against t) | Fig. 1 |
//! | `fig2_positions` | every task axis of `x_imp` against t, goal dashed | Fig. 2 |
//! | `fig3_force` | human force `f_h` components against t | Fig. 3 |
//! | `fig4_joint1`, `fig5_joint2` | desired and actual angle of joints 1 and 2 | Figs. 4, 5 |
//! | `fig_joint3`, `fig_joint4`, … | the same for joints ≥ 3 (no paper counterpart) | – |
//! | `fig6_ec` | commutative error `e_c` of every joint | Fig. 6 |
//! | `compare_tracking` | ‖e‖ and ‖τ‖ of several controllers (two panels) | – |

use crate::error::{ReportError, Result};
use crate::figure::{
    palette, FigureSpec, LineStyle, Marker, MarkerShape, Panel, PanelLayout, Rgb, Series,
};
use crate::input::{NamedTracking, NonFinitePolicy, PlanSeries, TrackingSeries};
use crate::point::Point;

/// Options shared by all figure builders.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FigureOptions {
    /// Width \[px\], 100–8192. Default 800.
    pub width: u32,
    /// Height \[px\], 100–8192. Default 500.
    pub height: u32,
    /// Maximum points drawn per series (min–max decimation, see
    /// [`crate::decimate_min_max`]); `0` draws all. Default 2000.
    pub max_points: usize,
    /// NaN / ±inf handling. Default [`NonFinitePolicy::Error`].
    pub non_finite: NonFinitePolicy,
}

impl Default for FigureOptions {
    fn default() -> Self {
        Self {
            width: 800,
            height: 500,
            max_points: 2000,
            non_finite: NonFinitePolicy::Error,
        }
    }
}

impl FigureOptions {
    /// Checks every field's range (the same limits [`crate::render`] applies); the error names the
    /// field. Every figure builder calls it.
    pub fn validate(&self) -> Result<()> {
        crate::figure::validate_size(
            [
                "FigureOptions::width",
                "FigureOptions::height",
                "FigureOptions::max_points",
            ],
            self.width,
            self.height,
            self.max_points,
        )
    }
}

const AXES: [&str; 3] = ["x", "y", "z"];

fn spec(
    name: &str,
    title: &str,
    caption: &str,
    o: &FigureOptions,
    panels: Vec<Panel>,
) -> FigureSpec {
    FigureSpec {
        name: name.to_string(),
        title: title.to_string(),
        caption: caption.to_string(),
        width: o.width,
        height: o.height,
        layout: PanelLayout::Columns,
        panels,
        non_finite: o.non_finite,
        max_points: o.max_points,
    }
}

fn zip(a: &[f64], b: &[f64]) -> Vec<Point> {
    a.iter().zip(b).map(|(&x, &y)| Point::new(x, y)).collect()
}

fn line(label: String, points: Vec<Point>, color: Rgb, style: LineStyle) -> Series {
    Series {
        label,
        points,
        color,
        style,
    }
}

const START: Rgb = Rgb(44, 160, 44);
const GOAL: Rgb = Rgb(214, 39, 40);

/// Fig. 1: the planned path `x_imp` with start (green circle) and goal (red cross).
///
/// `n_e = 2`: y \[m\] against x \[m\], equal scale. `n_e = 3`: two panels, the x–y and the x–z
/// projections. `n_e = 1`: x \[m\] against t \[s\], start at `t_0`, goal at `t_f`.
pub fn fig1_xy(plan: &PlanSeries, o: &FigureOptions) -> Result<FigureSpec> {
    o.validate()?;
    plan.validate(o.non_finite)?;
    let c = palette(0);
    let title = "Planned task-space path";
    let caption = "Fig. 1: optimal path x_imp(t) of the plan from start to goal.";
    let path_panel = |i: usize, j: usize| Panel {
        title: if plan.n_e == 3 {
            format!("{}–{} plane", AXES[i], AXES[j])
        } else {
            String::new()
        },
        x_label: format!("{} [m]", AXES[i]),
        y_label: format!("{} [m]", AXES[j]),
        series: vec![line(
            "planned path x_imp".into(),
            zip(&plan.x[i], &plan.x[j]),
            c,
            LineStyle::Solid,
        )],
        markers: vec![
            Marker {
                label: "start".into(),
                at: Point::new(plan.start[i], plan.start[j]),
                color: START,
                shape: MarkerShape::Circle,
            },
            Marker {
                label: "goal".into(),
                at: Point::new(plan.goal[i], plan.goal[j]),
                color: GOAL,
                shape: MarkerShape::Cross,
            },
        ],
        equal_aspect: true,
    };
    let panels = match plan.n_e {
        1 => {
            let (t0, tf) = (plan.t[0], plan.t[plan.t.len() - 1]);
            let mut p = path_panel(0, 0);
            p.x_label = "t [s]".into();
            p.y_label = "x [m]".into();
            p.equal_aspect = false;
            p.series[0].points = zip(&plan.t, &plan.x[0]);
            p.markers[0].at = Point::new(t0, plan.start[0]);
            p.markers[1].at = Point::new(tf, plan.goal[0]);
            vec![p]
        }
        2 => vec![path_panel(0, 1)],
        _ => vec![path_panel(0, 1), path_panel(0, 2)],
    };
    Ok(spec("fig1_xy", title, caption, o, panels))
}

/// Fig. 2: every task axis of `x_imp` \[m\] against t \[s\]; the goal of each axis dashed.
pub fn fig2_positions(plan: &PlanSeries, o: &FigureOptions) -> Result<FigureSpec> {
    o.validate()?;
    plan.validate(o.non_finite)?;
    let (t0, tf) = (plan.t[0], plan.t[plan.t.len() - 1]);
    let mut series = Vec::new();
    for i in 0..plan.n_e {
        let c = palette(i);
        series.push(line(
            format!("{}_imp", AXES[i]),
            zip(&plan.t, &plan.x[i]),
            c,
            LineStyle::Solid,
        ));
        series.push(line(
            format!("{} goal", AXES[i]),
            vec![Point::new(t0, plan.goal[i]), Point::new(tf, plan.goal[i])],
            c,
            LineStyle::Dashed,
        ));
    }
    let panel = Panel {
        x_label: "t [s]".into(),
        y_label: "position x_imp [m]".into(),
        series,
        ..Panel::default()
    };
    Ok(spec(
        "fig2_positions",
        "Planned positions",
        "Fig. 2: planned task-space positions x_imp(t) of every axis.",
        o,
        vec![panel],
    ))
}

/// Fig. 3: human force `f_h` \[N\] components against t \[s\].
pub fn fig3_force(plan: &PlanSeries, o: &FigureOptions) -> Result<FigureSpec> {
    o.validate()?;
    plan.validate(o.non_finite)?;
    let series = (0..plan.n_e)
        .map(|i| {
            line(
                format!("f_h,{}", AXES[i]),
                zip(&plan.t, &plan.f[i]),
                palette(i),
                LineStyle::Solid,
            )
        })
        .collect();
    let panel = Panel {
        x_label: "t [s]".into(),
        y_label: "human force f_h [N]".into(),
        series,
        ..Panel::default()
    };
    Ok(spec(
        "fig3_force",
        "Human force",
        "Fig. 3: human force f_h(t) predicted by the interaction model along the plan.",
        o,
        vec![panel],
    ))
}

/// The file stem of joint `j`'s figure (1-based): `fig4_joint1`, `fig5_joint2`, then
/// `fig_joint3`, `fig_joint4`, …
pub fn joint_figure_name(j: usize) -> String {
    match j {
        1 => "fig4_joint1".to_string(),
        2 => "fig5_joint2".to_string(),
        _ => format!("fig_joint{j}"),
    }
}

/// Figs. 4 and 5: actual `q` and desired `q_d` (dashed, drawn on top) angle \[rad\] of joint `j`
/// (1-based) against t \[s\]. Named by [`joint_figure_name`].
pub fn fig_joint(tr: &TrackingSeries, j: usize, o: &FigureOptions) -> Result<FigureSpec> {
    o.validate()?;
    tr.validate(o.non_finite)?;
    if j == 0 || j > tr.joints() {
        return Err(ReportError::InvalidSetting {
            field: "fig_joint::j",
            reason: format!("joint index must be in 1..={}, got {j}", tr.joints()),
        });
    }
    let k = j - 1;
    let panel = Panel {
        x_label: "t [s]".into(),
        y_label: format!("joint angle q_{j} [rad]"),
        series: vec![
            line(
                format!("actual q_{j}"),
                zip(&tr.t, &tr.q[k]),
                palette(0),
                LineStyle::Solid,
            ),
            line(
                format!("desired q_d,{j}"),
                zip(&tr.t, &tr.q_d[k]),
                palette(1),
                LineStyle::Dashed,
            ),
        ],
        ..Panel::default()
    };
    let paper = match j {
        1 => "Fig. 4: ",
        2 => "Fig. 5: ",
        _ => "",
    };
    Ok(spec(
        &joint_figure_name(j),
        &format!("Joint {j}: desired and actual angle"),
        &format!("{paper}tracking of joint {j}, desired q_d (dashed) and actual q."),
        o,
        vec![panel],
    ))
}

/// Fig. 6: commutative error `e_c` \[rad/s\] of every joint against t \[s\].
pub fn fig6_ec(tr: &TrackingSeries, o: &FigureOptions) -> Result<FigureSpec> {
    o.validate()?;
    tr.validate(o.non_finite)?;
    let series = (0..tr.joints())
        .map(|k| {
            line(
                format!("e_c,{}", k + 1),
                zip(&tr.t, &tr.e_c[k]),
                palette(k),
                LineStyle::Solid,
            )
        })
        .collect();
    let panel = Panel {
        x_label: "t [s]".into(),
        y_label: "commutative error e_c [rad/s]".into(),
        series,
        ..Panel::default()
    };
    Ok(spec(
        "fig6_ec",
        "Commutative error",
        "Fig. 6: commutative error e_c = 2ζe + ζ²∫e + ė of every joint.",
        o,
        vec![panel],
    ))
}

fn norms(cols: &[Vec<f64>], len: usize) -> Vec<f64> {
    (0..len)
        .map(|i| cols.iter().map(|c| c[i] * c[i]).sum::<f64>().sqrt())
        .collect()
}

/// Controller comparison (two panels side by side): tracking-error norm ‖e‖ \[rad\] and torque norm
/// ‖τ‖ \[N·m\] against t \[s\], one colour per run, labelled with its [`NamedTracking::name`].
/// Named `compare_tracking`.
pub fn compare_tracking(runs: &[NamedTracking], o: &FigureOptions) -> Result<FigureSpec> {
    o.validate()?;
    if runs.is_empty() {
        return Err(ReportError::Empty {
            what: "compare_tracking runs".to_string(),
        });
    }
    let (mut es, mut ts) = (Vec::new(), Vec::new());
    for (
        i,
        NamedTracking {
            name: label,
            series: tr,
        },
    ) in runs.iter().enumerate()
    {
        tr.validate(o.non_finite)?;
        let n = tr.t.len();
        es.push(line(
            label.clone(),
            zip(&tr.t, &norms(&tr.e, n)),
            palette(i),
            LineStyle::Solid,
        ));
        ts.push(line(
            label.clone(),
            zip(&tr.t, &norms(&tr.tau, n)),
            palette(i),
            LineStyle::Solid,
        ));
    }
    let mut s = spec(
        "compare_tracking",
        "Controller comparison",
        "Tracking-error norm ‖e‖ and torque norm ‖τ‖ of each controller on the same plan.",
        o,
        vec![
            Panel {
                title: "tracking error norm".into(),
                x_label: "t [s]".into(),
                y_label: "‖e‖ [rad]".into(),
                series: es,
                ..Panel::default()
            },
            Panel {
                title: "torque norm".into(),
                x_label: "t [s]".into(),
                y_label: "‖τ‖ [N·m]".into(),
                series: ts,
                ..Panel::default()
            },
        ],
    );
    s.layout = PanelLayout::Columns;
    Ok(s)
}

/// All standard figures for whatever inputs are present, in report order: `fig1_xy`,
/// `fig2_positions`, `fig3_force` (with a plan), one joint figure per joint and `fig6_ec` (with a
/// tracking run), and `compare_tracking` (with at least one comparison run).
pub fn standard_figures(
    plan: Option<&PlanSeries>,
    tracking: Option<&TrackingSeries>,
    compare: &[NamedTracking],
    o: &FigureOptions,
) -> Result<Vec<FigureSpec>> {
    let mut out = Vec::new();
    if let Some(p) = plan {
        out.push(fig1_xy(p, o)?);
        out.push(fig2_positions(p, o)?);
        out.push(fig3_force(p, o)?);
    }
    if let Some(tr) = tracking {
        for j in 1..=tr.joints() {
            out.push(fig_joint(tr, j, o)?);
        }
        out.push(fig6_ec(tr, o)?);
    }
    if !compare.is_empty() {
        out.push(compare_tracking(compare, o)?);
    }
    Ok(out)
}

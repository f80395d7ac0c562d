#![doc = include_str!("../README.md")]

mod anim;
mod decimate;
mod error;
mod figure;
mod figures;
mod font;
mod gif_enc;
mod html;
mod input;
mod legend;
mod plane;
mod point;
mod safety_figure;
mod viewer;
mod write;

pub use anim::{arm_gif, AnimationOptions, ArmFrames};
pub use decimate::{decimate_min_max, decimate_path};
pub use error::{ReportError, Result};
pub use figure::{
    palette, render, render_all, Figure, FigureSpec, LineStyle, Marker, MarkerShape, Panel,
    PanelLayout, Rgb, Series, PALETTE,
};
pub use figures::{
    compare_tracking, fig1_xy, fig2_positions, fig3_force, fig6_ec, fig_joint, joint_figure_name,
    standard_figures, FigureOptions,
};
pub use font::DEJAVU_SANS;
pub use html::{
    data_uri, escape_html, inline_svg, metrics_from_json, report_html, round_sig4, unit_by_suffix,
    MetricRow, ReportInput, SideBySide, SideBySideRow,
};
pub use input::{NamedTracking, NonFinitePolicy, PlanSeries, TrackingSeries};
pub use plane::{
    force_legend, nice_force_scale, planar_chain, project, Plane, PlaneAxes, PlaneAxisNames,
};
pub use point::Point;
pub use safety_figure::{safety_speed, SafetySpeedSeries, SpeedLimitSeries};
pub use viewer::{
    frame_picks, viewer_section, ArmFrame, ArmTrace, MAX_VIEWER_FRAMES, MAX_VIEWER_PATH, THREE_JS,
    VIEWER_JS,
};
pub use write::{figure_files, report_files, ReportFile};

/// The data a full report is drawn from; every part is optional.
#[derive(Debug, Clone, Copy, Default)]
pub struct ReportSources<'a> {
    /// The plan (figures 1–3).
    pub plan: Option<&'a PlanSeries>,
    /// The main tracking run (joint figures and `fig6_ec`).
    pub tracking: Option<&'a TrackingSeries>,
    /// Named runs for `compare_tracking` (skipped when empty).
    pub compare: &'a [NamedTracking],
    /// Arm frames for `arm.gif` (skipped when `None`).
    pub arm: Option<&'a ArmFrames>,
}

/// What [`build_report`] returns: the completed report input and the files to write.
#[derive(Debug, Clone, PartialEq)]
pub struct BuiltReport {
    /// The input with `figures` and `animation_gif` filled in.
    pub input: ReportInput,
    /// The files of [`report_files`] for that input (figures, `arm.gif`, `report.html`).
    pub files: Vec<ReportFile>,
}

/// The whole report stage in one call: renders [`standard_figures`] and the animation (the GIF on
/// one thread while the figures render on the other), fills `meta.figures` and
/// `meta.animation_gif` (appending to any figures already there), and returns the files of
/// [`report_files`], ready for the `hrc` facade to write, together with the completed input
/// ([`BuiltReport`]).
pub fn build_report(
    src: &ReportSources<'_>,
    mut meta: ReportInput,
    fig: &FigureOptions,
    anim: &AnimationOptions,
) -> Result<BuiltReport> {
    let specs = standard_figures(src.plan, src.tracking, src.compare, fig)?;
    let (figs, gif) = std::thread::scope(|s| {
        let h = src.arm.map(|a| s.spawn(move || arm_gif(a, anim)));
        let figs = specs.iter().map(render).collect::<Result<Vec<_>>>();
        let gif = h.map(|h| {
            h.join()
                .unwrap_or_else(|_| Err(ReportError::Draw("animation thread panicked".into())))
        });
        (figs, gif)
    });
    meta.figures.extend(figs?);
    if let Some(g) = gif {
        meta.animation_gif = Some(g?);
    }
    let files = report_files(&meta)?;
    Ok(BuiltReport { input: meta, files })
}

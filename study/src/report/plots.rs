//! SVG figures in the manner of the paper's Figures 2–10, drawn with plotters' SVG backend.
//!
//! Without the `ttf` feature plotters estimates text extents itself and the SVG backend emits
//! `<text>` elements that the browser renders, so no system fonts or fontconfig are needed.

use std::path::{Path, PathBuf};

use anyhow::anyhow;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use wmr_tuner::presets::Scenario;
use wmr_tuner::series::Sample;

use crate::own_paths::PathScheme;
use crate::paper;
use crate::runs::{ScenarioRuns, SchemeKind};

/// At most this many points per curve; min/max per bucket keeps every spike.
const MAX_POINTS: usize = 1600;

const FONT: &str = "sans-serif";

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// The Okabe–Ito palette (colour-blind safe), without its yellow (too faint on white), and a
/// neutral grey: nine colours for ten series, so one pair differs by its dash only.
mod palette {
    use plotters::style::RGBColor;
    pub const BLACK: RGBColor = RGBColor(0, 0, 0);
    pub const ORANGE: RGBColor = RGBColor(230, 159, 0);
    pub const SKY_BLUE: RGBColor = RGBColor(86, 180, 233);
    pub const BLUISH_GREEN: RGBColor = RGBColor(0, 158, 115);
    pub const BLUE: RGBColor = RGBColor(0, 114, 178);
    pub const VERMILLION: RGBColor = RGBColor(213, 94, 0);
    pub const REDDISH_PURPLE: RGBColor = RGBColor(204, 121, 167);
    pub const GREY: RGBColor = RGBColor(110, 110, 110);
}

/// A line's dash pattern.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Dash {
    Solid,
    Dashed,
    Dotted,
    LongDashed,
}

impl Dash {
    /// Dash length and gap in pixels (`None`: solid).
    fn pattern(self) -> Option<(u32, u32)> {
        match self {
            Dash::Solid => None,
            Dash::Dashed => Some((6, 4)),
            Dash::Dotted => Some((2, 3)),
            Dash::LongDashed => Some((14, 4)),
        }
    }
}

/// How a series is drawn: its colour and dash. Every series of a figure has its own.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct LineStyle {
    color: RGBColor,
    dash: Dash,
}

/// The reference path of the trajectory figures.
const REFERENCE: LineStyle = LineStyle {
    color: palette::BLACK,
    dash: Dash::Dashed,
};

/// A scheme's style. Variants of one scheme share its colour with another dash (paper's
/// scheme 1, the robust scheme tuned from the global one); bars, which have no dash, only
/// use the first six, which all differ in colour.
fn style(kind: SchemeKind) -> LineStyle {
    let (color, dash) = match kind {
        SchemeKind::Backstepping => (palette::BLUE, Dash::Solid),
        SchemeKind::SlidingMode => (palette::ORANGE, Dash::Solid),
        SchemeKind::ModelBased => (palette::BLUISH_GREEN, Dash::Solid),
        SchemeKind::Scheme1 => (palette::VERMILLION, Dash::Solid),
        SchemeKind::Scheme2 => (palette::REDDISH_PURPLE, Dash::Solid),
        SchemeKind::Scheme2Rounded => (palette::GREY, Dash::Dashed),
        SchemeKind::PaperScheme1 => (palette::VERMILLION, Dash::Dotted),
        SchemeKind::GlobalScheme => (palette::SKY_BLUE, Dash::Solid),
        SchemeKind::Robust => (palette::SKY_BLUE, Dash::LongDashed),
    };
    LineStyle { color, dash }
}

/// A scheme's style on the example paths: the circle's gains as the paper's scheme 1 gains
/// are drawn in the scenario figures, the path's gradient scheme as scheme 1, the global
/// scheme as the global scheme.
pub(super) fn path_style(scheme: PathScheme) -> LineStyle {
    match scheme {
        PathScheme::CircleGains => style(SchemeKind::PaperScheme1),
        PathScheme::Gradient => style(SchemeKind::Scheme1),
        PathScheme::Global => style(SchemeKind::GlobalScheme),
    }
}

/// Draws one curve in its style, with a legend swatch that shows the dash too.
fn draw_line<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    points: Vec<(f64, f64)>,
    line: LineStyle,
    label: &str,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let stroke = ShapeStyle::from(line.color).stroke_width(2);
    let series = match line.dash.pattern() {
        None => chart.draw_series(LineSeries::new(points, stroke))?,
        Some((size, gap)) => chart.draw_series(DashedLineSeries::new(points, size, gap, stroke))?,
    };
    // A solid swatch is one dash as long as the swatch.
    let (size, gap) = line.dash.pattern().unwrap_or((28, 1));
    series
        .label(label)
        .legend(move |(x, y)| DashedPathElement::new([(x, y), (x + 28, y)], size, gap, stroke));
    Ok(())
}

/// A time-series panel: which signal, its axis label, and whether every scheme sets the axis.
struct Panel {
    title: &'static str,
    y_label: &'static str,
    value: fn(&Sample) -> f64,
    /// Only schemes that [`SchemeKind::sets_torque_axis`] choose the y range (others clip),
    /// and the torque limit of this wheel is drawn at ±limit.
    limit: Option<f64>,
}

/// File names and captions of one scenario's figures.
pub fn scenario_figure_names(scenario: Scenario) -> Vec<(String, String)> {
    let (a, b) = paper::figure_numbers(scenario);
    let s = scenario.name();
    vec![
        (
            format!("{s}_errors.svg"),
            format!("Position errors xe, ye, θe ({s}; cf. the paper's Fig. {a}(a)–(c))"),
        ),
        (
            format!("{s}_trajectory.svg"),
            format!("Trajectories and the reference ({s}; cf. Fig. {a}(d))"),
        ),
        (
            format!("{s}_velocities.svg"),
            format!("Linear and angular velocity ({s}; cf. Fig. {b}(a)–(b))"),
        ),
        (
            format!("{s}_torques.svg"),
            format!(
                "Wheel torques ({s}; cf. Fig. {b}(c)–(d)); the axis fits the model-based \
                 schemes, the baselines' peaks of hundreds of N·m are clipped (see the table)"
            ),
        ),
    ]
}

/// File names and captions of the averaged bar charts.
pub fn bar_figure_names() -> Vec<(String, String)> {
    vec![
        (
            "fig8_position_errors.svg".to_owned(),
            "Mean over the three trajectories of the maximum position errors (cf. Fig. 8); \
             black ticks: the paper's values; a log axis where values span more than 30×"
                .to_owned(),
        ),
        (
            "fig9_velocities_settling.svg".to_owned(),
            "Mean of the maximum velocities and of the settling time (cf. Fig. 9); black ticks: \
             the paper's values; a log axis where values span more than 30×"
                .to_owned(),
        ),
        (
            "fig10_torques.svg".to_owned(),
            "Mean of the maximum torques, log scale (cf. Fig. 10); black ticks: the paper's values"
                .to_owned(),
        ),
    ]
}

/// The four time-series figures of a scenario.
pub fn scenario_figures(dir: &Path, sr: &ScenarioRuns) -> anyhow::Result<Vec<PathBuf>> {
    let names = scenario_figure_names(sr.scenario);
    let path = |i: usize| dir.join(&names[i].0);
    let s = sr.scenario.name();
    let errors = [
        Panel {
            title: "(a) xe",
            y_label: "xe [m]",
            value: |p| p.xe,
            limit: None,
        },
        Panel {
            title: "(b) ye",
            y_label: "ye [m]",
            value: |p| p.ye,
            limit: None,
        },
        Panel {
            title: "(c) θe",
            y_label: "θe [rad]",
            value: |p| p.thetae,
            limit: None,
        },
    ];
    time_panels(&path(0), &format!("{s}: position errors"), &errors, sr)?;
    trajectory(&path(1), &format!("{s}: trajectories"), sr)?;
    let velocities = [
        Panel {
            title: "(a) v",
            y_label: "v [m/s]",
            value: |p| p.v,
            limit: None,
        },
        Panel {
            title: "(b) ω",
            y_label: "ω [rad/s]",
            value: |p| p.w,
            limit: None,
        },
    ];
    time_panels(&path(2), &format!("{s}: velocities"), &velocities, sr)?;
    let torques = [
        Panel {
            title: "(c) τ1",
            y_label: "τ1 [N·m]",
            value: |p| p.tau1,
            limit: Some(sr.limits[0]),
        },
        Panel {
            title: "(d) τ2",
            y_label: "τ2 [N·m]",
            value: |p| p.tau2,
            limit: Some(sr.limits[1]),
        },
    ];
    time_panels(&path(3), &format!("{s}: wheel torques"), &torques, sr)?;
    Ok((0..4).map(path).collect())
}

fn svg_error<E: std::fmt::Debug>(path: &Path) -> impl FnOnce(E) -> anyhow::Error + '_ {
    move |e| anyhow!("cannot draw {}: {e:?}", path.display())
}

/// Stacked panels of signals against time, one curve per scheme.
fn time_panels(
    path: &Path,
    title: &str,
    panels: &[Panel],
    sr: &ScenarioRuns,
) -> anyhow::Result<()> {
    let height = 80 + 260 * panels.len() as u32;
    let root = SVGBackend::new(path, (960, height)).into_drawing_area();
    root.fill(&WHITE).map_err(svg_error(path))?;
    let root = root.titled(title, (FONT, 22)).map_err(svg_error(path))?;
    let areas = root.split_evenly((panels.len(), 1));
    let stop = sr.stop_time;
    for (i, (panel, area)) in panels.iter().zip(&areas).enumerate() {
        draw_panel(area, panel, sr, stop, i == 0).map_err(svg_error(path))?;
    }
    root.present().map_err(svg_error(path))?;
    Ok(())
}

fn draw_panel(
    area: &Area,
    panel: &Panel,
    sr: &ScenarioRuns,
    stop: f64,
    legend: bool,
) -> Result<(), DrawingAreaErrorKind<std::io::Error>> {
    let torque_axis = panel.limit.is_some();
    let limits = panel.limit.into_iter().flat_map(|l| [l, -l]);
    let (lo, hi) = y_range(
        sr.runs
            .iter()
            .filter(|r| !torque_axis || r.kind.sets_torque_axis())
            .flat_map(|r| r.samples.iter().map(panel.value))
            .chain(limits),
    );
    let mut chart = ChartBuilder::on(area)
        .caption(panel.title, (FONT, 16))
        .margin(8)
        .margin_right(28)
        .x_label_area_size(32)
        .y_label_area_size(64)
        .build_cartesian_2d(0.0..stop, lo..hi)?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc(panel.y_label)
        .label_style((FONT, 13))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    for run in &sr.runs {
        let points = decimate(
            run.samples
                .iter()
                .map(|s| (s.t, (panel.value)(s).clamp(lo, hi)))
                .collect(),
        );
        draw_line(&mut chart, points, style(run.kind), run.kind.label())?;
    }
    if let Some(limit) = panel.limit {
        let line =
            |level: f64| DashedLineSeries::new([(0.0, level), (stop, level)], 10, 6, BLACK.into());
        chart
            .draw_series(line(limit))?
            .label("torque limit ±τm")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLACK));
        chart.draw_series(line(-limit))?;
    }
    if legend {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .label_font((FONT, 13))
            .draw()?;
    }
    Ok(())
}

/// The xy paths of every scheme with the reference, on equal axes.
fn trajectory(path: &Path, title: &str, sr: &ScenarioRuns) -> anyhow::Result<()> {
    let reference: Vec<(f64, f64)> = sr
        .runs
        .first()
        .map(|r| r.samples.iter().map(|s| (s.xd, s.yd)).collect())
        .unwrap_or_default();
    let curves: Vec<Curve> = sr
        .runs
        .iter()
        .map(|run| Curve {
            label: run.kind.label().to_owned(),
            line: style(run.kind),
            points: run.samples.iter().map(|s| (s.x, s.y)).collect(),
        })
        .collect();
    let start = sr
        .runs
        .first()
        .and_then(|r| r.samples.first())
        .map(|s| (s.x, s.y));
    let frame = Frame::around(
        curves
            .iter()
            .flat_map(|c| c.points.iter().copied())
            .chain(reference.iter().copied()),
        0.04,
    );
    trajectory_figure(path, title, &reference, &curves, &[], start, frame)
}

/// One robot path of a trajectory figure.
pub(super) struct Curve {
    pub label: String,
    pub line: LineStyle,
    pub points: Vec<(f64, f64)>,
}

/// The square region a trajectory figure shows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Frame {
    cx: f64,
    cy: f64,
    span: f64,
}

impl Frame {
    /// The square around `points`, widened by `pad` of its side on each side.
    pub fn around(points: impl Iterator<Item = (f64, f64)>, pad: f64) -> Frame {
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for (x, y) in points.filter(|(x, y)| x.is_finite() && y.is_finite()) {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        if !x0.is_finite() {
            return Frame {
                cx: 0.0,
                cy: 0.0,
                span: 1.0,
            };
        }
        Frame {
            cx: (x0 + x1) / 2.0,
            cy: (y0 + y1) / 2.0,
            span: (x1 - x0).max(y1 - y0).max(1e-6) * (1.0 + 2.0 * pad),
        }
    }

    fn x(&self) -> std::ops::Range<f64> {
        (self.cx - self.span / 2.0)..(self.cx + self.span / 2.0)
    }

    fn y(&self) -> std::ops::Range<f64> {
        (self.cy - self.span / 2.0)..(self.cy + self.span / 2.0)
    }

    fn contains(&self, (x, y): (f64, f64)) -> bool {
        self.x().contains(&x) && self.y().contains(&y)
    }

    /// The stretches of `points` inside the frame: a curve that leaves it is cut at its edge
    /// rather than drawn along it.
    fn inside(&self, points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
        let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
        let mut current = Vec::new();
        for &p in points {
            if self.contains(p) {
                current.push(p);
            } else if !current.is_empty() {
                runs.push(std::mem::take(&mut current));
            }
        }
        if !current.is_empty() {
            runs.push(current);
        }
        runs
    }
}

/// Width of the legend beside a trajectory plot.
const LEGEND_WIDTH: u32 = 340;

/// The reference dashed, each curve in its style, the waypoints as rings and the robot's start
/// as a dot, on equal axes over `frame`, with the legend beside the plot (never over a curve).
pub(super) fn trajectory_figure(
    path: &Path,
    title: &str,
    reference: &[(f64, f64)],
    curves: &[Curve],
    waypoints: &[(f64, f64)],
    start: Option<(f64, f64)>,
    frame: Frame,
) -> anyhow::Result<()> {
    let root = SVGBackend::new(path, (820 + LEGEND_WIDTH, 860)).into_drawing_area();
    root.fill(&WHITE).map_err(svg_error(path))?;
    let (plot, legend) = root.split_horizontally(820);
    let draw = || -> Result<(), DrawingAreaErrorKind<std::io::Error>> {
        let mut chart = ChartBuilder::on(&plot)
            .caption(title, (FONT, 22))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d(frame.x(), frame.y())?;
        chart
            .configure_mesh()
            .x_desc("x [m]")
            .y_desc("y [m]")
            .label_style((FONT, 13))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()?;
        let mut entries = vec![("Reference".to_owned(), REFERENCE)];
        for curve in curves {
            for stretch in frame.inside(&curve.points) {
                draw_line(&mut chart, decimate(stretch), curve.line, "")?;
            }
            entries.push((curve.label.clone(), curve.line));
        }
        // The reference last, so its dashes show where a robot drives right on it.
        for stretch in frame.inside(reference) {
            draw_line(&mut chart, decimate(stretch), REFERENCE, "")?;
        }
        chart.draw_series(
            waypoints
                .iter()
                .filter(|&&p| frame.contains(p))
                .map(|&p| Circle::new(p, 4, BLACK.stroke_width(1))),
        )?;
        if let Some(p) = start.filter(|&p| frame.contains(p)) {
            chart.draw_series(std::iter::once(Circle::new(p, 5, BLACK.filled())))?;
        }
        draw_side_legend(&legend, &entries, !waypoints.is_empty(), start.is_some())?;
        root.present()
    };
    draw().map_err(svg_error(path))
}

/// The legend of a trajectory figure in its own area: a swatch showing each dash, the label,
/// then the markers' meaning.
fn draw_side_legend(
    area: &Area,
    entries: &[(String, LineStyle)],
    waypoints: bool,
    start: bool,
) -> Result<(), DrawingAreaErrorKind<std::io::Error>> {
    let row = |k: usize| 70 + 26 * k as i32;
    for (k, (label, line)) in entries.iter().enumerate() {
        let y = row(k);
        let stroke = ShapeStyle::from(line.color).stroke_width(2);
        let (size, gap) = line.dash.pattern().unwrap_or((28, 1));
        area.draw(&DashedPathElement::new(
            [(4, y), (32, y)],
            size,
            gap,
            stroke,
        ))?;
        area.draw(&Text::new(label.clone(), (40, y - 7), (FONT, 13)))?;
    }
    let mut k = entries.len();
    if waypoints {
        area.draw(&Circle::new((18, row(k)), 4, BLACK.stroke_width(1)))?;
        area.draw(&Text::new("waypoint", (40, row(k) - 7), (FONT, 13)))?;
        k += 1;
    }
    if start {
        area.draw(&Circle::new((18, row(k)), 5, BLACK.filled()))?;
        area.draw(&Text::new("robot's start", (40, row(k) - 7), (FONT, 13)))?;
    }
    Ok(())
}

/// A group of bars: the metric's name, our mean per scheme, the paper's mean per scheme.
struct BarGroup {
    name: &'static str,
    ours: Vec<f64>,
    paper: Vec<f64>,
}

/// The paper's five schemes, scheme 2 both ways (the reference row has no paper value and is
/// left out).
const BAR_SCHEMES: [SchemeKind; 6] = [
    SchemeKind::Backstepping,
    SchemeKind::SlidingMode,
    SchemeKind::ModelBased,
    SchemeKind::Scheme1,
    SchemeKind::Scheme2,
    SchemeKind::Scheme2Rounded,
];

/// Means over the scenarios of one table column, per scheme.
fn group(name: &'static str, column: usize, scenarios: &[ScenarioRuns]) -> BarGroup {
    let mut ours = Vec::new();
    let mut theirs = Vec::new();
    for kind in BAR_SCHEMES {
        let values: Vec<f64> = scenarios
            .iter()
            .filter_map(|sr| sr.run(kind).map(|r| r.metrics.table_row()[column]))
            .collect();
        // A scheme missing in some scenario has no meaningful mean.
        ours.push(if values.len() == scenarios.len() && !values.is_empty() {
            values.iter().sum::<f64>() / values.len() as f64
        } else {
            f64::NAN
        });
        let index = kind.paper_index().expect("the bar schemes are the paper's");
        let paper_values: Vec<f64> = scenarios
            .iter()
            .map(|sr| paper::table(sr.scenario)[index].1[column])
            .collect();
        theirs.push(paper_values.iter().sum::<f64>() / paper_values.len().max(1) as f64);
    }
    BarGroup {
        name,
        ours,
        paper: theirs,
    }
}

/// Figures 8–10: the averaged maxima.
pub fn bar_figures(dir: &Path, scenarios: &[ScenarioRuns]) -> anyhow::Result<Vec<PathBuf>> {
    let names = bar_figure_names();
    let paths: Vec<PathBuf> = names.iter().map(|(f, _)| dir.join(f)).collect();

    let fig8 = [
        group("x_em [m]", 0, scenarios),
        group("y_em [m]", 1, scenarios),
        group("θ_em [rad]", 2, scenarios),
    ];
    bar_chart(
        &paths[0],
        "Mean maximum position errors",
        &[("", &fig8[..], false)],
    )?;

    let velocities = [
        group("v_m [m/s]", 3, scenarios),
        group("ω_m [rad/s]", 4, scenarios),
    ];
    let settling = [group("t_s [s]", 7, scenarios)];
    bar_chart(
        &paths[1],
        "Mean maximum velocities and settling time",
        &[
            ("(a) velocities", &velocities[..], false),
            ("(b) settling time", &settling[..], false),
        ],
    )?;

    let torques = [
        group("τ1ma [N·m]", 5, scenarios),
        group("τ2ma [N·m]", 6, scenarios),
    ];
    bar_chart(
        &paths[2],
        "Mean maximum torques",
        &[("", &torques[..], true)],
    )?;
    Ok(paths)
}

/// Values spanning more than this factor get a log axis, or the small bars would vanish.
const LOG_AXIS_SPAN: f64 = 30.0;

fn wide_range(groups: &[BarGroup]) -> bool {
    let (lo, hi) = groups
        .iter()
        .flat_map(|g| g.ours.iter().chain(&g.paper))
        .filter(|v| v.is_finite() && **v > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
            (lo.min(*v), hi.max(*v))
        });
    hi / lo > LOG_AXIS_SPAN
}

/// Side-by-side panels `(title, groups, log scale)` of grouped bars; a panel whose values
/// span a wide range gets a log axis anyway.
fn bar_chart(path: &Path, title: &str, panels: &[(&str, &[BarGroup], bool)]) -> anyhow::Result<()> {
    let root = SVGBackend::new(path, (520 * panels.len() as u32 + 300, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(svg_error(path))?;
    let root = root.titled(title, (FONT, 22)).map_err(svg_error(path))?;
    let (plots, legend) = root.split_horizontally(520 * panels.len() as u32);
    let areas = plots.split_evenly((1, panels.len()));
    for ((panel_title, groups, log), area) in panels.iter().zip(&areas) {
        if *log || wide_range(groups) {
            draw_log_bars(area, panel_title, groups).map_err(svg_error(path))?;
        } else {
            draw_linear_bars(area, panel_title, groups).map_err(svg_error(path))?;
        }
    }
    draw_bar_legend(&legend).map_err(svg_error(path))?;
    root.present().map_err(svg_error(path))?;
    Ok(())
}

fn draw_linear_bars(
    area: &Area,
    title: &str,
    groups: &[BarGroup],
) -> Result<(), DrawingAreaErrorKind<std::io::Error>> {
    let top = groups
        .iter()
        .flat_map(|g| g.ours.iter().chain(&g.paper))
        .filter(|v| v.is_finite())
        .fold(0.0f64, |m, v| m.max(*v))
        .max(1e-9)
        * 1.15;
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 16))
        .margin(10)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(group_axis(groups), 0.0..top)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_label_formatter(&|x| group_name(groups, *x))
        .label_style((FONT, 14))
        .draw()?;
    draw_bars(&mut chart, groups, 0.0)
}

fn draw_log_bars(
    area: &Area,
    title: &str,
    groups: &[BarGroup],
) -> Result<(), DrawingAreaErrorKind<std::io::Error>> {
    let values = groups
        .iter()
        .flat_map(|g| g.ours.iter().chain(&g.paper))
        .filter(|v| v.is_finite() && **v > 0.0);
    let (lo, hi) = values.fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
        (lo.min(*v), hi.max(*v))
    });
    let bottom = 10f64.powf(lo.log10().floor());
    let top = 10f64.powf(hi.log10().ceil()).max(bottom * 10.0);
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 16))
        .margin(10)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(group_axis(groups), (bottom..top).log_scale())?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_label_formatter(&|x| group_name(groups, *x))
        .y_label_formatter(&|y| format!("{y}"))
        .label_style((FONT, 14))
        .draw()?;
    draw_bars(&mut chart, groups, bottom)
}

/// Group `g` spans `[g, g + 1)`; its label (the only tick) sits at the centre.
fn group_axis(groups: &[BarGroup]) -> GroupAxis {
    GroupAxis(groups.len())
}

/// A categorical x axis with one tick per group centre.
struct GroupAxis(usize);

impl Ranged for GroupAxis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        let span = f64::from(limit.1 - limit.0);
        limit.0 + (value / self.0.max(1) as f64 * span).round() as i32
    }

    fn key_points<H: KeyPointHint>(&self, _hint: H) -> Vec<f64> {
        (0..self.0).map(|g| g as f64 + 0.5).collect()
    }

    fn range(&self) -> std::ops::Range<f64> {
        0.0..self.0 as f64
    }
}

fn group_name(groups: &[BarGroup], x: f64) -> String {
    let g = x.floor();
    if (x - g - 0.5).abs() < 1e-9 && g >= 0.0 {
        groups
            .get(g as usize)
            .map_or(String::new(), |g| g.name.to_owned())
    } else {
        String::new()
    }
}

/// Bars of one chart; `bottom` is where bars start (0, or the log axis' floor).
fn draw_bars<X, Y>(
    chart: &mut ChartContext<'_, SVGBackend<'_>, Cartesian2d<X, Y>>,
    groups: &[BarGroup],
    bottom: f64,
) -> Result<(), DrawingAreaErrorKind<std::io::Error>>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let width = 0.8 / BAR_SCHEMES.len() as f64;
    for (g, group) in groups.iter().enumerate() {
        for (k, kind) in BAR_SCHEMES.iter().enumerate() {
            let x0 = g as f64 + 0.1 + width * k as f64;
            let x1 = x0 + width * 0.9;
            let color = style(*kind).color;
            if group.ours[k].is_finite() {
                chart.draw_series(std::iter::once(Rectangle::new(
                    [(x0, bottom), (x1, group.ours[k])],
                    color.filled(),
                )))?;
            }
            if group.paper[k].is_finite() {
                chart.draw_series(std::iter::once(PathElement::new(
                    [(x0, group.paper[k]), (x1, group.paper[k])],
                    BLACK.stroke_width(3),
                )))?;
            }
        }
    }
    Ok(())
}

fn draw_bar_legend(area: &Area) -> Result<(), DrawingAreaErrorKind<std::io::Error>> {
    for (k, kind) in BAR_SCHEMES.iter().enumerate() {
        let color = style(*kind).color;
        let y = 80 + 30 * k as i32;
        area.draw(&Rectangle::new([(10, y), (30, y + 16)], color.filled()))?;
        area.draw(&Text::new(kind.label(), (38, y + 2), (FONT, 14)))?;
    }
    let y = 80 + 30 * BAR_SCHEMES.len() as i32;
    area.draw(&Rectangle::new([(8, y + 7), (32, y + 10)], BLACK.filled()))?;
    area.draw(&Text::new("paper", (38, y + 2), (FONT, 14)))?;
    Ok(())
}

/// A padded range covering every finite value.
fn y_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.06).max(1e-3);
    (lo - pad, hi + pad)
}

/// Keeps the first and last point and, per bucket, the minimum and maximum in time order.
fn decimate(points: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    if points.len() <= MAX_POINTS {
        return points;
    }
    let bucket = points.len().div_ceil(MAX_POINTS / 2);
    let mut out = Vec::with_capacity(MAX_POINTS + 2);
    out.push(points[0]);
    for chunk in points[1..points.len() - 1].chunks(bucket) {
        let (mut imin, mut imax) = (0, 0);
        for (i, p) in chunk.iter().enumerate() {
            if p.1 < chunk[imin].1 {
                imin = i;
            }
            if p.1 > chunk[imax].1 {
                imax = i;
            }
        }
        let (a, b) = if imin <= imax {
            (imin, imax)
        } else {
            (imax, imin)
        };
        out.push(chunk[a]);
        if b != a {
            out.push(chunk[b]);
        }
    }
    out.push(points[points.len() - 1]);
    out
}

/// File name and caption of a scenario's robustness figure.
pub fn robustness_figure_name(scenario: Scenario) -> (String, String) {
    let s = scenario.name();
    (
        format!("{s}_robustness.svg"),
        format!(
            "Settling time of each model-based scheme on the held-out sampled plants ({s}): one \
             dot per plant, red where the plant breaks a torque limit, a black triangle for the \
             nominal plant; plants whose run fails are counted in the robustness table"
        ),
    )
}

/// One row per model-based scheme: the settling times of the held-out plants as dots.
pub fn robustness_figure(dir: &Path, sr: &ScenarioRuns) -> anyhow::Result<PathBuf> {
    let path = dir.join(robustness_figure_name(sr.scenario).0);
    let rows = &sr.robustness;
    let height = 120 + 48 * rows.len() as u32;
    let title = format!(
        "{}: settling time on {} held-out plants",
        sr.scenario.name(),
        rows.first().map_or(0, |r| r.held_out.runs.len())
    );
    {
        let root = SVGBackend::new(&path, (960, height)).into_drawing_area();
        root.fill(&WHITE).map_err(svg_error(&path))?;
        let root = root.titled(&title, (FONT, 22)).map_err(svg_error(&path))?;
        draw_robustness(&root, sr).map_err(svg_error(&path))?;
        root.present().map_err(svg_error(&path))?;
    }
    Ok(path)
}

fn draw_robustness(
    area: &Area,
    sr: &ScenarioRuns,
) -> Result<(), DrawingAreaErrorKind<std::io::Error>> {
    let rows = &sr.robustness;
    let times = rows.iter().flat_map(|r| r.held_out.settling_times());
    let hi = times.fold(1.0_f64, f64::max) * 1.05;
    let n = rows.len();
    let labels: Vec<&'static str> = rows.iter().map(|r| r.kind.label()).collect();
    let mut chart = ChartBuilder::on(area)
        .margin(8)
        .margin_right(28)
        .x_label_area_size(36)
        .y_label_area_size(300)
        .build_cartesian_2d(0.0..hi, -0.5..(n as f64 - 0.5))?;
    chart
        .configure_mesh()
        .x_desc("settling time t_s [s]")
        .y_labels(n)
        .y_label_formatter(&|y| {
            let i = y.round();
            if (y - i).abs() < 1e-6 && i >= 0.0 {
                labels.get(i as usize).copied().unwrap_or("").to_owned()
            } else {
                String::new()
            }
        })
        .label_style((FONT, 13))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    let limits = sr.limits;
    for (i, row) in rows.iter().enumerate() {
        let y = i as f64;
        let color = style(row.kind).color;
        // Spread the dots a little vertically by plant index so equal times stay visible.
        let count = row.held_out.runs.len().max(1) as f64;
        let dots = row
            .held_out
            .runs
            .iter()
            .enumerate()
            .filter_map(|(k, run)| run.result.as_ref().ok().map(|m| (k, m)))
            .map(|(k, m)| {
                let keeps = m.tau1_max <= limits[0] && m.tau2_max <= limits[1];
                let jitter = (k as f64 / count - 0.5) * 0.5;
                let fill = if keeps { color } else { RGBColor(220, 30, 30) };
                Circle::new((m.settling_time, y + jitter), 3, fill.filled())
            });
        chart.draw_series(dots)?;
        if let Some(t) = row.held_out.nominal_settling_time() {
            chart.draw_series(std::iter::once(TriangleMarker::new(
                (t, y),
                7,
                BLACK.filled(),
            )))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The series of a time-series figure, as `draw_panel` draws them.
    fn time_series_styles() -> Vec<(&'static str, LineStyle)> {
        SchemeKind::ALL
            .iter()
            .map(|&k| (k.label(), style(k)))
            .collect()
    }

    /// The series of a trajectory figure: the reference, then the schemes.
    fn trajectory_styles() -> Vec<(&'static str, LineStyle)> {
        std::iter::once(("Reference", REFERENCE))
            .chain(time_series_styles())
            .collect()
    }

    fn assert_distinct<T: PartialEq + std::fmt::Debug>(figure: &str, series: &[(&str, T)]) {
        for (i, (a, style_a)) in series.iter().enumerate() {
            for (b, style_b) in &series[i + 1..] {
                assert_ne!(style_a, style_b, "{figure}: {a} and {b} are drawn alike");
            }
        }
    }

    #[test]
    fn no_two_series_of_a_figure_share_a_style() {
        assert_eq!(trajectory_styles().len(), 10);
        assert_distinct("time series", &time_series_styles());
        assert_distinct("trajectory", &trajectory_styles());
        // Bars are filled: their colour alone tells them apart.
        let bars: Vec<_> = BAR_SCHEMES
            .iter()
            .map(|&k| (k.label(), style(k).color))
            .collect();
        assert_distinct("bars", &bars);
    }

    #[test]
    fn every_colour_is_colour_blind_safe() {
        let safe = [
            palette::BLACK,
            palette::ORANGE,
            palette::SKY_BLUE,
            palette::BLUISH_GREEN,
            palette::BLUE,
            palette::VERMILLION,
            palette::REDDISH_PURPLE,
            palette::GREY,
        ];
        // The Okabe–Ito values, so a typo in the palette cannot pass.
        let okabe_ito = [
            (0, 0, 0),
            (230, 159, 0),
            (86, 180, 233),
            (0, 158, 115),
            (0, 114, 178),
            (213, 94, 0),
            (204, 121, 167),
        ];
        for (colour, rgb) in safe.iter().zip(okabe_ito) {
            assert_eq!((colour.0, colour.1, colour.2), rgb);
        }
        for (label, line) in trajectory_styles() {
            assert!(safe.contains(&line.color), "{label}: {:?}", line.color);
        }
    }

    #[test]
    fn a_trajectory_legend_shows_each_dash() {
        let dir = std::env::temp_dir().join(format!("wmr-plots-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("legend.svg");
        {
            let root = SVGBackend::new(&path, (300, 200)).into_drawing_area();
            let mut chart = ChartBuilder::on(&root)
                .build_cartesian_2d(0.0..1.0, 0.0..1.0)
                .unwrap();
            for (label, line) in trajectory_styles() {
                draw_line(&mut chart, Vec::new(), line, label).unwrap();
            }
            chart.configure_series_labels().draw().unwrap();
            root.present().unwrap();
        }
        let svg = std::fs::read_to_string(&path).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        // The series have no points, so every stroke is a legend swatch: one for a solid
        // line, one per dash for a dashed one.
        let strokes = |rgb: RGBColor| {
            let stroke = format!("stroke=\"#{:02X}{:02X}{:02X}\"", rgb.0, rgb.1, rgb.2);
            svg.matches(&stroke).count()
        };
        assert_eq!(strokes(palette::ORANGE), 1, "{svg}");
        assert!(
            strokes(palette::GREY) >= 2,
            "scheme 2 rounded is solid: {svg}"
        );
        assert!(
            strokes(palette::BLACK) >= 2,
            "the reference is solid: {svg}"
        );
    }

    #[test]
    fn a_curve_leaving_the_frame_is_cut_at_its_edge_not_drawn_along_it() {
        let frame = Frame::around([(0.0, 0.0), (1.0, 1.0)].into_iter(), 0.0);
        let curve = [
            (0.5, 0.5),
            (0.9, 0.9),
            (5.0, 5.0),
            (40.0, -3.0),
            (0.2, 0.8),
            (0.3, 0.7),
        ];
        assert_eq!(
            frame.inside(&curve),
            vec![vec![(0.5, 0.5), (0.9, 0.9)], vec![(0.2, 0.8), (0.3, 0.7)]]
        );
        // Equal scales: the frame is the square around the wider side.
        let wide = Frame::around([(0.0, 0.0), (4.0, 1.0)].into_iter(), 0.25);
        assert_eq!((wide.x(), wide.y()), (-1.0..5.0, -2.5..3.5));
    }

    #[test]
    fn decimation_keeps_spikes_and_ends() {
        let mut points: Vec<(f64, f64)> = (0..8001).map(|j| (j as f64 * 0.01, 0.0)).collect();
        points[1234].1 = 1000.0;
        points[5000].1 = -3.0;
        let out = decimate(points.clone());
        assert!(out.len() <= MAX_POINTS + 2);
        assert_eq!(out[0], points[0]);
        assert_eq!(*out.last().unwrap(), points[8000]);
        assert!(out.contains(&points[1234]));
        assert!(out.contains(&points[5000]));
        assert!(out.windows(2).all(|w| w[0].0 < w[1].0));
    }
}

//! Log–log plots of the reports (SVG by plotters): one colour and marker
//! per series, joined in x order, and an optional dashed front.

use std::path::Path;

use plotters::prelude::*;

const COLOURS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

/// One plot.
pub struct LogLog<'a> {
    /// The caption.
    pub title: String,
    /// The x axis' label.
    pub x: &'a str,
    /// The y axis' label.
    pub y: &'a str,
    /// How y tick labels are written.
    pub y_format: &'a dyn Fn(&f64) -> String,
    /// `(name, points)`: each series' points, only positive finite ones
    /// drawn.
    pub series: Vec<(String, Vec<(f64, f64)>)>,
    /// A dashed line over the others (a Pareto front), and its name.
    pub front: Option<(String, Vec<(f64, f64)>)>,
}

/// Writes `plot` to `path` as an SVG.
///
/// # Errors
/// If there is nothing positive and finite to draw, or the file cannot be
/// written.
pub fn log_log(path: &Path, plot: &LogLog<'_>) -> Result<(), String> {
    let e = |e: &dyn std::fmt::Display| format!("plot {}: {e}", path.display());
    let drawable = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite() && p.0 > 0.0 && p.1 > 0.0;
    let all: Vec<(f64, f64)> = plot
        .series
        .iter()
        .flat_map(|(_, s)| s.iter().filter(drawable).copied())
        .collect();
    if all.is_empty() {
        return Err(e(&"nothing positive and finite to plot"));
    }
    let span = |f: fn(&(f64, f64)) -> f64| {
        all.iter()
            .map(f)
            .fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)))
    };
    let ((x0, x1), (y0, y1)) = (span(|p| p.0), span(|p| p.1));
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(&plot.title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(
            (x0 / 1.5..x1 * 1.5).log_scale(),
            (y0 / 1.5..y1 * 1.5).log_scale(),
        )
        .map_err(|x| e(&x))?;
    chart
        .configure_mesh()
        .x_desc(plot.x)
        .y_desc(plot.y)
        .y_label_formatter(plot.y_format)
        .draw()
        .map_err(|x| e(&x))?;
    for (k, (name, points)) in plot.series.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        let mut points: Vec<(f64, f64)> = points.iter().filter(drawable).copied().collect();
        if points.is_empty() {
            continue;
        }
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart
            .draw_series(LineSeries::new(points.clone(), colour.stroke_width(1)))
            .map_err(|x| e(&x))?;
        let series = match k % 3 {
            0 => chart.draw_series(
                points
                    .iter()
                    .map(|&p| Circle::new(p, 5, colour.filled()).into_dyn()),
            ),
            1 => chart.draw_series(
                points
                    .iter()
                    .map(|&p| TriangleMarker::new(p, 6, colour.filled()).into_dyn()),
            ),
            _ => chart.draw_series(
                points
                    .iter()
                    .map(|&p| Cross::new(p, 5, colour.stroke_width(2)).into_dyn()),
            ),
        }
        .map_err(|x| e(&x))?;
        // The legend shows each series' own marker.
        series
            .label(name.clone())
            .legend(move |(x, y)| match k % 3 {
                0 => Circle::new((x + 8, y), 4, colour.filled()).into_dyn(),
                1 => TriangleMarker::new((x + 8, y), 5, colour.filled()).into_dyn(),
                _ => Cross::new((x + 8, y), 4, colour.stroke_width(2)).into_dyn(),
            });
    }
    if let Some((name, front)) = &plot.front {
        let mut front: Vec<(f64, f64)> = front.iter().filter(drawable).copied().collect();
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart
            .draw_series(DashedLineSeries::new(front, 6, 4, BLACK.stroke_width(2)))
            .map_err(|x| e(&x))?
            .label(name.clone())
            .legend(|(x, y)| PathElement::new([(x, y), (x + 16, y)], BLACK.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .label_font(("sans-serif", 13))
        .draw()
        .map_err(|x| e(&x))?;
    root.present().map_err(|x| e(&x))?;
    Ok(())
}

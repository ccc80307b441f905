//! Error against wall time, log–log, one marker shape and colour per
//! configuration family (joined across resolution levels), the Pareto
//! front as a dashed line: an SVG by plotters.

use std::path::Path;

use plotters::prelude::*;

use super::Row;
use super::problems::Problem;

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

/// Writes the plot of `rows` (one problem's) to `path`.
pub fn error_against_time(path: &Path, problem: &Problem, rows: &[&Row]) -> Result<(), String> {
    let e = |e: &dyn std::fmt::Display| format!("plot {}: {e}", path.display());
    let finite: Vec<&Row> = rows
        .iter()
        .copied()
        .filter(|r| r.error.is_finite() && r.error > 0.0 && r.seconds > 0.0)
        .collect();
    if finite.is_empty() {
        return Err(e(&"no finite errors to plot"));
    }
    let (t0, t1) = finite.iter().fold((f64::MAX, f64::MIN), |(a, b), r| {
        (a.min(r.seconds), b.max(r.seconds))
    });
    let (e0, e1) = finite.iter().fold((f64::MAX, f64::MIN), |(a, b), r| {
        (a.min(r.error), b.max(r.error))
    });
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("{}: error against wall time", problem.name),
            ("sans-serif", 22),
        )
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(
            (t0 / 1.5..t1 * 1.5).log_scale(),
            (e0 / 1.5..e1 * 1.5).log_scale(),
        )
        .map_err(|x| e(&x))?;
    chart
        .configure_mesh()
        .x_desc("wall time, s")
        .y_desc("error")
        .y_label_formatter(&|v| format!("{:.1} %", 100.0 * v))
        .draw()
        .map_err(|x| e(&x))?;
    let mut families: Vec<&str> = Vec::new();
    for r in &finite {
        if !families.contains(&r.family.as_str()) {
            families.push(&r.family);
        }
    }
    for (k, family) in families.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        let mut points: Vec<(f64, f64)> = finite
            .iter()
            .filter(|r| r.family == *family)
            .map(|r| (r.seconds, r.error))
            .collect();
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
        series
            .label(family.to_string())
            .legend(move |(x, y)| Circle::new((x + 8, y), 4, colour.filled()));
    }
    // The Pareto front: no run both faster and more accurate.
    let mut front: Vec<(f64, f64)> = super::report::pareto(&finite)
        .into_iter()
        .map(|i| (finite[i].seconds, finite[i].error))
        .collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    chart
        .draw_series(DashedLineSeries::new(front, 6, 4, BLACK.stroke_width(2)))
        .map_err(|x| e(&x))?
        .label("Pareto front")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 16, y)], BLACK.stroke_width(2)));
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

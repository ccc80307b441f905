//! `eddy plot`: a run's `stats.csv` against time, as one SVG of four
//! panels (the energy budget; density error; `dt`, coloured by the bound
//! that decided it; the fastest particle), drawn by plotters.

use std::path::PathBuf;
use std::process::ExitCode;

use eddy_io::StatsTable;
use plotters::coord::{CoordTranslate, Shift};
use plotters::prelude::*;

/// Options of `eddy plot`.
#[derive(Debug, clap::Args)]
pub struct PlotArgs {
    /// A run's output folder (holding `stats.csv`), or a statistics CSV.
    run: PathBuf,
    /// Where to write the SVG (default: `stats.svg` beside the CSV).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Line colours, one per series of a panel.
const COLOURS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(0, 0, 0),
];

/// The bounds that decide `dt`, as `stats.csv` names them, and a colour each.
const LIMITS: [(&str, RGBColor); 6] = [
    ("cfl", RGBColor(31, 119, 180)),
    ("force", RGBColor(214, 39, 40)),
    ("viscous", RGBColor(44, 160, 44)),
    ("max_dt", RGBColor(148, 103, 189)),
    ("fixed", RGBColor(127, 127, 127)),
    ("frame", RGBColor(255, 127, 14)),
];

/// One panel: a title, its y axis and its series `(name, values)`.
struct Panel<'a> {
    title: &'a str,
    y: &'a str,
    series: Vec<(&'a str, Vec<f64>)>,
}

pub fn plot(args: &PlotArgs) -> ExitCode {
    match draw(args) {
        Ok(path) => {
            println!("wrote {}", path.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(crate::BAD_INPUT)
        }
    }
}

fn draw(args: &PlotArgs) -> Result<PathBuf, String> {
    if !args.run.exists() {
        return Err(format!(
            "{}: no such run folder or statistics file (a run writes its folder with `eddy run SCENE --out DIR`; the default is out/<scene>)",
            args.run.display()
        ));
    }
    let csv = if args.run.is_dir() {
        args.run.join("stats.csv")
    } else {
        args.run.clone()
    };
    if !csv.exists() {
        return Err(format!(
            "{} has no statistics: run a scene with \"csv\" in its [output] formats (the default) first",
            csv.display()
        ));
    }
    let table = StatsTable::read(&csv).map_err(|e| e.to_string())?;
    let column = |name: &str| {
        table
            .numbers(name)
            .ok_or_else(|| format!("{}: no `{name}` column", csv.display()))
    };
    let time = column("time")?;
    if table.is_empty() {
        return Err(format!("{}: no frames yet", csv.display()));
    }
    let percent = |name: &str| column(name).map(|v| v.iter().map(|x| 100.0 * x).collect());
    let panels = [
        Panel {
            title: "energy budget",
            y: "J",
            series: vec![
                ("kinetic", column("kinetic_energy")?),
                ("potential", column("potential_energy")?),
                ("internal", column("internal_energy")?),
                ("total", column("total_energy")?),
            ],
        },
        Panel {
            title: "density error |ρ/ρ0 − 1|",
            y: "%",
            series: vec![
                ("mean", percent("mean_density_error")?),
                ("max", percent("max_density_error")?),
            ],
        },
        Panel {
            title: "fastest particle",
            y: "m/s",
            series: vec![("max speed", column("max_speed")?)],
        },
    ];
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| csv.with_file_name("stats.svg"));
    let dt = column("dt")?;
    let limits = table
        .text("dt_limit")
        .ok_or_else(|| format!("{}: no `dt_limit` column", csv.display()))?;
    render(&out, &time, &panels, (&dt, &limits))?;
    Ok(out)
}

/// Draws the panels and the time step into the SVG at `out`.
fn render(
    out: &std::path::Path,
    time: &[f64],
    panels: &[Panel<'_>],
    (dt, limits): (&[f64], &[&str]),
) -> Result<(), String> {
    let e = |x: &dyn std::fmt::Display| format!("plot {}: {x}", out.display());
    let root = SVGBackend::new(out, (960, 1200)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let areas = root.split_evenly((4, 1));
    for (panel, area) in panels.iter().zip(&areas) {
        lines(area, time, panel).map_err(|x| e(&x))?;
    }
    steps(&areas[3], time, dt, limits).map_err(|x| e(&x))?;
    root.present().map_err(|x| e(&x))?;
    Ok(())
}

/// The x range of `time`, never empty.
fn span(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
    if lo > hi {
        (0.0, 1.0)
    } else if lo == hi {
        (
            lo - 0.5 * lo.abs().max(1e-12),
            hi + 0.5 * hi.abs().max(1e-12),
        )
    } else {
        (lo, hi)
    }
}

fn lines(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    time: &[f64],
    panel: &Panel<'_>,
) -> Result<(), Box<dyn std::error::Error>> {
    let (t0, t1) = span(time.iter().copied());
    let (y0, y1) = span(panel.series.iter().flat_map(|(_, v)| v.iter().copied()));
    let pad = 0.05 * (y1 - y0);
    let mut chart = ChartBuilder::on(area)
        .caption(panel.title, ("sans-serif", 20))
        .margin(10)
        .x_label_area_size(36)
        .y_label_area_size(70)
        .build_cartesian_2d(t0..t1, y0 - pad..y1 + pad)?;
    chart
        .configure_mesh()
        .x_desc("time, s")
        .y_desc(panel.y)
        .draw()?;
    for (k, (name, values)) in panel.series.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        let points: Vec<(f64, f64)> = time
            .iter()
            .zip(values)
            .filter(|(t, v)| t.is_finite() && v.is_finite())
            .map(|(&t, &v)| (t, v))
            .collect();
        chart
            .draw_series(LineSeries::new(points, colour.stroke_width(2)))?
            .label(*name)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 16, y)], colour.stroke_width(2)));
    }
    Ok(legend(&mut chart)?)
}

/// A panel's legend, in its upper right corner.
fn legend<'a, 'b: 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, SVGBackend<'b>, CT>,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .label_font(("sans-serif", 13))
        .draw()
        .map_err(|e| e.to_string())
}

/// `dt` (in ms) against time, each frame's point coloured by the bound
/// that decided it (frame 0, with no step, left out).
fn steps(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    time: &[f64],
    dt: &[f64],
    limits: &[&str],
) -> Result<(), Box<dyn std::error::Error>> {
    let points: Vec<(f64, f64, &str)> = time
        .iter()
        .zip(dt)
        .zip(limits)
        .filter(|((t, d), _)| t.is_finite() && d.is_finite() && **d > 0.0)
        .map(|((&t, &d), &l)| (t, 1e3 * d, l))
        .collect();
    let (t0, t1) = span(time.iter().copied());
    let (d0, d1) = span(points.iter().map(|p| p.1));
    let (d0, d1) = (0.0f64.min(d0), 1.1 * d1);
    let mut chart = ChartBuilder::on(area)
        .caption(
            "time step, by the bound that decided it",
            ("sans-serif", 20),
        )
        .margin(10)
        .x_label_area_size(36)
        .y_label_area_size(70)
        .build_cartesian_2d(t0..t1, d0..d1)?;
    chart
        .configure_mesh()
        .x_desc("time, s")
        .y_desc("dt, ms")
        .draw()?;
    for (name, colour) in LIMITS {
        let mine: Vec<(f64, f64)> = points
            .iter()
            .filter(|p| p.2 == name)
            .map(|p| (p.0, p.1))
            .collect();
        if mine.is_empty() {
            continue;
        }
        chart
            .draw_series(mine.iter().map(|&p| Circle::new(p, 3, colour.filled())))?
            .label(name)
            .legend(move |(x, y)| Circle::new((x + 8, y), 4, colour.filled()));
    }
    Ok(legend(&mut chart)?)
}

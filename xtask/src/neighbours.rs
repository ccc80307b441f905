//! `cargo xtask neighbours`: the neighbour structures side by side on the
//! dam-break block of the benchmark scene (spacing h/2, h = 0.04 m).

use std::fmt::Write as _;
use std::path::PathBuf;

use eddy_spatial::{AnyStructure, NeighbourSearch, Schedule, StructureKind, samples};
use glam::Vec3;
use rayon::prelude::*;

use crate::{machine, timing};

/// Support radius of the benchmark scene, in metres.
const H: f32 = 0.04;
/// Above this many particles brute force (O(n²)) is not run, and the
/// uniform grid, itself tested against brute force, is the reference.
const BRUTE_LIMIT: usize = 20_000;

/// Options of `cargo xtask neighbours`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Small and quick: nx = 20 (16,000 particles), 3 timing repeats.
    #[arg(long)]
    quick: bool,
    /// Block of nx × 2nx × nx particles (default 51: 265,302 particles).
    #[arg(long)]
    nx: Option<usize>,
    /// Timing repeats; the median is reported (default 3 quick, 7 otherwise).
    #[arg(long)]
    repeats: Option<usize>,
    /// Also write the table as CSV to this file.
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Also write the table as a Markdown report to this file.
    #[arg(long)]
    markdown: Option<PathBuf>,
}

/// One structure's measurements.
#[derive(Debug, Clone)]
struct Row {
    kind: StructureKind,
    build_ms: f64,
    pass_ms: Option<f64>,
    memory: usize,
    candidates: f64,
    neighbours: f64,
    false_candidates: f64,
    aliased: u64,
    dropped: usize,
    missed: u64,
    wrong: u64,
}

/// Sorted neighbour lists of every particle.
fn neighbour_sets(s: &AnyStructure) -> Vec<Vec<u32>> {
    (0..s.len())
        .into_par_iter()
        .map(|i| {
            let mut v = Vec::new();
            s.for_each_neighbour(i, |n| v.push(n.index as u32));
            v.sort_unstable();
            v
        })
        .collect()
}

/// Visits every neighbour of every particle, in parallel.
fn full_pass(s: &AnyStructure, out: &mut [f32]) {
    out.par_iter_mut().enumerate().for_each(|(i, o)| {
        let mut acc = 0.0;
        s.for_each_neighbour(i, |n| acc += n.r2);
        *o = acc;
    });
}

/// (missed, wrong): reference neighbours not found, and found ones that
/// the reference does not have.
fn compare(reference: &[Vec<u32>], found: &[Vec<u32>]) -> (u64, u64) {
    reference
        .par_iter()
        .zip(found)
        .map(|(r, f)| {
            let common = r.iter().filter(|j| f.binary_search(j).is_ok()).count();
            ((r.len() - common) as u64, (f.len() - common) as u64)
        })
        .reduce(|| (0, 0), |a, b| (a.0 + b.0, a.1 + b.1))
}

fn measure(
    kind: StructureKind,
    points: &[Vec3],
    repeats: usize,
    reference: Option<&[Vec<u32>]>,
) -> Result<(Row, Vec<Vec<u32>>), String> {
    let n = points.len();
    let mut s = AnyStructure::new(kind);
    let mut failure = None;
    let build = timing::median(repeats, || {
        if let Err(e) = s.build_with(points, H, Schedule::Parallel) {
            failure = Some(e.to_string());
        }
    });
    if let Some(e) = failure {
        return Err(format!("{kind}: {e}"));
    }
    let brute_too_big = kind == StructureKind::BruteForce && n > BRUTE_LIMIT;
    let pass_ms = (!brute_too_big).then(|| {
        let mut out = vec![0.0; n];
        timing::ms(timing::median(repeats, || full_pass(&s, &mut out)))
    });
    let stats = s.survey_with(Schedule::Parallel);
    let sets = neighbour_sets(&s);
    let (missed, wrong) = reference.map_or((0, 0), |r| compare(r, &sets));
    let per = |v: u64| v as f64 / n.max(1) as f64;
    let row = Row {
        kind,
        build_ms: timing::ms(build),
        pass_ms,
        memory: s.memory_bytes(),
        candidates: per(stats.candidates),
        neighbours: per(stats.neighbours),
        false_candidates: per(stats.false_candidates()),
        aliased: stats.aliased,
        dropped: s.dropped().len(),
        missed,
        wrong,
    };
    Ok((row, sets))
}

/// Runs the comparison and prints (and optionally writes) the table.
pub fn run(args: &Args) -> Result<(), String> {
    let nx = args.nx.unwrap_or(if args.quick { 20 } else { 51 });
    if nx == 0 {
        return Err("--nx must be at least 1".into());
    }
    let repeats = args.repeats.unwrap_or(if args.quick { 3 } else { 7 });
    let points = samples::dam_break_block(nx, H / 2.0);
    let n = points.len();
    let reference_kind = if n <= BRUTE_LIMIT {
        StructureKind::BruteForce
    } else {
        StructureKind::Uniform
    };
    eprintln!(
        "neighbour structures: {n} particles ({nx} × {} × {nx} dam-break block, spacing h/2, h = {H} m), \
         median of {repeats}, {} threads",
        2 * nx,
        rayon::current_num_threads()
    );

    let (reference_row, reference) = measure(reference_kind, &points, repeats, None)?;
    let mut rows = vec![reference_row];
    for kind in StructureKind::ALL {
        if kind == reference_kind || (kind == StructureKind::BruteForce && n > BRUTE_LIMIT) {
            continue;
        }
        eprintln!("  {kind} ...");
        rows.push(measure(kind, &points, repeats, Some(&reference))?.0);
    }
    rows.sort_by_key(|r| r.kind);

    let table = render_table(&rows, n, reference_kind);
    print!("{table}");
    if let Some(path) = &args.csv {
        std::fs::write(path, render_csv(&rows, n))
            .map_err(|e| format!("writing {}: {e}", path.display()))?;
        eprintln!("wrote {}", path.display());
    }
    if let Some(path) = &args.markdown {
        let report = format!(
            "# Neighbour structures compared\n\nGenerated by `cargo xtask neighbours{}`.\n\n\
             Machine: {}. {n} particles ({nx} × {} × {nx} dam-break block, spacing h/2, h = {H} m), \
             {} threads, median of {repeats} runs. Build and pass times are wall-clock on a shared machine.\n\n{table}\n{}",
            if args.quick { " --quick" } else { "" },
            machine::describe(),
            2 * nx,
            rayon::current_num_threads(),
            LEGEND
        );
        std::fs::write(path, report).map_err(|e| format!("writing {}: {e}", path.display()))?;
        eprintln!("wrote {}", path.display());
    }
    if let Some(bad) = rows
        .iter()
        .find(|r| r.wrong > 0 || (r.missed > 0 && r.dropped == 0))
    {
        return Err(format!(
            "{} disagrees with the {}: {} missed, {} wrong neighbours",
            bad.kind, reference_kind, bad.missed, bad.wrong
        ));
    }
    Ok(())
}

const LEGEND: &str = "\
Columns: *build* = parallel build; *pass* = one parallel pass visiting every neighbour of every particle; \
*bytes/p* = memory held per particle; *cand/q*, *nbr/q*, *false/q* = candidates examined, true neighbours and \
rejected candidates per query; *aliased* = candidates from hash aliasing (all queries); *dropped* = particles \
a structure lost (bucket overflow); *missed* = reference neighbours not found (only dropped particles may be missed).\n";

fn render_table(rows: &[Row], n: usize, reference: StructureKind) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "| structure | build ms | pass ms | memory MiB | bytes/p | cand/q | nbr/q | false/q | aliased | dropped | missed |"
    );
    let _ = writeln!(
        out,
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
    );
    for r in rows {
        let pass = r
            .pass_ms
            .map_or("(O(n²), skipped)".to_owned(), |p| format!("{p:.2}"));
        let missed = if r.kind == reference {
            "reference".to_owned()
        } else {
            r.missed.to_string()
        };
        let _ = writeln!(
            out,
            "| {} | {:.2} | {pass} | {:.2} | {:.1} | {:.1} | {:.1} | {:.1} | {} | {} | {missed} |",
            r.kind.name(),
            r.build_ms,
            r.memory as f64 / (1024.0 * 1024.0),
            r.memory as f64 / n.max(1) as f64,
            r.candidates,
            r.neighbours,
            r.false_candidates,
            r.aliased,
            r.dropped,
        );
    }
    out
}

fn render_csv(rows: &[Row], n: usize) -> String {
    let mut out = String::from(
        "structure,particles,build_ms,pass_ms,memory_bytes,candidates_per_query,neighbours_per_query,false_per_query,aliased,dropped,missed\n",
    );
    for r in rows {
        let _ = writeln!(
            out,
            "{},{n},{:.4},{},{},{:.3},{:.3},{:.3},{},{},{}",
            r.kind.name(),
            r.build_ms,
            r.pass_ms.map_or(String::new(), |p| format!("{p:.4}")),
            r.memory,
            r.candidates,
            r.neighbours,
            r.false_candidates,
            r.aliased,
            r.dropped,
            r.missed
        );
    }
    out
}

//! `nbv rank`, `nbv select` and `nbv bench`: scene in, JSON or a table out.

use std::io::IsTerminal;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use nbv::problem::ViewProblem;
use nbv::rank::{Progress, RankOptions, Ranking};
use nbv::select::{SelectOptions, Selection, SelectionAlgorithm};
use nbv_scene::output::{RankingDocument, SelectionDocument};
use nbv_scene::scene::Scene;
use serde::Serialize;

use super::flags::lambda_override;
use super::input::{read_scene, write_stdout};
use super::output::{MM_PER_M, OUTPUT_VERSION, json_text, max_std_mm_mrad};
use super::{BenchArgs, CliError, Format, Method, RankArgs, SelectArgs};

/// Work (views × points) above which a progress bar is worth showing.
const PROGRESS_MIN_WORK: usize = 200_000;

/// How often the bar redraws at most, per second (indicatif's rate limit).
const PROGRESS_REFRESH_HZ: u8 = 15;

/// A bar of views done / total on stderr, or `None` when stderr is not a
/// terminal (pipes, CI, tests) or the job is small; then the library runs its
/// plain path without a progress callback.
fn progress_bar(message: &str, views: usize, work: usize, terminal: bool) -> Option<ProgressBar> {
    if !terminal || work < PROGRESS_MIN_WORK {
        return None;
    }
    let target = ProgressDrawTarget::stderr_with_hz(PROGRESS_REFRESH_HZ);
    let bar = ProgressBar::with_draw_target(Some(views as u64), target);
    if let Ok(style) =
        ProgressStyle::with_template("{msg} [{wide_bar}] {pos}/{len} views [{elapsed}, eta {eta}]")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(message.to_owned());
    Some(bar)
}

/// Moves `bar` to the reported count (called per chunk from rayon workers).
fn update(bar: &ProgressBar) -> impl Fn(Progress) + Sync + '_ {
    move |p: Progress| bar.set_position(p.done as u64)
}

/// Runs `plain`, or `hooked` with a callback that moves a bar when
/// [`progress_bar`] decides one is worth drawing.
fn with_progress<T>(
    message: &str,
    problem: &ViewProblem,
    plain: impl FnOnce() -> T,
    hooked: impl FnOnce(&(dyn Fn(Progress) + Sync)) -> T,
) -> T {
    match progress_bar(message, views(problem), work(problem), stderr_is_terminal()) {
        Some(bar) => {
            let out = hooked(&update(&bar));
            bar.finish_and_clear();
            out
        }
        None => plain(),
    }
}

/// A scene's problem, with the scene to explain the ranking core's errors in its terms
/// ([`Scene::explain`]) and the file's name.
fn load_problem(path: &std::path::Path) -> Result<(String, Scene, ViewProblem), CliError> {
    let (name, scene) = read_scene(path)?;
    let problem = scene
        .to_problem()
        .map_err(|e| CliError::new(name.clone(), e))?;
    Ok((name, scene, problem))
}

/// [`load_problem`] with `--lambda` (checked first) in place of the scene's.
fn load_problem_with_lambda(
    path: &std::path::Path,
    lambda: Option<f64>,
) -> Result<(String, Scene, ViewProblem), CliError> {
    let lambda = lambda_override(lambda)?;
    let (name, scene, problem) = load_problem(path)?;
    match lambda {
        Some(value) => {
            let problem = problem
                .with_lambda(value)
                .map_err(|e| CliError::flag("--lambda", e))?;
            Ok((name, scene, problem))
        }
        None => Ok((name, scene, problem)),
    }
}

fn threads(t: Option<u16>) -> Option<usize> {
    t.map(usize::from)
}

fn views(problem: &ViewProblem) -> usize {
    problem.candidates().len()
}

fn work(problem: &ViewProblem) -> usize {
    views(problem).saturating_mul(problem.points().len())
}

fn stderr_is_terminal() -> bool {
    std::io::stderr().is_terminal()
}

/// `nbv rank --format json` (the document shared with the Python package).
fn to_json(ranking: &Ranking, top: usize) -> Result<String, CliError> {
    // Without `--top`, the ranking as it is (`top` copies every view and its id).
    let shortened;
    let ranking = if top >= ranking.views.len() {
        ranking
    } else {
        shortened = ranking.top(top);
        &shortened
    };
    json_text(&RankingDocument {
        version: OUTPUT_VERSION,
        ranking,
    })
}

/// The text table; with `occluded` (the scene can hide points: a mesh with
/// self-occlusion, or occluders) a `hidden` column follows `seen`, so that tables of
/// scenes without occlusion stay as they were.
/// The header counts `problem`'s candidates and the id column is as wide as its longest
/// id, so that `--top N`'s table (whose ranking holds only the best N) has the lines of the
/// full table's first N.
fn to_table(
    name: &str,
    problem: &ViewProblem,
    ranking: &Ranking,
    top: usize,
    occluded: bool,
) -> String {
    let (prior_t, prior_r) = max_std_mm_mrad(&ranking.prior_std);
    // Modulo a sphere's symmetry (axes through one point) no rotation is left to report.
    let has_rotation = ranking.std_axes[3..].iter().any(Option::is_some);
    let rotation = |r: f64, precision: usize, width: usize| {
        if has_rotation {
            format!("{r:>width$.precision$}")
        } else {
            format!("{:>width$}", "—")
        }
    };
    let mut out = format!(
        "{name}: {} views, lambda {}, prior entropy {:.3} nats, prior max std {prior_t:.2} mm / {} mrad\n",
        problem.candidates().len(),
        ranking.lambda,
        ranking.prior_entropy_nats,
        rotation(prior_r, 2, 0),
    );
    let id_width = problem
        .candidates()
        .iter()
        .map(|c| c.id.chars().count())
        .max()
        .unwrap_or(2)
        .max(2);
    let hidden_header = if occluded {
        format!("  {:>6}", "hidden")
    } else {
        String::new()
    };
    // With competing hypotheses, one more column: the lower bound on what the view tells
    // about which is true (the part of `gain` that is not the weighted Gaussian gain).
    let hypotheses = problem.hypotheses().is_some();
    out.push_str(&format!(
        "{:>4}  {:<id_width$}  {:>10}  {:>8}  {:>10}  {:>6}{hidden_header}  {:>11}  {:>12}{}\n",
        "rank",
        "id",
        "gain/nats",
        "cost",
        "score",
        "seen",
        "max σt/mm",
        "max σr/mrad",
        if hypotheses { "  I(h;z)/nats" } else { "" },
    ));
    for (i, v) in ranking.views.iter().take(top).enumerate() {
        let note = v
            .not_seen
            .map(|r| format!("  ({})", r.describe()))
            .unwrap_or_default();
        let mi = v
            .hypothesis_mi
            .map(|mi| format!("  {:>12.4}", mi.lower))
            .unwrap_or_default();
        let (std_t, std_r) = max_std_mm_mrad(&v.posterior_std);
        let hidden = if occluded {
            format!("  {:>6}", v.hidden)
        } else {
            String::new()
        };
        out.push_str(&format!(
            "{:>4}  {:<id_width$}  {:>10.4}  {:>8.4}  {:>10.4}  {:>6}{hidden}  {:>11.3}  {:>12}{mi}{note}\n",
            i + 1,
            v.id,
            v.gain_nats,
            v.cost,
            v.score,
            v.seen,
            std_t,
            rotation(std_r, 3, 12),
        ));
    }
    if hypotheses {
        out.push_str(
            "gain = I(h;z) (lower bound, which hypothesis is true) + weighted gain within each; \
             seen, cost and σ: the heaviest hypothesis\n",
        );
    }
    out
}

pub(crate) fn rank(args: &RankArgs) -> Result<(), CliError> {
    let start = Instant::now();
    let (name, scene, problem) = load_problem_with_lambda(&args.scene, args.lambda)?;
    let parsed = Instant::now();
    let options = RankOptions::with_threads(threads(args.threads));
    // With `--top N` only the best N are ranked (the same N views, bit for bit).
    let ranking = with_progress(
        "ranking",
        &problem,
        || match args.top {
            Some(n) => problem.rank_top(n, &options),
            None => problem.rank(&options),
        },
        |progress| match args.top {
            Some(n) => problem.rank_top_with_progress(n, &options, progress),
            None => problem.rank_with_progress(&options, progress),
        },
    )
    .map_err(|e| CliError::new(name.clone(), scene.explain(e)))?;
    let ranked = Instant::now();
    CliError::check_finite(&name, &ranking)?;
    let top = args.top.unwrap_or(usize::MAX);
    let text = match args.format {
        Format::Json => to_json(&ranking, top)?,
        Format::Table => to_table(
            &name,
            &problem,
            &ranking,
            top,
            problem.occlusion().is_some(),
        ),
    };
    write_stdout(&text)?;
    if args.timings {
        let done = Instant::now();
        let s = |a: Instant, b: Instant| b.duration_since(a).as_secs_f64();
        eprintln!(
            "timings: parse {:.6} s, rank {:.6} s, write {:.6} s ({} views × {} points)",
            s(start, parsed),
            s(parsed, ranked),
            s(ranked, done),
            views(&problem),
            problem.points().len(),
        );
    }
    Ok(())
}

pub(crate) fn select(args: &SelectArgs) -> Result<(), CliError> {
    if args.path && args.method == Method::Distorted {
        return Err(CliError::flag("--path", nbv::NbvError::PathNeedsGreedy));
    }
    let (name, scene, problem) = load_problem_with_lambda(&args.scene, args.lambda)?;
    let (algorithm, method) = match args.method {
        // Lazy greedy makes exactly the picks of plain greedy, with fewer evaluations.
        Method::Greedy => (SelectionAlgorithm::LazyGreedy, "greedy"),
        Method::Distorted => (SelectionAlgorithm::DistortedGreedy, "distorted"),
    };
    let options = SelectOptions::new(args.k as usize)
        .with_algorithm(algorithm)
        .with_threads(threads(args.threads))
        .with_path(args.path);
    let selection = with_progress(
        "selecting",
        &problem,
        || problem.select(&options),
        |progress| problem.select_with_progress(&options, progress),
    )
    .map_err(|e| CliError::new(name.clone(), scene.explain(e)))?;
    let doc = SelectionDocument {
        version: OUTPUT_VERSION,
        method,
        lambda: problem.lambda(),
        selection: &selection,
    };
    CliError::check_finite(&name, &doc)?;
    let text = match args.format {
        Format::Json => json_text(&doc)?,
        Format::Table => selection_table(&name, method, args.k, &problem, &selection),
    };
    write_stdout(&text)
}

/// `nbv select`'s table: the picks in pick order, the totals and the bound, then the
/// visiting order with each visit's cost and camera position.
fn selection_table(
    name: &str,
    method: &str,
    k: u32,
    problem: &ViewProblem,
    s: &Selection,
) -> String {
    let charged = if s.path {
        "costs along the path from the current view"
    } else {
        "each cost from the current view"
    };
    let mut out = format!(
        "{name}: {method}, {} of {} views, lambda {}, {charged}\n",
        s.picks.len(),
        views(problem),
        problem.lambda(),
    );
    let id_width = s
        .picks
        .iter()
        .map(|p| p.id.chars().count())
        .max()
        .unwrap_or(2)
        .max(5);
    out.push_str(&format!(
        "{:>4}  {:<id_width$}  {:>10}  {:>8}  {:>10}\n",
        "pick", "id", "gain/nats", "cost", "score"
    ));
    for (i, p) in s.picks.iter().enumerate() {
        out.push_str(&format!(
            "{:>4}  {:<id_width$}  {:>10.4}  {:>8.4}  {:>10.4}\n",
            i + 1,
            p.id,
            p.marginal_gain_nats,
            p.cost,
            p.marginal_score
        ));
    }
    out.push_str(&format!(
        "{:>4}  {:<id_width$}  {:>10.4}  {:>8.4}  {:>10.4}\n",
        "", "total", s.total_gain_nats, s.total_cost, s.total_score
    ));
    let (std_t, std_r) = max_std_mm_mrad(&s.posterior_std);
    out.push_str(&format!(
        "gain of any {k} views at most {:.4} nats; posterior max std {std_t:.3} mm / {std_r:.3} mrad\n",
        s.gain_upper_bound_nats,
    ));
    out.push_str(&format!(
        "{:>5}  {:<id_width$}  {:>8}  {:>9}  {:>9}  {:>9}\n",
        "visit", "id", "cost", "x/mm", "y/mm", "z/mm"
    ));
    for (i, v) in s.visits.iter().enumerate() {
        let (x, y, z) = v
            .t_world_camera
            .map_or((f64::NAN, f64::NAN, f64::NAN), |t| {
                let p = t.translation() * MM_PER_M;
                (p.x, p.y, p.z)
            });
        out.push_str(&format!(
            "{:>5}  {:<id_width$}  {:>8.4}  {x:>9.1}  {y:>9.1}  {z:>9.1}\n",
            i + 1,
            v.id,
            v.cost
        ));
    }
    out
}

/// `nbv bench --format json`.
#[derive(Serialize)]
struct BenchJson {
    version: u32,
    /// Candidate views ranked per repetition.
    view_count: usize,
    /// Object points.
    point_count: usize,
    /// Threads the ranking ran on.
    threads: usize,
    repeat: u32,
    /// Median wall time of one ranking, seconds.
    median_time: f64,
    /// Fastest ranking, seconds.
    min_time: f64,
    /// Median time per view and point, seconds.
    time_per_view_point: f64,
}

/// Nanoseconds per second, for the bench table.
const NS_PER_S: f64 = 1e9;

pub(crate) fn bench(args: &BenchArgs) -> Result<(), CliError> {
    let (name, scene, problem) = load_problem(&args.scene)?;
    let options = RankOptions::with_threads(threads(args.threads));
    let bar = if stderr_is_terminal() {
        ProgressBar::with_draw_target(Some(u64::from(args.repeat)), ProgressDrawTarget::stderr())
    } else {
        ProgressBar::hidden()
    };
    let mut seconds = Vec::with_capacity(args.repeat as usize);
    for _ in 0..args.repeat {
        let start = Instant::now();
        let ranking = match args.top {
            Some(n) => problem.rank_top(n, &options),
            None => problem.rank(&options),
        }
        .map_err(|e| CliError::new(name.clone(), scene.explain(e)))?;
        seconds.push(start.elapsed().as_secs_f64());
        std::hint::black_box(ranking);
        bar.inc(1);
    }
    bar.finish_and_clear();
    seconds.sort_by(f64::total_cmp);
    let median_time = median(&seconds);
    let per = (problem.candidates().len() * problem.points().len()).max(1) as f64;
    let doc = BenchJson {
        version: OUTPUT_VERSION,
        view_count: problem.candidates().len(),
        point_count: problem.points().len(),
        threads: options.parallelism.thread_count(),
        repeat: args.repeat,
        median_time,
        min_time: seconds.first().copied().unwrap_or(0.0),
        time_per_view_point: median_time / per,
    };
    CliError::check_finite(&name, &doc)?;
    let text = match args.format {
        Format::Json => json_text(&doc)?,
        Format::Table => format!(
            "{name}: {} views × {} points, {} threads, {} repeats{}\nmedian {:.6} s, min {:.6} s, {:.2} ns per view·point\n",
            doc.view_count,
            doc.point_count,
            doc.threads,
            doc.repeat,
            args.top
                .map(|n| format!(", best {n} ranked"))
                .unwrap_or_default(),
            doc.median_time,
            doc.min_time,
            doc.time_per_view_point * NS_PER_S,
        ),
    };
    write_stdout(&text)
}

/// Median of sorted, non-empty samples (mean of the middle two for even counts).
fn median(sorted: &[f64]) -> f64 {
    let n = sorted.len();
    match n {
        0 => 0.0,
        _ if n % 2 == 1 => sorted[n / 2],
        _ => 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bar_only_on_a_terminal_and_for_long_runs() {
        assert!(progress_bar("ranking", 10_000, 10_000_000, false).is_none());
        assert!(progress_bar("ranking", 10, PROGRESS_MIN_WORK - 1, true).is_none());
        let bar = progress_bar("ranking", 10_000, 10_000_000, true).unwrap();
        assert_eq!(bar.length(), Some(10_000));
        assert_eq!(bar.position(), 0);
        let callback = update(&bar);
        callback(Progress {
            done: 4_096,
            total: 10_000,
        });
        assert_eq!(bar.position(), 4_096);
        bar.finish_and_clear();
    }

    #[test]
    fn median_of_odd_and_even_counts() {
        approx::assert_relative_eq!(median(&[1.0, 2.0, 7.0]), 2.0);
        approx::assert_relative_eq!(median(&[1.0, 2.0, 4.0, 7.0]), 3.0);
        approx::assert_relative_eq!(median(&[]), 0.0);
    }
}

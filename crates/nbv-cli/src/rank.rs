//! `nbv rank`, `nbv select` and `nbv bench`: scene in, JSON or a table out.

use std::io::IsTerminal;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use nbv::problem::ViewProblem;
use nbv::rank::{Progress, RankOptions, Ranking};
use nbv::select::{SelectOptions, SelectionAlgorithm};
use nbv_scene::scene::Scene;
use serde::Serialize;

use super::input::{read_scene, write_stdout};
use super::{BenchArgs, CliError, Format, Method, RankArgs, SelectArgs};

/// Version of the JSON documents the CLI prints.
const OUTPUT_VERSION: u32 = 1;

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

/// `nbv rank --format json`: the output version, then the library's [`Ranking`] as it
/// serialises itself.
#[derive(Serialize)]
struct RankingJson<'a> {
    version: u32,
    #[serde(flatten)]
    ranking: &'a Ranking,
}

fn to_json(ranking: &Ranking, top: usize) -> Result<String, CliError> {
    json_text(&RankingJson {
        version: OUTPUT_VERSION,
        ranking: &ranking.top(top),
    })
}

fn json_text<T: Serialize>(doc: &T) -> Result<String, CliError> {
    let mut text = serde_json::to_string_pretty(doc)
        .map_err(|e| CliError::new("<stdout>", format!("cannot serialise: {e}")))?;
    text.push('\n');
    Ok(text)
}

/// Millimetres per metre and degrees per radian, for the table.
const MM_PER_M: f64 = 1000.0;

fn to_table(name: &str, ranking: &Ranking, top: usize, lambda: f64) -> String {
    let max3 = |s: &[f64]| s.iter().copied().fold(0.0_f64, f64::max);
    let prior_t = max3(&ranking.prior_std[..3]) * MM_PER_M;
    let prior_r = max3(&ranking.prior_std[3..]).to_degrees();
    let mut out = format!(
        "{name}: {} views, lambda {lambda}, prior entropy {:.3} nats, prior max std {prior_t:.2} mm / {prior_r:.3} deg\n",
        ranking.views.len(),
        ranking.prior_entropy_nats,
    );
    let id_width = ranking
        .views
        .iter()
        .map(|v| v.id.chars().count())
        .max()
        .unwrap_or(2)
        .max(2);
    out.push_str(&format!(
        "{:>4}  {:<id_width$}  {:>10}  {:>8}  {:>10}  {:>6}  {:>11}  {:>12}\n",
        "rank", "id", "gain/nats", "cost", "score", "seen", "max σt/mm", "max σr/deg"
    ));
    for (i, v) in ranking.views.iter().take(top).enumerate() {
        let note = v
            .not_seen
            .map(|r| format!("  ({})", r.describe()))
            .unwrap_or_default();
        out.push_str(&format!(
            "{:>4}  {:<id_width$}  {:>10.4}  {:>8.4}  {:>10.4}  {:>6}  {:>11.3}  {:>12.4}{note}\n",
            i + 1,
            v.id,
            v.gain_nats,
            v.cost,
            v.score,
            v.seen,
            max3(&v.posterior_std[..3]) * MM_PER_M,
            max3(&v.posterior_std[3..]).to_degrees(),
        ));
    }
    out
}

pub(crate) fn rank(args: &RankArgs) -> Result<(), CliError> {
    let (name, scene, problem) = load_problem(&args.scene)?;
    let options = RankOptions::with_threads(threads(args.threads));
    let ranking = with_progress(
        "ranking",
        &problem,
        || problem.rank(&options),
        |progress| problem.rank_with_progress(&options, progress),
    )
    .map_err(|e| CliError::new(name.clone(), scene.explain(e)))?;
    CliError::check_finite(&name, &ranking)?;
    let top = args.top.unwrap_or(usize::MAX);
    let text = match args.format {
        Format::Json => to_json(&ranking, top)?,
        Format::Table => to_table(&name, &ranking, top, problem.lambda()),
    };
    write_stdout(&text)
}

/// `nbv select --format json`: the output version and method, then the library's
/// [`nbv::select::Selection`] as it serialises itself.
#[derive(Serialize)]
struct SelectionJson<'a> {
    version: u32,
    method: &'static str,
    #[serde(flatten)]
    selection: &'a nbv::select::Selection,
}

pub(crate) fn select(args: &SelectArgs) -> Result<(), CliError> {
    let (name, scene, problem) = load_problem(&args.scene)?;
    let (algorithm, method) = match args.method {
        // Lazy greedy makes exactly the picks of plain greedy, with fewer evaluations.
        Method::Greedy => (SelectionAlgorithm::LazyGreedy, "greedy"),
        Method::Distorted => (SelectionAlgorithm::DistortedGreedy, "distorted"),
    };
    let options = SelectOptions::new(args.k as usize)
        .with_algorithm(algorithm)
        .with_threads(threads(args.threads));
    let selection = with_progress(
        "selecting",
        &problem,
        || problem.select(&options),
        |progress| problem.select_with_progress(&options, progress),
    )
    .map_err(|e| CliError::new(name.clone(), scene.explain(e)))?;
    let doc = SelectionJson {
        version: OUTPUT_VERSION,
        method,
        selection: &selection,
    };
    CliError::check_finite(&name, &doc)?;
    write_stdout(&json_text(&doc)?)
}

#[derive(Serialize)]
struct BenchJson {
    version: u32,
    views: usize,
    points: usize,
    threads: Option<usize>,
    repeat: u32,
    median_seconds: f64,
    min_seconds: f64,
    ns_per_view_point: f64,
}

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
        let ranking = problem
            .rank(&options)
            .map_err(|e| CliError::new(name.clone(), scene.explain(e)))?;
        seconds.push(start.elapsed().as_secs_f64());
        std::hint::black_box(ranking);
        bar.inc(1);
    }
    bar.finish_and_clear();
    seconds.sort_by(f64::total_cmp);
    let median_seconds = median(&seconds);
    let per = (problem.candidates().len() * problem.points().len()).max(1) as f64;
    let doc = BenchJson {
        version: OUTPUT_VERSION,
        views: problem.candidates().len(),
        points: problem.points().len(),
        threads: threads(args.threads),
        repeat: args.repeat,
        median_seconds,
        min_seconds: seconds.first().copied().unwrap_or(0.0),
        ns_per_view_point: median_seconds * 1e9 / per,
    };
    CliError::check_finite(&name, &doc)?;
    write_stdout(&json_text(&doc)?)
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

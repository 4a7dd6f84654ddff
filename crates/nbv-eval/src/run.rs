//! Running a suite: [`evaluate_scene`] (one scene, every policy: what one worker runs) and
//! [`run_suite`] (every scene, on a pool of threads, collected in suite order).

use std::path::Path;
use std::time::Instant;

use nbv::parallel::Parallelism;
use nbv::scorer::ViewScorer;
use nbv::select::{InformationProblem, SelectOptions, SelectionAlgorithm};
use nbv_active::active_loop::{ActiveLoop, LoopLog};
use nbv_active::estimate::UpdateSettings;
use nbv_active::policy::{GainMinusCost, RandomViews, SelectionPolicy, ViewScore};
use nbv_active::sensor::SimulatedSensor;
use nbv_active::simulate::{LoopScene, TruthSpec, summarise, trial_truth};
use nbv_scene::scene::Scene;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rayon::prelude::*;

use crate::oracle::{Oracle, binomial_at_most, exhaustive};
use crate::seeds::{
    STREAM_NOISE, STREAM_RANDOM_LOOP, STREAM_RANDOM_SET, STREAM_SCENE, derive_seed,
};
use crate::{
    EvalError, EvalRecord, EvalSpec, NotComputed, Policy, SceneEvaluation, SceneFailure, Suite,
    SuiteResult,
};

/// The seed of scene `scene_index` of a suite with seed `suite_seed`: every random choice
/// of that scene (the random policy's set, the trials' true poses and pixel noise) derives
/// from it, so a scene's records do not depend on which thread ran it, or on the others.
///
/// ```
/// let a = nbv_eval::scene_seed(7, 3);
/// assert_eq!(a, nbv_eval::scene_seed(7, 3));
/// assert_ne!(a, nbv_eval::scene_seed(7, 4));
/// ```
pub fn scene_seed(suite_seed: u64, scene_index: usize) -> u64 {
    derive_seed(suite_seed, scene_index as u64, STREAM_SCENE)
}

/// Evaluates every policy of `spec` on the scene file `path` (labelled `label` in the
/// records), the scene being number `scene_index` of its suite (its seeds derive from the
/// suite seed and this index, [`scene_seed`]). Runs on the calling thread.
///
/// For each policy: the set of `k` views it picks on the prior (gain, cost, score, the
/// scene's upper bound, the exhaustive optimum when affordable), then `spec.trials` runs of
/// the simulated loop, which takes the policy's picks in order and then its continuation
/// ([`Policy::continuation`]) until `spec.stop` fires.
///
/// Errors: the scene cannot be read or prepared ([`EvalError::Scene`]); selection or the
/// loop fails ([`EvalError::Selection`], [`EvalError::Loop`], naming the policy).
///
/// ```
/// use nbv_eval::{EvalSpec, Policy, evaluate_scene};
/// let path = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/scenes/demo.json"));
/// let spec = EvalSpec { policies: vec![Policy::Greedy, Policy::Lazy, Policy::Oracle], ..EvalSpec::new(2)? };
/// let out = evaluate_scene(path, "demo.json", &spec, 0)?;
/// assert_eq!(out.records.len(), 3);
/// let (greedy, lazy, oracle) = (&out.records[0], &out.records[1], &out.records[2]);
/// assert_eq!(greedy.selected, lazy.selected);
/// // C(32, 2) = 496 sets: the oracle ran, and nothing beats it or its bound.
/// let optimum = oracle.optimum.unwrap();
/// assert!(greedy.total_gain <= optimum + 1e-12 && optimum <= greedy.upper_bound + 1e-12);
/// approx::assert_relative_eq!(oracle.total_score, oracle.optimum_score.unwrap());
/// # Ok::<(), nbv_eval::EvalError>(())
/// ```
pub fn evaluate_scene(
    path: &Path,
    label: &str,
    spec: &EvalSpec,
    scene_index: usize,
) -> Result<SceneEvaluation, EvalError> {
    let scene_err = |source| EvalError::Scene {
        path: path.to_owned(),
        source: Box::new(source),
    };
    let mut scene = Scene::from_path(path).map_err(scene_err)?;
    if let Some(lambda) = spec.lambda {
        nbv::cost::validate_lambda(lambda).map_err(|e| EvalError::Spec {
            field: "lambda",
            message: e.to_string(),
        })?;
        scene.lambda = lambda;
    }
    let problem = scene.to_problem().map_err(scene_err)?;
    let information = problem
        .information_problem(Parallelism::Serial)
        .map_err(|e| scene_err(scene.explain(e)))?;
    let loop_scene = scene.to_loop_scene().map_err(scene_err)?;
    let scorer = loop_scene.scorer().map_err(|source| EvalError::Loop {
        path: path.to_owned(),
        policy: "all",
        source: Box::new(source),
    })?;
    let context = SceneContext {
        path,
        label,
        spec,
        scene_index,
        seed: scene_seed(spec.seed, scene_index),
        information: &information,
        loop_scene: &loop_scene,
        scorer: &scorer,
        candidate_ids: scene.candidates.iter().map(|c| c.id.clone()).collect(),
    };
    context.evaluate()
}

/// Runs every scene of `suite` on `threads` worker threads (1: on the calling thread) and
/// collects the records in suite order. The records are identical for every thread count,
/// except their `seconds`.
///
/// A scene that fails is reported in [`SuiteResult::failures`] with its path and error;
/// the others run on.
///
/// Errors: `threads` = 0, or a pool that cannot be built.
///
/// ```
/// use nbv_eval::{EvalSpec, Policy, Suite, SuiteScene, run_suite};
/// let demo = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/scenes/demo.json");
/// let scene = |label: &str, path: &str| SuiteScene { label: label.into(), path: path.into() };
/// let suite = Suite {
///     name: "doc".into(),
///     scenes: vec![scene("demo", demo), scene("missing", "/no/such/scene.json")],
///     spec: EvalSpec { policies: vec![Policy::Ring, Policy::Random], ..EvalSpec::new(2)? },
/// };
/// let one = run_suite(&suite, 1)?;
/// let two = run_suite(&suite, 2)?;
/// assert_eq!(one.records.len(), 2);
/// assert_eq!(one.failures.len(), 1);
/// assert_eq!(one.failures[0].scene, "missing");
/// for (a, b) in one.records.iter().zip(&two.records) {
///     assert_eq!((&a.selected, a.total_gain, a.views_to_stop), (&b.selected, b.total_gain, b.views_to_stop));
/// }
/// # Ok::<(), nbv_eval::EvalError>(())
/// ```
pub fn run_suite(suite: &Suite, threads: usize) -> Result<SuiteResult, EvalError> {
    run_suite_with_progress(suite, threads, &|_| {})
}

/// [`run_suite`], calling `on_scene(done)` after each scene finishes (in any order when
/// `threads` > 1; `done` counts the scenes finished so far).
///
/// ```
/// use std::sync::atomic::{AtomicUsize, Ordering};
/// use nbv_eval::{EvalSpec, Policy, Suite, SuiteScene, run_suite_with_progress};
/// let demo = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/scenes/demo.json");
/// let suite = Suite {
///     name: "doc".into(),
///     scenes: vec![SuiteScene { label: "demo".into(), path: demo.into() }],
///     spec: EvalSpec { policies: vec![Policy::Ring], ..EvalSpec::new(1)? },
/// };
/// let last = AtomicUsize::new(0);
/// let result = run_suite_with_progress(&suite, 1, &|done| last.store(done, Ordering::Relaxed))?;
/// assert_eq!(last.load(Ordering::Relaxed), 1);
/// assert_eq!(result.records[0].selected.len(), 1);
/// # Ok::<(), nbv_eval::EvalError>(())
/// ```
pub fn run_suite_with_progress(
    suite: &Suite,
    threads: usize,
    on_scene: &(dyn Fn(usize) + Sync),
) -> Result<SuiteResult, EvalError> {
    if threads == 0 {
        return Err(EvalError::ZeroThreads);
    }
    let done = std::sync::atomic::AtomicUsize::new(0);
    let one = |(index, s): (usize, &crate::SuiteScene)| {
        let out = evaluate_scene(&s.path, &s.label, &suite.spec, index);
        let finished = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        on_scene(finished);
        out
    };
    let outcomes: Vec<Result<SceneEvaluation, EvalError>> = if threads == 1 {
        suite.scenes.iter().enumerate().map(one).collect()
    } else {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| EvalError::ThreadPool {
                threads,
                message: e.to_string(),
            })?;
        pool.install(|| suite.scenes.par_iter().enumerate().map(one).collect())
    };
    let mut result = SuiteResult::default();
    for ((index, s), outcome) in suite.scenes.iter().enumerate().zip(outcomes) {
        match outcome {
            Ok(evaluation) => {
                result.records.extend(evaluation.records);
                result.not_computed.extend(evaluation.not_computed);
            }
            Err(error) => result.failures.push(SceneFailure {
                scene: s.label.clone(),
                scene_index: index,
                path: s.path.clone(),
                error,
            }),
        }
    }
    Ok(result)
}

/// One scene, prepared once for every policy.
struct SceneContext<'a> {
    path: &'a Path,
    label: &'a str,
    spec: &'a EvalSpec,
    scene_index: usize,
    seed: u64,
    information: &'a InformationProblem,
    loop_scene: &'a LoopScene,
    scorer: &'a ViewScorer,
    candidate_ids: Vec<String>,
}

/// A policy's set: candidate indices in pick order, and the loop's order after them.
struct Picks {
    set: Vec<usize>,
    continuation: Continuation,
}

/// What the loop takes once a policy's own picks are used up.
enum Continuation {
    /// The one scorer's gain − λ·cost, re-planned after each update.
    Score,
    /// Uniformly random available views (seeded per trial).
    Random,
    /// These candidates in this order, then stop.
    Sequence(Vec<usize>),
}

impl SceneContext<'_> {
    fn selection_err(&self, policy: Policy) -> impl Fn(nbv::NbvError) -> EvalError + '_ {
        move |source| EvalError::Selection {
            path: self.path.to_owned(),
            policy: policy.name(),
            source: Box::new(source),
        }
    }

    fn evaluate(&self) -> Result<SceneEvaluation, EvalError> {
        let n = self.information.len();
        let k = self.spec.k.min(n);
        let select = |algorithm| {
            self.information.select(
                &SelectOptions::new(k)
                    .with_algorithm(algorithm)
                    .with_parallelism(Parallelism::Serial),
            )
        };
        // Greedy and distorted greedy run for every scene (the certificate takes both);
        // their time counts in their own records.
        let started = Instant::now();
        let greedy =
            select(SelectionAlgorithm::Greedy).map_err(self.selection_err(Policy::Greedy))?;
        let greedy_time = started.elapsed();
        let started = Instant::now();
        let distorted = select(SelectionAlgorithm::DistortedGreedy)
            .map_err(self.selection_err(Policy::Distorted))?;
        let distorted_time = started.elapsed();
        let upper_bound = greedy
            .gain_upper_bound_nats
            .min(distorted.gain_upper_bound_nats);

        let mut out = SceneEvaluation::default();
        let started = Instant::now();
        let oracle = if self.spec.policies.contains(&Policy::Oracle) {
            match binomial_at_most(n, k, self.spec.oracle_max_sets) {
                Some(_) => Some(
                    exhaustive(self.information, k).map_err(self.selection_err(Policy::Oracle))?,
                ),
                None => {
                    out.not_computed.push(NotComputed {
                        scene: self.label.to_owned(),
                        scene_index: self.scene_index,
                        policy: Policy::Oracle,
                        reason: format!(
                            "C({n}, {k}) sets exceed the limit of {}",
                            self.spec.oracle_max_sets
                        ),
                    });
                    None
                }
            }
        } else {
            None
        };

        let oracle_time = started.elapsed();

        for &policy in &self.spec.policies {
            // The selections computed above for every policy count in their own records.
            let before = match policy {
                Policy::Greedy => greedy_time,
                Policy::Distorted => distorted_time,
                Policy::Oracle => oracle_time,
                _ => std::time::Duration::ZERO,
            };
            let started = Instant::now();
            let picks = match policy {
                Policy::Greedy => Picks {
                    set: greedy.picks.iter().map(|p| p.index).collect(),
                    continuation: Continuation::Score,
                },
                Policy::Lazy => {
                    let lazy = select(SelectionAlgorithm::LazyGreedy)
                        .map_err(self.selection_err(policy))?;
                    Picks {
                        set: lazy.picks.iter().map(|p| p.index).collect(),
                        continuation: Continuation::Score,
                    }
                }
                Policy::Distorted => Picks {
                    set: distorted.picks.iter().map(|p| p.index).collect(),
                    continuation: Continuation::Score,
                },
                Policy::Random => Picks {
                    set: self.random_set(k),
                    continuation: Continuation::Random,
                },
                Policy::Ring => self.ring(k),
                Policy::Oracle => match &oracle {
                    Some(o) => Picks {
                        set: o.best_score_set.clone(),
                        continuation: Continuation::Score,
                    },
                    None => continue,
                },
            };
            out.records.push(self.record(
                policy,
                &picks,
                upper_bound,
                oracle.as_ref(),
                (started, before),
            )?);
        }
        Ok(out)
    }

    /// k distinct candidates, uniformly (a partial Fisher–Yates shuffle).
    fn random_set(&self, k: usize) -> Vec<usize> {
        let mut rng = StdRng::seed_from_u64(derive_seed(self.seed, 0, STREAM_RANDOM_SET));
        let mut order: Vec<usize> = (0..self.information.len()).collect();
        for i in 0..k {
            let left = (order.len() - i) as u64;
            let j = i + ((u128::from(rng.next_u64()) * u128::from(left)) >> 64) as usize;
            order.swap(i, j);
        }
        order.truncate(k);
        order
    }

    /// The sweep (azimuth, then elevation, then id, about the prior mean) and k of its
    /// views evenly spaced along it; the loop then takes the rest of the sweep in order.
    fn ring(&self, k: usize) -> Picks {
        let centre = self.loop_scene.prior.mean().translation();
        let key = |i: usize| {
            let d = self.loop_scene.candidates[i].t_world_camera.translation() - centre;
            let azimuth_rad = d.y.atan2(d.x).rem_euclid(std::f64::consts::TAU);
            let elevation_rad = d.z.atan2(d.x.hypot(d.y));
            (azimuth_rad, elevation_rad)
        };
        let n = self.information.len();
        let mut sweep: Vec<usize> = (0..n).collect();
        sweep.sort_by(|&a, &b| {
            let (ka, kb) = (key(a), key(b));
            ka.0.total_cmp(&kb.0)
                .then(ka.1.total_cmp(&kb.1))
                .then_with(|| self.candidate_ids[a].cmp(&self.candidate_ids[b]))
        });
        let set: Vec<usize> = (0..k).map(|j| sweep[j * n / k.max(1)]).collect();
        let rest = sweep.into_iter().filter(|v| !set.contains(v)).collect();
        Picks {
            set,
            continuation: Continuation::Sequence(rest),
        }
    }

    fn record(
        &self,
        policy: Policy,
        picks: &Picks,
        upper_bound: f64,
        oracle: Option<&Oracle>,
        (started, before): (Instant, std::time::Duration),
    ) -> Result<EvalRecord, EvalError> {
        let info = self.information;
        let err = self.selection_err(policy);
        let gain_by_k = (1..=picks.set.len())
            .map(|j| info.set_gain_nats(&picks.set[..j]))
            .collect::<Result<Vec<f64>, _>>()
            .map_err(&err)?;
        let total_gain = gain_by_k.last().copied().unwrap_or(0.0);
        let total_cost = info.set_cost(&picks.set).map_err(&err)?;
        let logs = self.run_loop(policy, picks)?;
        let summary = summarise(&logs);
        let optimum = oracle.map(|o| o.best_gain);
        Ok(EvalRecord {
            scene: self.label.to_owned(),
            scene_index: self.scene_index,
            policy,
            k: self.spec.k,
            candidate_count: info.len(),
            selected: picks
                .set
                .iter()
                .map(|&v| self.candidate_ids[v].clone())
                .collect(),
            gain_by_k,
            total_gain,
            total_cost,
            total_score: total_gain - info.lambda() * total_cost,
            upper_bound,
            ratio_to_bound: (upper_bound > 0.0).then(|| total_gain / upper_bound),
            optimum,
            optimum_score: oracle.map(|o| o.best_score),
            ratio_to_optimum: optimum.filter(|o| *o > 0.0).map(|o| total_gain / o),
            trials: logs.len(),
            views_to_stop: summary.views.mean,
            stop_reasons: summary.stop_reasons,
            final_translation_error: summary.final_translation_error_m.mean,
            final_rotation_error: summary.final_rotation_error_rad.mean,
            mean_nees: summary.final_nees.mean,
            seconds: (started.elapsed() + before).as_secs_f64(),
        })
    }

    /// `spec.trials` loop runs; trial t's truth and noise are the same for every policy.
    fn run_loop(&self, policy: Policy, picks: &Picks) -> Result<Vec<LoopLog>, EvalError> {
        let scene = self.loop_scene;
        let active = ActiveLoop {
            update: UpdateSettings::new(scene.sigma_px),
            allow_repeats: false,
            max_steps: self.spec.max_steps,
            t_world_camera_start: scene.t_world_camera_start,
            ..ActiveLoop::new(self.scorer)
        };
        (0..self.spec.trials)
            .map(|trial| {
                let truth =
                    trial_truth(&scene.prior, &TruthSpec::SampleFromPrior, self.seed, trial);
                let mut sensor = SimulatedSensor::new(
                    &scene.camera,
                    &scene.points,
                    truth,
                    scene.sigma_px,
                    derive_seed(self.seed, trial as u64, STREAM_NOISE),
                )
                // What the scene hides (a mesh, a table) is not measured either.
                .with_occlusion(scene.occlusion.clone());
                let mut then: Box<dyn SelectionPolicy> = match &picks.continuation {
                    Continuation::Score => Box::new(GainMinusCost {
                        lambda: self.information.lambda(),
                    }),
                    Continuation::Random => Box::new(RandomViews::new(derive_seed(
                        self.seed,
                        trial as u64,
                        STREAM_RANDOM_LOOP,
                    ))),
                    Continuation::Sequence(rest) => Box::new(Sequence {
                        order: rest.clone(),
                        next: 0,
                    }),
                };
                let mut plan = PlanThen {
                    plan: Sequence {
                        order: picks.set.clone(),
                        next: 0,
                    },
                    then: then.as_mut(),
                };
                active
                    .run(&scene.prior, &mut plan, &self.spec.stop, &mut sensor)
                    .map_err(|source| EvalError::Loop {
                        path: self.path.to_owned(),
                        policy: policy.name(),
                        source: Box::new(source),
                    })
            })
            .collect()
    }
}

/// Candidates by index in a fixed order, skipping those no longer available.
struct Sequence {
    order: Vec<usize>,
    next: usize,
}

impl SelectionPolicy for Sequence {
    fn name(&self) -> String {
        "sequence".into()
    }

    fn choose(&mut self, _: &ViewScorer, scores: &[ViewScore]) -> Option<usize> {
        while let Some(&candidate) = self.order.get(self.next) {
            self.next += 1;
            if let Some(pos) = scores.iter().position(|s| s.candidate == candidate) {
                return Some(pos);
            }
        }
        None
    }
}

/// A policy's own picks first, then its continuation.
struct PlanThen<'a> {
    plan: Sequence,
    then: &'a mut dyn SelectionPolicy,
}

impl SelectionPolicy for PlanThen<'_> {
    fn name(&self) -> String {
        format!("plan_then_{}", self.then.name())
    }

    fn choose(&mut self, scorer: &ViewScorer, scores: &[ViewScore]) -> Option<usize> {
        self.plan
            .choose(scorer, scores)
            .or_else(|| self.then.choose(scorer, scores))
    }
}

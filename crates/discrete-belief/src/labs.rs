//! The lesson's labs as ready-made problems: the 1-D view-selection lab,
//! tactile boundary search, and vision + touch. The runnable examples in
//! `examples/` and the integration tests build on these, so what the
//! examples print is what the tests check.

use std::f64::consts::PI;

use crate::belief::DiscreteBelief;
use crate::error::{DiscreteBeliefError, Result};
use crate::grid::{cell_centres, interior_edges, periodic_grid, product_grid_2d};
use crate::model::{
    FeatureVisibleModel, JointAction, Projected, TactileLogisticModel, TactileStepModel,
};
use crate::select::{Candidate, MyopicPlanner, Scored};
use crate::table::LikelihoodTable;
use crate::tactile::median_probe;

/// The lesson's number of angle cells.
pub const LESSON_NUM_THETA: usize = 360;
/// The lesson's number of candidate views.
pub const LESSON_NUM_VIEWS: usize = 12;
/// The lesson's view-model sharpness $\kappa$.
pub const LESSON_KAPPA: f64 = 4.0;
/// The lesson's simulated true angle $\theta$ (rad).
pub const LESSON_THETA_TRUE_RAD: f64 = 0.7;

/// The 1-D view-selection lab: $\theta$ on a periodic grid over
/// $[-\pi, \pi)$ (no endpoint), views on the same kind of grid, the
/// feature-visible model, zero costs.
///
/// ```
/// use discrete_belief::labs::ViewLab;
/// let lab = ViewLab::lesson()?;
/// assert_eq!(lab.theta().len(), 360);
/// assert_eq!(lab.views().len(), 12);
/// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
/// ```
#[derive(Debug, Clone)]
pub struct ViewLab {
    theta: Vec<f64>,
    views: Vec<f64>,
    model: FeatureVisibleModel,
    planner: MyopicPlanner<f64>,
}

impl ViewLab {
    /// The lab with the lesson's sizes: 360 cells, 12 views, $\kappa = 4$.
    ///
    /// ```
    /// use discrete_belief::labs::ViewLab;
    /// assert_eq!(ViewLab::lesson()?.model().kappa(), 4.0);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn lesson() -> Result<Self> {
        Self::try_new(LESSON_NUM_THETA, LESSON_NUM_VIEWS, LESSON_KAPPA)
    }

    /// The lab with `num_theta` cells, `num_views` views and sharpness `kappa`.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use discrete_belief::labs::ViewLab;
    /// let lab = ViewLab::try_new(8, 4, 2.0)?;
    /// assert_relative_eq!(lab.views()[1], -std::f64::consts::FRAC_PI_2, epsilon = 1e-15);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn try_new(num_theta: usize, num_views: usize, kappa: f64) -> Result<Self> {
        let theta = periodic_grid(-PI, PI, num_theta)?;
        let views = periodic_grid(-PI, PI, num_views)?;
        let model = FeatureVisibleModel::try_new(kappa)?;
        let candidates = views
            .iter()
            .map(|&a| Candidate::try_from_model(&model, &theta, a, 0.0))
            .collect::<Result<Vec<_>>>()?;
        let planner = MyopicPlanner::try_new(candidates, 0.0)?;
        Ok(Self {
            theta,
            views,
            model,
            planner,
        })
    }

    /// The state grid $\theta_i$ (rad).
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use discrete_belief::labs::ViewLab;
    /// assert_relative_eq!(ViewLab::lesson()?.theta()[0], -std::f64::consts::PI);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn theta(&self) -> &[f64] {
        &self.theta
    }

    /// The candidate view angles (rad).
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use discrete_belief::labs::ViewLab;
    /// assert_relative_eq!(ViewLab::lesson()?.views()[6], 0.0, epsilon = 1e-15);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn views(&self) -> &[f64] {
        &self.views
    }

    /// The observation model.
    ///
    /// ```
    /// use discrete_belief::labs::ViewLab;
    /// assert_eq!(ViewLab::try_new(4, 2, 3.0)?.model().kappa(), 3.0);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn model(&self) -> &FeatureVisibleModel {
        &self.model
    }

    /// The planner over the views (λ = 0, as in the lesson).
    ///
    /// ```
    /// use discrete_belief::labs::ViewLab;
    /// assert_eq!(ViewLab::lesson()?.planner().candidates().len(), 12);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn planner(&self) -> &MyopicPlanner<f64> {
        &self.planner
    }
}

/// Which tactile sensor the boundary search uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TactileNoise {
    /// $z = \mathbf{1}\lbrace s < s^\star \rbrace$.
    Noiseless,
    /// $p(z = 1) = \sigma(\alpha (s^\star - s))$ with this $\alpha$ (1/m).
    Logistic {
        /// Slope $\alpha$.
        alpha: f64,
    },
}

/// Tactile boundary search on $[0, 1]$: boundary states at the centres of
/// `cells` equal cells, probes on the interior cell edges, zero costs.
///
/// ```
/// use discrete_belief::labs::{TactileLab, TactileNoise};
/// let lab = TactileLab::try_new(16, TactileNoise::Noiseless)?;
/// assert_eq!(lab.states().len(), 16);
/// assert_eq!(lab.probes().len(), 15);
/// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
/// ```
#[derive(Debug, Clone)]
pub struct TactileLab {
    states: Vec<f64>,
    probes: Vec<f64>,
    noise: TactileNoise,
    planner: MyopicPlanner<f64>,
}

impl TactileLab {
    /// Build the lab. Errors for zero or one cell (no probe positions) and
    /// for a non-finite $\alpha$.
    ///
    /// ```
    /// use discrete_belief::labs::{TactileLab, TactileNoise};
    /// assert!(TactileLab::try_new(1, TactileNoise::Noiseless).is_err());
    /// assert!(TactileLab::try_new(8, TactileNoise::Logistic { alpha: f64::NAN }).is_err());
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn try_new(cells: usize, noise: TactileNoise) -> Result<Self> {
        let states = cell_centres(0.0, 1.0, cells)?;
        let probes = interior_edges(0.0, 1.0, cells)?;
        let candidates = match noise {
            TactileNoise::Noiseless => probes
                .iter()
                .map(|&s| Candidate::try_from_model(&TactileStepModel, &states, s, 0.0))
                .collect::<Result<Vec<_>>>()?,
            TactileNoise::Logistic { alpha } => {
                let m = TactileLogisticModel::try_new(alpha)?;
                probes
                    .iter()
                    .map(|&s| Candidate::try_from_model(&m, &states, s, 0.0))
                    .collect::<Result<Vec<_>>>()?
            }
        };
        let planner = MyopicPlanner::try_new(candidates, 0.0)?;
        Ok(Self {
            states,
            probes,
            noise,
            planner,
        })
    }

    /// Boundary positions of the states (m).
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use discrete_belief::labs::{TactileLab, TactileNoise};
    /// assert_relative_eq!(TactileLab::try_new(4, TactileNoise::Noiseless)?.states()[0], 0.125);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn states(&self) -> &[f64] {
        &self.states
    }

    /// Probe positions (m).
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use discrete_belief::labs::{TactileLab, TactileNoise};
    /// assert_relative_eq!(TactileLab::try_new(4, TactileNoise::Noiseless)?.probes()[0], 0.25);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn probes(&self) -> &[f64] {
        &self.probes
    }

    /// The sensor.
    ///
    /// ```
    /// use discrete_belief::labs::{TactileLab, TactileNoise};
    /// let lab = TactileLab::try_new(4, TactileNoise::Noiseless)?;
    /// assert_eq!(lab.noise(), TactileNoise::Noiseless);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn noise(&self) -> TactileNoise {
        self.noise
    }

    /// The planner over all probes (λ = 0).
    ///
    /// ```
    /// use discrete_belief::labs::{TactileLab, TactileNoise};
    /// assert_eq!(TactileLab::try_new(4, TactileNoise::Noiseless)?.planner().candidates().len(), 3);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn planner(&self) -> &MyopicPlanner<f64> {
        &self.planner
    }

    /// The posterior-median probe for `belief` and its score.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use discrete_belief::DiscreteBelief;
    /// use discrete_belief::labs::{TactileLab, TactileNoise};
    /// let lab = TactileLab::try_new(8, TactileNoise::Noiseless)?;
    /// let s = lab.median(&DiscreteBelief::uniform(8)?)?;
    /// assert_eq!(s.index, 3);
    /// assert_relative_eq!(s.gain_nats, 2f64.ln(), epsilon = 1e-15);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn median(&self, belief: &DiscreteBelief) -> Result<Scored> {
        let index = median_probe(belief, &self.states, &self.probes)?;
        let all = self.planner.score_all(belief)?;
        Ok(all[index])
    }

    /// The greedy (most informative) probe for `belief`.
    ///
    /// ```
    /// use discrete_belief::DiscreteBelief;
    /// use discrete_belief::labs::{TactileLab, TactileNoise};
    /// let lab = TactileLab::try_new(8, TactileNoise::Noiseless)?;
    /// assert_eq!(lab.greedy(&DiscreteBelief::uniform(8)?)?.index, 3);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn greedy(&self, belief: &DiscreteBelief) -> Result<Scored> {
        self.planner.select(belief)
    }
}

/// Settings of the vision + touch lab.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VisionTouchConfig {
    /// Cells of the object angle $\theta$ on $[-\pi, \pi)$.
    pub num_theta: usize,
    /// Cells of the edge position $s^\star$ on $[0, 1]$.
    pub num_s: usize,
    /// Candidate camera views on $[-\pi, \pi)$.
    pub num_views: usize,
    /// Camera sharpness $\kappa$.
    pub kappa: f64,
    /// Finger slope $\alpha$ (1/m).
    pub alpha: f64,
    /// Cost of moving the camera to a view (s).
    pub look_cost_s: f64,
    /// Cost of one exploratory touch (s).
    pub touch_cost_s: f64,
    /// Cost weight λ (nats per second).
    pub lambda: f64,
}

impl Default for VisionTouchConfig {
    /// 36 angle cells × 32 edge cells, 12 views, $\kappa = 4$, $\alpha = 60$,
    /// a look costs 1 s, a touch 2 s, λ = 0.05 nats/s.
    fn default() -> Self {
        Self {
            num_theta: 36,
            num_s: 32,
            num_views: 12,
            kappa: LESSON_KAPPA,
            alpha: 60.0,
            look_cost_s: 1.0,
            touch_cost_s: 2.0,
            lambda: 0.05,
        }
    }
}

/// Vision + touch over the joint state $x = (\theta, s^\star)$: the camera
/// sees the object angle $\theta$ through [`FeatureVisibleModel`], the finger
/// feels the edge position $s^\star$ through [`TactileLogisticModel`], and
/// the candidates are every `Look(view)`, every `Touch(probe)` and every
/// `LookAndTouch(view, probe)`, the last with the factorised joint
/// likelihood ([`LikelihoodTable::try_product`]) and the summed cost.
///
/// States are row-major over (θ, s): index $i \cdot n_s + j$.
///
/// ```
/// use discrete_belief::labs::{VisionTouchConfig, VisionTouchLab};
/// let lab = VisionTouchLab::try_new(VisionTouchConfig::default())?;
/// assert_eq!(lab.states().len(), 36 * 32);
/// assert_eq!(lab.planner().candidates().len(), 12 + 31 + 12 * 31);
/// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
/// ```
#[derive(Debug, Clone)]
pub struct VisionTouchLab {
    config: VisionTouchConfig,
    theta: Vec<f64>,
    s: Vec<f64>,
    states: Vec<[f64; 2]>,
    planner: MyopicPlanner<JointAction<f64, f64>>,
}

impl VisionTouchLab {
    /// Build the lab. Errors for empty grids, fewer than two edge cells, or
    /// invalid model parameters and costs.
    ///
    /// ```
    /// use discrete_belief::labs::{VisionTouchConfig, VisionTouchLab};
    /// let bad = VisionTouchConfig { touch_cost_s: -1.0, ..VisionTouchConfig::default() };
    /// assert!(VisionTouchLab::try_new(bad).is_err());
    /// ```
    pub fn try_new(config: VisionTouchConfig) -> Result<Self> {
        let theta = periodic_grid(-PI, PI, config.num_theta)?;
        let s = cell_centres(0.0, 1.0, config.num_s)?;
        let views = periodic_grid(-PI, PI, config.num_views)?;
        let probes = interior_edges(0.0, 1.0, config.num_s)?;
        if probes.is_empty() {
            return Err(DiscreteBeliefError::InvalidParameter {
                name: "num_s",
                value: config.num_s as f64,
                requirement: "needs at least 2 cells so that there is a probe position",
            });
        }
        let states = product_grid_2d(&theta, &s);
        let camera = Projected::new(
            FeatureVisibleModel::try_new(config.kappa)?,
            |x: &[f64; 2]| x[0],
        );
        let finger = Projected::new(
            TactileLogisticModel::try_new(config.alpha)?,
            |x: &[f64; 2]| x[1],
        );
        let look_tables = views
            .iter()
            .map(|a| LikelihoodTable::try_from_model(&camera, &states, a))
            .collect::<Result<Vec<_>>>()?;
        let touch_tables = probes
            .iter()
            .map(|p| LikelihoodTable::try_from_model(&finger, &states, p))
            .collect::<Result<Vec<_>>>()?;
        let mut candidates = Vec::new();
        for (&a, t) in views.iter().zip(&look_tables) {
            candidates.push(Candidate::try_new(
                JointAction::Look(a),
                t.clone(),
                config.look_cost_s,
            )?);
        }
        for (&p, t) in probes.iter().zip(&touch_tables) {
            candidates.push(Candidate::try_new(
                JointAction::Touch(p),
                t.clone(),
                config.touch_cost_s,
            )?);
        }
        for (&a, tv) in views.iter().zip(&look_tables) {
            for (&p, tt) in probes.iter().zip(&touch_tables) {
                candidates.push(Candidate::try_new(
                    JointAction::LookAndTouch(a, p),
                    tv.try_product(tt)?,
                    config.look_cost_s + config.touch_cost_s,
                )?);
            }
        }
        let planner = MyopicPlanner::try_new(candidates, config.lambda)?;
        Ok(Self {
            config,
            theta,
            s,
            states,
            planner,
        })
    }

    /// The settings.
    ///
    /// ```
    /// use discrete_belief::labs::{VisionTouchConfig, VisionTouchLab};
    /// let lab = VisionTouchLab::try_new(VisionTouchConfig::default())?;
    /// assert_eq!(lab.config().num_s, 32);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn config(&self) -> &VisionTouchConfig {
        &self.config
    }

    /// The angle grid (rad).
    ///
    /// ```
    /// use discrete_belief::labs::{VisionTouchConfig, VisionTouchLab};
    /// assert_eq!(VisionTouchLab::try_new(VisionTouchConfig::default())?.theta().len(), 36);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn theta(&self) -> &[f64] {
        &self.theta
    }

    /// The edge-position grid (m).
    ///
    /// ```
    /// use discrete_belief::labs::{VisionTouchConfig, VisionTouchLab};
    /// assert_eq!(VisionTouchLab::try_new(VisionTouchConfig::default())?.s().len(), 32);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn s(&self) -> &[f64] {
        &self.s
    }

    /// The joint states $[\theta, s^\star]$, row-major.
    ///
    /// ```
    /// use discrete_belief::labs::{VisionTouchConfig, VisionTouchLab};
    /// let lab = VisionTouchLab::try_new(VisionTouchConfig::default())?;
    /// assert_eq!(lab.states()[33], [lab.theta()[1], lab.s()[1]]);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn states(&self) -> &[[f64; 2]] {
        &self.states
    }

    /// The planner over all joint actions.
    ///
    /// ```
    /// use discrete_belief::labs::{VisionTouchConfig, VisionTouchLab};
    /// let lab = VisionTouchLab::try_new(VisionTouchConfig::default())?;
    /// assert_eq!(lab.planner().lambda(), 0.05);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn planner(&self) -> &MyopicPlanner<JointAction<f64, f64>> {
        &self.planner
    }

    /// The product belief $b(\theta, s) = b_\theta(\theta) b_s(s)$ from
    /// (unnormalised) marginal weights.
    ///
    /// Errors as [`DiscreteBelief::try_from_weights`], and
    /// [`DiscreteBeliefError::StateCountMismatch`] for marginals of the wrong length.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use discrete_belief::labs::{VisionTouchConfig, VisionTouchLab};
    /// let lab = VisionTouchLab::try_new(VisionTouchConfig::default())?;
    /// let b = lab.try_product_belief(&vec![1.0; 36], &vec![1.0; 32])?;
    /// assert_relative_eq!(b.entropy_nats(), (36.0f64 * 32.0).ln(), epsilon = 1e-12);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn try_product_belief(
        &self,
        theta_weights: &[f64],
        s_weights: &[f64],
    ) -> Result<DiscreteBelief> {
        for (what, w, n) in [
            ("theta marginal", theta_weights, self.theta.len()),
            ("s marginal", s_weights, self.s.len()),
        ] {
            if w.len() != n {
                return Err(DiscreteBeliefError::StateCountMismatch {
                    what,
                    expected: n,
                    found: w.len(),
                });
            }
        }
        let bt = DiscreteBelief::try_from_weights(theta_weights.to_vec())?;
        let bs = DiscreteBelief::try_from_weights(s_weights.to_vec())?;
        let mut w = Vec::with_capacity(self.states.len());
        for &pt in bt.probabilities() {
            for &ps in bs.probabilities() {
                w.push(pt * ps);
            }
        }
        DiscreteBelief::try_from_weights(w)
    }
}

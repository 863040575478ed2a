//! `cl_control.Learner`: the CL learner of `cl-core` with its own seeded generator.

use arm_task::rng::BenchRng;
use cl_core::{Learner, Situation};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rand::SeedableRng;

use crate::arm::Choice;
use crate::core_api::{self, DetectorArgs};
use crate::errors::{ConfigError, LearnError, PersistError, ProblemError};
use crate::train::{self, ArmTraining, TrainSummary};

/// The CL (Categorization and Learning) learner on a problem of detectors and actions.
///
/// Build it from the detectors ``(name, features, min, max)``, the action labels and a named configuration
/// (``"paper"``, ``"recommended"``, ``"compact"`` or ``"sample_efficient"``), optionally with a mapping of configuration fields to override.
/// Its random generator (exploration and equations 1–2) is seeded with ``seed``.
///
/// >>> from cl_control import Learner
/// >>> learner = Learner([("x", 2, 0.0, 1.0)], ["low", "high"], config="recommended", seed=1)
/// >>> for t in range(400):
/// ...     x = 0.25 if t % 2 else 0.75
/// ...     a = learner.select([x])
/// ...     learner.learn([x], a, 1.0 if (a == 1) == (x > 0.5) else 0.0, [x])
/// >>> learner.greedy([0.75]), learner.greedy([0.25])
/// (1, 0)
#[pyclass(name = "Learner", module = "cl_control")]
pub struct PyLearner {
    inner: Learner,
    rng: BenchRng,
    /// The arm training episode that `train` continues, if any.
    training: Option<ArmTraining>,
}

/// The detectors `(name, features, min, max)` with each number of features bounded to the `u16` of
/// [`cl_core::Detector`] (`-1` or `65536` is refused naming the detector, not an `OverflowError` of the conversion).
fn detector_args(
    detectors: Vec<(String, Bound<'_, PyAny>, f64, f64)>,
) -> PyResult<Vec<DetectorArgs>> {
    detectors
        .into_iter()
        .enumerate()
        .map(|(i, (name, features, min, max))| {
            let field = format!("detectors[{i}] features");
            let features = crate::args::int_in(&features, &field, 0, u64::from(u16::MAX))?;
            Ok((name, features as u16, min, max))
        })
        .collect()
}

/// The seed argument `seed` (None: 0).
fn seed_arg(seed: Option<&Bound<'_, PyAny>>) -> PyResult<u64> {
    match seed.filter(|s| !s.is_none()) {
        Some(s) => crate::args::seed(s, "seed"),
        None => Ok(0),
    }
}

/// The learner's situation for the detector values `values`.
fn situation(learner: &Learner, values: &[f64]) -> PyResult<Situation> {
    learner
        .problem()
        .situation(values)
        .map_err(|e| ProblemError::new_err(e.to_string()))
}

impl PyLearner {
    /// The columns of [`PyLearner::rules_table`].
    fn rule_columns<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let detectors = self.inner.problem().detectors();
        let total = self.inner.rules_total();
        let mut table = RuleColumns::with_capacity(total, detectors.len());
        for r in self.inner.rules() {
            table.push(&r);
        }
        let d = PyDict::new(py);
        d.set_item("order", table.order)?;
        d.set_item("action", table.action)?;
        d.set_item("action_label", table.action_label)?;
        d.set_item("detectors", table.detectors)?;
        d.set_item("q", table.q)?;
        d.set_item("e2", table.e2)?;
        d.set_item("n", table.n)?;
        d.set_item("habituation", table.habituation)?;
        for (detector, column) in detectors.iter().zip(table.features) {
            d.set_item(format!("feature.{}", detector.name()), column)?;
        }
        Ok(d)
    }
}

/// The rules of a learner as columns, one entry per rule.
struct RuleColumns<'a> {
    order: Vec<u32>,
    action: Vec<usize>,
    action_label: Vec<&'a str>,
    detectors: Vec<String>,
    q: Vec<f64>,
    e2: Vec<f64>,
    n: Vec<u32>,
    habituation: Vec<f64>,
    /// `features[d][i]`: rule `i`'s feature of detector `d`, or -1.
    features: Vec<Vec<i32>>,
}

impl<'a> RuleColumns<'a> {
    fn with_capacity(rules: usize, detectors: usize) -> Self {
        Self {
            order: Vec::with_capacity(rules),
            action: Vec::with_capacity(rules),
            action_label: Vec::with_capacity(rules),
            detectors: Vec::with_capacity(rules),
            q: Vec::with_capacity(rules),
            e2: Vec::with_capacity(rules),
            n: Vec::with_capacity(rules),
            habituation: Vec::with_capacity(rules),
            features: vec![Vec::with_capacity(rules); detectors],
        }
    }

    fn push(&mut self, r: &cl_core::RuleInfo<'a>) {
        self.order.push(r.order);
        self.action.push(r.action);
        self.action_label.push(r.action_label);
        self.detectors.push(r.detectors.clone());
        self.q.push(r.estimate.q());
        self.e2.push(r.estimate.e2());
        self.n.push(r.estimate.n());
        self.habituation.push(r.habituation);
        for column in &mut self.features {
            column.push(-1);
        }
        for c in &r.conditions {
            if let Some(slot) = self.features[c.detector].last_mut() {
                *slot = i32::from(c.feature);
            }
        }
    }
}

#[pymethods]
impl PyLearner {
    /// A new learner; see the class documentation.
    #[new]
    #[pyo3(signature = (detectors, actions, config = "recommended", overrides = None, exclusive = Vec::new(), seed = None))]
    fn new(
        py: Python<'_>,
        detectors: Vec<(String, Bound<'_, PyAny>, f64, f64)>,
        actions: Vec<String>,
        config: &str,
        overrides: Option<&Bound<'_, PyDict>>,
        exclusive: Vec<(String, String)>,
        seed: Option<Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let seed = seed_arg(seed.as_ref())?;
        let overrides = match overrides {
            Some(d) => Some(
                py.import("json")?
                    .call_method1("dumps", (d,))?
                    .extract::<String>()?,
            ),
            None => None,
        };
        let config =
            core_api::config(config, overrides.as_deref()).map_err(ConfigError::new_err)?;
        let problem = core_api::problem(detector_args(detectors)?, actions, &exclusive)
            .map_err(ProblemError::new_err)?;
        let inner = core_api::new_learner(problem, config)
            .map_err(|e| ConfigError::new_err(e.to_string()))?;
        Ok(Self {
            inner,
            rng: BenchRng::seed_from_u64(seed),
            training: None,
        })
    }

    /// Reseeds the learner's generator.
    fn seed(&mut self, seed: Bound<'_, PyAny>) -> PyResult<()> {
        self.rng = BenchRng::seed_from_u64(seed_arg(Some(&seed))?);
        Ok(())
    }

    /// Trains the learner on the arm tracking task for ``iterations`` iterations of the harness's own training loop,
    /// in Rust (the learner's problem must be ``cl_control.arm_problem()``'s).
    ///
    /// As ``cl-bench train`` runs one learner: one endless episode on the training reference stream of
    /// ``reference_seed``, the arm starting at rest and never reset, each iteration a ``select``, one control
    /// period of the arm and a ``learn``, drawing from the learner's generator. Successive calls with the same
    /// ``reference_seed`` continue the same episode (``train(500)`` twice is ``train(1000)``); another
    /// ``reference_seed`` starts a new one. Returns ``(iterations, episode_iterations, mean_reward)``: this call's
    /// iterations, the episode's so far and the mean reward of this call's iterations.
    #[pyo3(signature = (iterations, reference_seed = None))]
    fn train(
        &mut self,
        py: Python<'_>,
        iterations: Bound<'_, PyAny>,
        reference_seed: Option<Bound<'_, PyAny>>,
    ) -> PyResult<TrainSummary> {
        let iterations =
            crate::args::int_in(&iterations, "iterations", 0, crate::args::MAX_ITERATIONS)?;
        let reference_seed = match reference_seed.filter(|s| !s.is_none()) {
            Some(s) => crate::args::seed(&s, "reference_seed")?,
            None => 0,
        };
        train::train(
            py,
            &mut self.inner,
            &mut self.rng,
            &mut self.training,
            iterations,
            reference_seed,
        )
    }

    /// The greedy policy evaluated by the harness's evaluation loop on one reference of the arm task, in Rust:
    /// ``reference`` as in ``cl_control.evaluate_pid`` (``None`` or ``"figure2"``, a seed, ``"tuning"`` or
    /// ``"test"`` with ``index``), cut to ``steps`` periods when given. Returns a ``PidResult``
    /// ``(mse, mean_reward, max_abs_error, trace)``.
    #[pyo3(signature = (reference = None, steps = None, index = None))]
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        reference: Option<Bound<'py, PyAny>>,
        steps: Option<Bound<'py, PyAny>>,
        index: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let native = py
            .import("cl_control.references")?
            .call_method1("native_reference", (reference, index))?;
        let steps = crate::args::steps(steps.as_ref(), "steps")?;
        let summary = train::evaluate(&self.inner, Choice::from_arg(Some(&native))?, steps)?;
        py.import("cl_control.pid")?
            .getattr("PidResult")?
            .call1(summary)
    }

    /// The MSE of the greedy policy on every reference of the held-out set ``"tuning"`` or ``"test"``, in seed
    /// order, in one call: the report's ``sets[].mse`` of a run.
    fn evaluate_set(&self, set: &str) -> PyResult<Vec<f64>> {
        train::evaluate_set(&self.inner, set)
    }

    /// The action chosen in learning mode (exploration included) for the detector values.
    fn select(&mut self, values: Vec<f64>) -> PyResult<usize> {
        let s = situation(&self.inner, &values)?;
        self.inner
            .select(&s, &mut self.rng)
            .map_err(|e| LearnError::new_err(e.to_string()))
    }

    /// The greedy (evaluation-mode) action for the detector values.
    fn greedy(&self, values: Vec<f64>) -> PyResult<usize> {
        let s = situation(&self.inner, &values)?;
        self.inner
            .greedy(&s)
            .map_err(|e| LearnError::new_err(e.to_string()))
    }

    /// Learns from one transition: the values before, the action taken, the reward and the values after.
    fn learn(
        &mut self,
        values: Vec<f64>,
        action: Bound<'_, PyAny>,
        reward: f64,
        next: Vec<f64>,
    ) -> PyResult<()> {
        // Bounded here, so that `-1` or `2**64` is refused as `cl-core` refuses `5` (not an `OverflowError`).
        let n = self.inner.problem().actions().len();
        let action = match crate::args::int_in(&action, "action", 0, n.saturating_sub(1) as u64) {
            Ok(a) => a as usize,
            Err(e) if e.is_instance_of::<ConfigError>(action.py()) => {
                return Err(LearnError::new_err(format!(
                    "action index {} is out of range: the problem has {n} actions",
                    action.repr()?
                )));
            }
            Err(e) => return Err(e),
        };
        let s = situation(&self.inner, &values)?;
        let n = situation(&self.inner, &next)?;
        self.inner
            .learn(&s, action, reward, &n, &mut self.rng)
            .map_err(|e| LearnError::new_err(e.to_string()))
    }

    /// The number of rules.
    fn rules_total(&self) -> usize {
        self.inner.rules_total()
    }

    /// The rule census (the paper's Table 2): ``{"total", "by_detectors", "by_order"}``.
    fn census<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = self.inner.census();
        let d = PyDict::new(py);
        d.set_item("total", c.total)?;
        d.set_item("by_detectors", c.by_detectors)?;
        d.set_item("by_order", c.by_order)?;
        Ok(d)
    }

    /// The event counters since creation, as a dict.
    fn counters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let json = serde_json::to_string(&self.inner.counters()).unwrap_or_default();
        py.import("json")?.call_method1("loads", (json,))
    }

    /// The configuration, as a dict of its fields.
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?
            .call_method1("loads", (core_api::config_json(self.inner.config()),))
    }

    /// Every rule as a dict: ``conditions`` (list of ``(detector, feature)``), ``detectors``, ``order``,
    /// ``action``, ``action_label``, ``q``, ``e2``, ``n``.
    fn rules<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for r in self.inner.rules() {
            let d = PyDict::new(py);
            let conditions: Vec<(String, u16)> = r
                .conditions
                .iter()
                .map(|c| (c.detector_name.to_owned(), c.feature))
                .collect();
            d.set_item("conditions", conditions)?;
            d.set_item("detectors", &r.detectors)?;
            d.set_item("order", r.order)?;
            d.set_item("action", r.action)?;
            d.set_item("action_label", r.action_label)?;
            d.set_item("q", r.estimate.q())?;
            d.set_item("e2", r.estimate.e2())?;
            d.set_item("n", r.estimate.n())?;
            list.append(d)?;
        }
        Ok(list)
    }

    /// Every rule as one row of a table of columns, in the order of ``rules``: a dict of equal-length lists
    /// ``order``, ``action``, ``action_label``, ``detectors``, ``q``, ``e2``, ``n``, ``habituation`` and, for each
    /// detector ``d`` of the problem, ``feature.d`` (the rule's feature of ``d``, or -1 when it has no condition on
    /// ``d``). With ``structured=True``, a NumPy structured array of the same columns (NumPy must be importable).
    #[pyo3(signature = (structured = false))]
    fn rules_table<'py>(&self, py: Python<'py>, structured: bool) -> PyResult<Bound<'py, PyAny>> {
        let columns = self.rule_columns(py)?;
        if structured {
            py.import("cl_control.rules")?
                .call_method1("structured", (columns,))
        } else {
            Ok(columns.into_any())
        }
    }

    /// The learner in the versioned rule-file format (JSON text).
    fn to_json(&self) -> PyResult<String> {
        core_api::to_json(&self.inner).map_err(|e| PersistError::new_err(e.to_string()))
    }

    /// A learner read from rule-file text, with its generator seeded with ``seed`` (the file holds no generator).
    #[staticmethod]
    #[pyo3(signature = (text, seed = None))]
    fn from_json(text: &str, seed: Option<Bound<'_, PyAny>>) -> PyResult<Self> {
        let seed = seed_arg(seed.as_ref())?;
        let inner = core_api::from_json(text).map_err(|e| PersistError::new_err(e.to_string()))?;
        Ok(Self {
            inner,
            rng: BenchRng::seed_from_u64(seed),
            training: None,
        })
    }

    /// Writes the rule file to ``path`` atomically (a complete file or none); the directory must exist.
    fn save(&self, path: std::path::PathBuf) -> PyResult<()> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty())
            && !dir.is_dir()
        {
            return Err(PersistError::new_err(format!(
                "cannot save the rule file {}: the directory {} does not exist",
                path.display(),
                dir.display()
            )));
        }
        let text = self.to_json()?;
        arm_task::write_atomic(&path, text.as_bytes()).map_err(crate::errors::bench)
    }

    /// Reads a rule file written by ``save``, with the generator seeded with ``seed``.
    #[staticmethod]
    #[pyo3(signature = (path, seed = None))]
    fn load(path: std::path::PathBuf, seed: Option<Bound<'_, PyAny>>) -> PyResult<Self> {
        let text = arm_task::read_text(&path).map_err(crate::errors::bench)?;
        let seed = seed_arg(seed.as_ref())?;
        let inner = core_api::from_json(&text)
            .map_err(|e| PersistError::new_err(format!("{}: {}", path.display(), e)))?;
        Ok(Self {
            inner,
            rng: BenchRng::seed_from_u64(seed),
            training: None,
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Learner({} detectors, {} actions, {} rules)",
            self.inner.problem().detectors().len(),
            self.inner.problem().num_actions(),
            self.inner.rules_total()
        )
    }
}

//! The paper's own results for its brake (§5, Table 3, Figs. 2, 17–20), set
//! beside ours in the study report. Their model is not ours (see
//! docs/fe-model.md), so these are a pattern to compare with, not a target.

/// A Hopf point of the paper's Fig. 2: μ and frequency \[Hz\].
pub const HOPF: [(f64, f64); 2] = [(0.26, 1514.0), (0.28, 920.0)];

/// Table 3: μ and the fundamentals f₁, f₂ \[Hz\] (f₂ absent in case 3).
pub const TABLE3: [(f64, f64, Option<f64>); 3] = [
    (0.29, 896.9, Some(1497.1)),
    (0.35, 903.8, Some(1495.4)),
    (0.4, 898.3, None),
];

/// μ where the response turns from two modes to one (Figs. 17–18, §5.2).
pub const TRANSITION_MU: f64 = 0.36;

/// GCHBM and time-integration CPU time of the first case \[s\] (§5.3: "about
/// 3 h 20 min, whereas time integration needs about 10 h").
pub const GCHBM_TIME_S: f64 = 3.0 * 3600.0 + 20.0 * 60.0;
pub const TIME_INTEGRATION_S: f64 = 10.0 * 3600.0;

/// A continuation step from the previous solution \[s\] (§5.3: "less than 20 min").
pub const CONTINUATION_STEP_S: f64 = 20.0 * 60.0;

/// GCHBM iterations of the first case (Fig. 20).
pub const ITERATIONS: usize = 35;

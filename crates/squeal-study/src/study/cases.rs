//! The three study cases, chosen like the paper's Table 3: one just past the
//! second Hopf point with two modes in the response, one further on, one where
//! only one mode survives.

use serde::Serialize;

/// What the μ sweep found at one grid point (only what the choice needs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepPoint {
    pub mu: f64,
    /// Number of fundamentals of the steady state (0: the equilibrium is stable).
    pub p: usize,
    /// The GCHBM solved this point.
    pub solved: bool,
}

/// The chosen friction coefficients and why each was chosen.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct CaseChoice {
    pub mu: [f64; 3],
    pub reasons: [String; 3],
    /// μ where the number of fundamentals of the steady state changes along the
    /// sweep: (μ before, μ after, p before, p after).
    pub transitions: Vec<(f64, f64, usize, usize)>,
}

impl CaseChoice {
    /// The first transition from two modes or more to one: (μ before, μ
    /// after, p before, p after).
    pub fn drop_to_one(&self) -> Option<&(f64, f64, usize, usize)> {
        self.transitions.iter().find(|t| t.2 >= 2 && t.3 == 1)
    }
}

/// Chooses the three study μ from the CEA onsets (Hopf points where a mode
/// turns unstable, any order) and the solved sweep points (any order):
/// - case 1: the first solved grid point past the second onset whose steady
///   state has two fundamentals or more (the paper's "two modes in the
///   response", its μ = 0.29); if none has, the first solved point past the
///   onset. With one onset only: the first solved point past it. On the
///   built-in brake the torus is born a little after the second onset: at
///   Nh = 5 the first point past it (μ = 0.26) is still the single 1271 Hz
///   cycle;
/// - case 3: the first solved point with p = 1 after a point with p ≥ 2 (the
///   paper's "only one mode survives", its μ = 0.4), else the last solved point;
/// - case 2: the solved point nearest the middle of cases 1 and 3 (the lower
///   of two equally near).
///
/// Returns `None` when no onset precedes a solved point.
pub fn choose_cases(onsets: &[f64], sweep: &[SweepPoint]) -> Option<CaseChoice> {
    let mut on: Vec<f64> = onsets.iter().copied().filter(|m| m.is_finite()).collect();
    on.sort_by(f64::total_cmp);
    let &hopf = on.get(1).or(on.first())?;
    let which = if on.len() >= 2 {
        "second"
    } else {
        "first (the only)"
    };
    let mut pts: Vec<SweepPoint> = sweep.to_vec();
    pts.sort_by(|a, b| a.mu.total_cmp(&b.mu));
    let solved: Vec<SweepPoint> = pts.iter().copied().filter(|p| p.solved && p.p > 0).collect();
    let transitions = pts
        .windows(2)
        .filter(|w| w[0].solved && w[1].solved && w[0].p != w[1].p)
        .map(|w| (w[0].mu, w[1].mu, w[0].p, w[1].p))
        .collect();
    let past: Vec<SweepPoint> = solved.iter().copied().filter(|p| p.mu > hopf).collect();
    let (c1, r1) = match past.iter().find(|p| p.p >= 2) {
        Some(&p) if on.len() >= 2 => (
            p,
            format!(
                "the first solved grid point past the {which} Hopf point (μ = {hopf:.4}) \
                 with two modes in the response"
            ),
        ),
        _ => (
            *past.first()?,
            format!("the first solved grid point past the {which} Hopf point (μ = {hopf:.4})"),
        ),
    };
    let from_c1: Vec<SweepPoint> = solved.iter().copied().filter(|p| p.mu >= c1.mu).collect();
    let after = &from_c1[1..];
    // From case 1 on: case 1 itself may be the last point with two modes.
    let drop = from_c1
        .windows(2)
        .find(|w| w[0].p >= 2 && w[1].p == 1)
        .map(|w| (w[0].p, w[1]));
    let (c3, r3) = match drop {
        Some((before, p)) => (
            p,
            format!("the first point where only one mode survives (p {before} → 1)"),
        ),
        None => match after.last() {
            Some(&p) => (
                p,
                "the last solved point of the sweep (the number of modes never drops to one after two)"
                    .to_string(),
            ),
            None => (c1, "no solved point after case 1".to_string()),
        },
    };
    let mid = 0.5 * (c1.mu + c3.mu);
    let c2 = *solved
        .iter()
        .filter(|p| p.mu > c1.mu && p.mu < c3.mu)
        // Nearest the middle, the distance rounded to 1e-9 so that round-off
        // does not decide a tie: of two equally near, the first (lower μ).
        .min_by(|a, b| {
            let d = |p: &SweepPoint| ((p.mu - mid).abs() * 1e9).round();
            d(a).total_cmp(&d(b))
        })
        .unwrap_or(&c1);
    Some(CaseChoice {
        mu: [c1.mu, c2.mu, c3.mu],
        reasons: [
            r1,
            "the solved point nearest the middle of cases 1 and 3".to_string(),
            r3,
        ],
        transitions,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pts(list: &[(f64, usize)]) -> Vec<SweepPoint> {
        list.iter()
            .map(|&(mu, p)| SweepPoint { mu, p, solved: true })
            .collect()
    }

    #[test]
    fn paper_pattern_two_then_one_mode() {
        // The paper: Hopf at 0.26 and 0.28; p = 2 up to 0.36, then p = 1.
        let s = pts(&[(0.27, 1), (0.29, 2), (0.32, 2), (0.35, 2), (0.38, 1), (0.41, 1)]);
        let c = choose_cases(&[0.28, 0.26], &s).unwrap();
        assert_eq!(c.mu, [0.29, 0.32, 0.38]);
        assert_eq!(c.transitions, vec![(0.27, 0.29, 1, 2), (0.35, 0.38, 2, 1)]);
        assert!(c.reasons[0].contains("two modes"));
        assert!(c.reasons[2].contains("only one mode"));
    }

    #[test]
    fn case_one_waits_for_the_torus_past_the_second_onset() {
        // The built-in brake at Nh = 5: onsets 0.232 and 0.253, the cycle
        // still at 0.26, the torus from 0.28 on.
        let s = pts(&[(0.24, 1), (0.26, 1), (0.28, 2), (0.3, 2), (0.32, 2), (0.34, 2)]);
        let c = choose_cases(&[0.232, 0.253], &s).unwrap();
        assert_eq!(c.mu, [0.28, 0.3, 0.34]);
        assert!(c.reasons[0].contains("two modes"), "{:?}", c.reasons);
        // With one onset only, or no torus anywhere, the first point past it.
        let cycles = pts(&[(0.24, 1), (0.26, 1), (0.28, 1)]);
        assert_eq!(choose_cases(&[0.232, 0.253], &cycles).unwrap().mu[0], 0.26);
        assert_eq!(choose_cases(&[0.232], &s).unwrap().mu[0], 0.24);
    }

    #[test]
    fn a_drop_right_after_case_one_is_case_three() {
        let s = pts(&[(0.26, 1), (0.28, 2), (0.3, 1), (0.32, 1)]);
        let c = choose_cases(&[0.232, 0.253], &s).unwrap();
        assert_eq!(c.mu, [0.28, 0.28, 0.3]);
        assert!(c.reasons[2].contains("only one mode"), "{:?}", c.reasons);
    }

    #[test]
    fn a_torus_at_the_last_point_only_is_every_case() {
        let s = pts(&[(0.26, 1), (0.28, 1), (0.3, 2)]);
        let c = choose_cases(&[0.232, 0.253], &s).unwrap();
        assert_eq!(c.mu, [0.3, 0.3, 0.3]);
        assert!(
            c.reasons[2].contains("no solved point after case 1"),
            "{:?}",
            c.reasons
        );
    }

    #[test]
    fn a_tie_for_case_two_takes_the_lower_mu() {
        // 0.31 is the middle of 0.28 and 0.34 up to round-off, which differs
        // for 0.30 and 0.32 by 1e-16.
        let s = pts(&[(0.28, 2), (0.3, 2), (0.32, 2), (0.34, 2)]);
        assert_eq!(choose_cases(&[0.232, 0.253], &s).unwrap().mu[1], 0.3);
        let s = pts(&[(0.28, 2), (0.3 - 1e-6, 2), (0.32, 2), (0.34, 2)]);
        assert_eq!(choose_cases(&[0.232, 0.253], &s).unwrap().mu[1], 0.32);
    }

    #[test]
    fn no_drop_takes_the_last_point_and_skips_failures() {
        let mut s = pts(&[(0.2, 0), (0.24, 1), (0.28, 1), (0.32, 1), (0.36, 1)]);
        s.push(SweepPoint {
            mu: 0.4,
            p: 1,
            solved: false,
        });
        let c = choose_cases(&[0.236, 0.228], &s).unwrap();
        assert_eq!(c.mu, [0.24, 0.28, 0.36]);
        assert!(c.reasons[2].contains("last solved"));
    }

    #[test]
    fn nothing_past_the_hopf_point() {
        assert!(choose_cases(&[0.5], &pts(&[(0.2, 0), (0.4, 0)])).is_none());
        assert!(choose_cases(&[], &pts(&[(0.2, 1)])).is_none());
    }
}

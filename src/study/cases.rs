//! The three study cases, chosen like the paper's Table 3: one just past the
//! second Hopf point, one further on, one where only one mode survives.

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

/// Chooses the three study μ from the CEA onsets (Hopf points where a mode
/// turns unstable, any order) and the solved sweep points (any order):
/// - case 1: the first solved grid point past the second onset (past the first
///   when there is only one);
/// - case 3: the first solved point with p = 1 after a point with p ≥ 2 (the
///   paper's "only one mode survives", its μ = 0.4), else the last solved point;
/// - case 2: the solved point nearest the middle of cases 1 and 3.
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
    let c1 = *solved.iter().find(|p| p.mu > hopf)?;
    let after: Vec<SweepPoint> = solved.iter().copied().filter(|p| p.mu > c1.mu).collect();
    let drop = after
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
            None => (c1, "the only solved point past the Hopf point".to_string()),
        },
    };
    let mid = 0.5 * (c1.mu + c3.mu);
    let c2 = *solved
        .iter()
        .filter(|p| p.mu > c1.mu && p.mu < c3.mu)
        .min_by(|a, b| (a.mu - mid).abs().total_cmp(&(b.mu - mid).abs()))
        .unwrap_or(&c1);
    Some(CaseChoice {
        mu: [c1.mu, c2.mu, c3.mu],
        reasons: [
            format!("the first solved grid point past the {which} Hopf point (μ = {hopf:.4})"),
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
        assert!(c.reasons[2].contains("only one mode"));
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

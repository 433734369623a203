//! Grids of the friction coefficient μ: START:STOP:STEP, inclusive, or one
//! value.

/// What is wrong with a grid text.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GridProblem {
    #[error("not numbers")]
    NotNumbers,
    #[error("values must be finite")]
    NotFinite,
    #[error("wrong number of fields")]
    FieldCount,
    #[error("μ must be ≥ 0")]
    Negative,
    #[error("STOP is below START")]
    StopBelowStart,
    #[error("STEP must be positive")]
    StepNotPositive,
    #[error("{count} points is too many (at most {max})")]
    TooMany { count: u64, max: u64 },
}

/// How a grid is written, for messages.
pub const GRID_SYNTAX: &str = "expected START:STOP:STEP such as 0:1:0.01, or one value";

/// A grid text that is not a grid.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("μ grid {text}: {problem}; {GRID_SYNTAX}")]
pub struct GridError {
    /// The text as given.
    pub text: String,
    pub problem: GridProblem,
}

/// The largest number of grid points.
pub const MAX_GRID_POINTS: u64 = 100_000;

/// Parses START:STOP:STEP into an inclusive grid (or one value into a grid
/// of one point). Points are rounded to 12 decimals, so that 0.15 is not
/// 0.15000000000000002 in names and files, and the last point is STOP when
/// the steps reach it.
pub fn parse_grid(text: &str) -> Result<Vec<f64>, GridError> {
    let bad = |problem| GridError {
        text: text.to_string(),
        problem,
    };
    let nums: Result<Vec<f64>, _> = text.split(':').map(|p| p.trim().parse::<f64>()).collect();
    let nums = nums.map_err(|_| bad(GridProblem::NotNumbers))?;
    if nums.iter().any(|x| !x.is_finite()) {
        return Err(bad(GridProblem::NotFinite));
    }
    let (start, stop, step) = match nums[..] {
        [v] => (v, v, 1.0),
        [a, b, s] => (a, b, s),
        _ => return Err(bad(GridProblem::FieldCount)),
    };
    if start < 0.0 {
        return Err(bad(GridProblem::Negative));
    }
    if stop < start {
        return Err(bad(GridProblem::StopBelowStart));
    }
    if step <= 0.0 {
        return Err(bad(GridProblem::StepNotPositive));
    }
    let count = ((stop - start) / step + 1e-9).floor() as u64 + 1;
    if count > MAX_GRID_POINTS {
        return Err(bad(GridProblem::TooMany {
            count,
            max: MAX_GRID_POINTS,
        }));
    }
    let mut grid: Vec<f64> = (0..count)
        .map(|i| ((start + i as f64 * step) * 1e12).round() / 1e12)
        .collect();
    if let Some(last) = grid.last_mut() {
        if (stop - *last).abs() < 1e-9 * step.max(1.0) {
            *last = stop;
        }
    }
    Ok(grid)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grids_are_inclusive_and_rounded() {
        assert_eq!(parse_grid("0:0.3:0.1").unwrap(), vec![0.0, 0.1, 0.2, 0.3]);
        assert_eq!(parse_grid("0.15").unwrap(), vec![0.15]);
        assert_eq!(parse_grid("0.1:0.35:0.1").unwrap(), vec![0.1, 0.2, 0.3]);
    }

    #[test]
    fn bad_grids_name_the_problem() {
        let p = |t: &str| parse_grid(t).unwrap_err().problem;
        assert_eq!(p("a:b:c"), GridProblem::NotNumbers);
        assert_eq!(p("0:1"), GridProblem::FieldCount);
        assert_eq!(p("-1:1:0.1"), GridProblem::Negative);
        assert_eq!(p("1:0:0.1"), GridProblem::StopBelowStart);
        assert_eq!(p("0:1:0"), GridProblem::StepNotPositive);
        assert_eq!(p("0:inf:1"), GridProblem::NotFinite);
        assert!(matches!(p("0:1:1e-6"), GridProblem::TooMany { .. }));
        let e = parse_grid("0:1").unwrap_err().to_string();
        assert!(
            e.contains("0:1: wrong number of fields; expected START:STOP:STEP"),
            "{e}"
        );
    }
}

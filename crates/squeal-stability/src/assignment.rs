//! Minimum-cost assignment (Hungarian method, O(n³) with potentials), used to
//! match modes from one μ to the next. Hand-written: it is ~50 lines, and the
//! crates that offer it want integer costs or pull in large dependency trees.

/// For a rectangular cost matrix `cost[i][j]` (rows ≤ or ≥ cols), returns for
/// each row the column assigned to it (`None` if there are more rows than
/// columns and the row was left out), minimizing the total cost.
pub fn assign(cost: &[Vec<f64>]) -> Vec<Option<usize>> {
    let rows = cost.len();
    let cols = cost.first().map_or(0, Vec::len);
    if rows == 0 || cols == 0 {
        return vec![None; rows];
    }
    let n = rows.max(cols);
    // Square padding with a cost above any real entry.
    let big = cost
        .iter()
        .flatten()
        .filter(|c| c.is_finite())
        .fold(0.0f64, |a, &b| a.max(b.abs()))
        * 4.0
        + 1.0;
    let c = |i: usize, j: usize| -> f64 {
        if i < rows && j < cols && cost[i][j].is_finite() {
            cost[i][j]
        } else {
            big
        }
    };
    // Potentials u (rows), v (cols); p[j] = row matched to column j (1-based, 0 = none).
    let mut u = vec![0.0; n + 1];
    let mut v = vec![0.0; n + 1];
    let mut p = vec![0usize; n + 1];
    let mut way = vec![0usize; n + 1];
    for i in 1..=n {
        p[0] = i;
        let mut j0 = 0;
        let mut minv = vec![f64::INFINITY; n + 1];
        let mut used = vec![false; n + 1];
        loop {
            used[j0] = true;
            let i0 = p[j0];
            let mut delta = f64::INFINITY;
            let mut j1 = 0;
            for j in 1..=n {
                if !used[j] {
                    let cur = c(i0 - 1, j - 1) - u[i0] - v[j];
                    if cur < minv[j] {
                        minv[j] = cur;
                        way[j] = j0;
                    }
                    if minv[j] < delta {
                        delta = minv[j];
                        j1 = j;
                    }
                }
            }
            for j in 0..=n {
                if used[j] {
                    u[p[j]] += delta;
                    v[j] -= delta;
                } else {
                    minv[j] -= delta;
                }
            }
            j0 = j1;
            if p[j0] == 0 {
                break;
            }
        }
        loop {
            let j1 = way[j0];
            p[j0] = p[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut out = vec![None; rows];
    for (j, &i) in p.iter().enumerate().skip(1) {
        if i >= 1 && i <= rows && j <= cols {
            out[i - 1] = Some(j - 1);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute(cost: &[Vec<f64>]) -> f64 {
        fn rec(cost: &[Vec<f64>], i: usize, used: &mut Vec<bool>) -> f64 {
            if i == cost.len() {
                return 0.0;
            }
            let mut best = f64::INFINITY;
            for j in 0..cost[0].len() {
                if !used[j] {
                    used[j] = true;
                    best = best.min(cost[i][j] + rec(cost, i + 1, used));
                    used[j] = false;
                }
            }
            best
        }
        rec(cost, 0, &mut vec![false; cost[0].len()])
    }

    #[test]
    fn matches_brute_force() {
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for n in 1..7 {
            for m in n..n + 2 {
                let cost: Vec<Vec<f64>> = (0..n).map(|_| (0..m).map(|_| rnd()).collect()).collect();
                let a = assign(&cost);
                let total: f64 = a.iter().enumerate().map(|(i, j)| cost[i][j.unwrap()]).sum();
                assert!((total - brute(&cost)).abs() < 1e-12, "n={n} m={m}");
                let mut cols: Vec<_> = a.iter().map(|j| j.unwrap()).collect();
                cols.sort();
                cols.dedup();
                assert_eq!(cols.len(), n);
            }
        }
    }

    #[test]
    fn more_rows_than_columns_leaves_rows_out() {
        let cost = vec![vec![1.0], vec![0.0], vec![5.0]];
        assert_eq!(assign(&cost), vec![None, Some(0), None]);
    }
}

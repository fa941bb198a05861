//! One-to-one pairing that maximises the total MAC (spec §3): the linear
//! assignment problem, solved exactly by the Hungarian method with
//! potentials (O(n² m) for n ≤ m), never greedily.

/// The assignment maximising `Σ score[i][col(i)]` over one-to-one maps
/// between rows and columns. Returns for each row its column, or `None`
/// where there are more rows than columns and the row is left out.
pub fn max_assignment(score: &[Vec<f64>]) -> Vec<Option<usize>> {
    let rows = score.len();
    let cols = score.first().map_or(0, Vec::len);
    if rows == 0 || cols == 0 {
        return vec![None; rows];
    }
    if rows <= cols {
        let cost: Vec<Vec<f64>> = score
            .iter()
            .map(|r| r.iter().map(|s| -s).collect())
            .collect();
        hungarian(&cost, rows, cols).into_iter().map(Some).collect()
    } else {
        let cost: Vec<Vec<f64>> = (0..cols)
            .map(|j| (0..rows).map(|i| -score[i][j]).collect())
            .collect();
        let col_rows = hungarian(&cost, cols, rows);
        let mut out = vec![None; rows];
        for (j, &i) in col_rows.iter().enumerate() {
            out[i] = Some(j);
        }
        out
    }
}

/// Minimum-cost assignment of `n` rows to distinct columns of `m ≥ n`
/// (cost[i][j]); the classic shortest-augmenting-path form with row and
/// column potentials `u`, `v`.
fn hungarian(cost: &[Vec<f64>], n: usize, m: usize) -> Vec<usize> {
    let inf = f64::INFINITY;
    let mut u = vec![0.0; n + 1];
    let mut v = vec![0.0; m + 1];
    // p[j]: row (1-based) matched to column j (1-based); 0 = none.
    let mut p = vec![0usize; m + 1];
    let mut way = vec![0usize; m + 1];
    for i in 1..=n {
        p[0] = i;
        let mut j0 = 0;
        let mut minv = vec![inf; m + 1];
        let mut used = vec![false; m + 1];
        loop {
            used[j0] = true;
            let i0 = p[j0];
            let mut delta = inf;
            let mut j1 = 0;
            for j in 1..=m {
                if !used[j] {
                    let cur = cost[i0 - 1][j - 1] - u[i0] - v[j];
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
            for j in 0..=m {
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
    let mut row_col = vec![0; n];
    for j in 1..=m {
        if p[j] != 0 {
            row_col[p[j] - 1] = j - 1;
        }
    }
    row_col
}

#[cfg(test)]
mod tests {
    use super::*;

    fn total(score: &[Vec<f64>], a: &[Option<usize>]) -> f64 {
        a.iter()
            .enumerate()
            .filter_map(|(i, j)| j.map(|j| score[i][j]))
            .sum()
    }

    #[test]
    fn beats_greedy() {
        // Greedy takes (0,0)=0.9 and is left with (1,1)=0.1; the optimum is 0.8 + 0.8.
        let s = vec![vec![0.9, 0.8], vec![0.8, 0.1]];
        let a = max_assignment(&s);
        assert_eq!(a, vec![Some(1), Some(0)]);
    }

    #[test]
    fn matches_brute_force_on_small_rectangles() {
        let mut seed = 7u64;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed % 1000) as f64 / 1000.0
        };
        for (n, m) in [(3, 5), (4, 4), (5, 3), (2, 6)] {
            for _ in 0..20 {
                let s: Vec<Vec<f64>> = (0..n).map(|_| (0..m).map(|_| rnd()).collect()).collect();
                let a = max_assignment(&s);
                let best = brute(&s, 0, &mut vec![false; m]);
                assert!((total(&s, &a) - best).abs() < 1e-12, "{n}x{m}");
                let used: Vec<usize> = a.iter().flatten().copied().collect();
                let mut d = used.clone();
                d.sort_unstable();
                d.dedup();
                assert_eq!(d.len(), used.len());
                assert_eq!(used.len(), n.min(m));
            }
        }
    }

    fn brute(s: &[Vec<f64>], i: usize, used: &mut Vec<bool>) -> f64 {
        if i == s.len() {
            return 0.0;
        }
        let mut best = brute(s, i + 1, used); // row left out
        if s.len() <= used.len() {
            best = f64::NEG_INFINITY;
        }
        for j in 0..used.len() {
            if !used[j] {
                used[j] = true;
                best = best.max(s[i][j] + brute(s, i + 1, used));
                used[j] = false;
            }
        }
        best
    }
}

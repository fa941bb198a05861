//! The sparse kernel (shift-invert block Lanczos, Sturm counts) on a
//! structural pencil nobody on the team made: BCSSTK01 / BCSSTM01 of the
//! Harwell–Boeing collection (`tests/data/harwell_boeing`), a 48-coordinate
//! frame of 8 nodes with 6 coordinates each, lumped translational masses
//! and no rotary inertia, so that only 24 eigenvalues are finite. The
//! reference is an independent dense route: `M φ = μ K φ` through the
//! Cholesky factor of `K` (nalgebra), `λ = 1/μ`.

use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use modescope::solve::lanczos::{lowest_pairs, LanczosProblem, RESIDUAL_TOLERANCE};
use modescope::solve::shifted::{negative_pivots, LdltCode, Pencil};
use modescope::solve::sparse_assembly::{norm_one, sparse_matvec};
use nalgebra::{DMatrix, SymmetricEigen};

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/harwell_boeing");

/// A symmetric Matrix Market file (coordinate, lower triangle) as a dense
/// matrix.
fn read_symmetric(name: &str) -> DMatrix<f64> {
    let text = std::fs::read_to_string(format!("{DIR}/{name}")).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('%'));
    let size: Vec<usize> = lines
        .next()
        .unwrap()
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    let (n, entries) = (size[0], size[2]);
    let mut a = DMatrix::zeros(n, n);
    for line in lines.take(entries) {
        let f: Vec<&str> = line.split_whitespace().collect();
        let (i, j) = (
            f[0].parse::<usize>().unwrap() - 1,
            f[1].parse::<usize>().unwrap() - 1,
        );
        let v: f64 = f[2].parse().unwrap();
        a[(i, j)] = v;
        a[(j, i)] = v;
    }
    a
}

/// Full symmetric storage of the nonzeros, as the solver's matrices are.
fn to_sparse(a: &DMatrix<f64>) -> SparseColMat<usize, f64> {
    let n = a.ncols();
    let (mut col_ptr, mut row_idx, mut val) = (vec![0], Vec::new(), Vec::new());
    for j in 0..n {
        for i in 0..n {
            if a[(i, j)] != 0.0 {
                row_idx.push(i);
                val.push(a[(i, j)]);
            }
        }
        col_ptr.push(row_idx.len());
    }
    SparseColMat::new(
        SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx),
        val,
    )
}

/// The finite eigenvalues of `K φ = λ M φ`, ascending, for `K` positive
/// definite and `M` semi-definite.
fn dense_reference(k: &DMatrix<f64>, m: &DMatrix<f64>) -> Vec<f64> {
    let l = k.clone().cholesky().unwrap().l();
    let l_inv = l.try_inverse().unwrap();
    let c = &l_inv * m * l_inv.transpose();
    let c = 0.5 * (&c + c.transpose());
    let mu = SymmetricEigen::new(c).eigenvalues;
    let mu_max = mu.iter().copied().fold(0.0, f64::max);
    let mut lambda: Vec<f64> = mu
        .iter()
        .filter(|&&x| x > 1e-12 * mu_max)
        .map(|x| 1.0 / x)
        .collect();
    lambda.sort_by(f64::total_cmp);
    lambda
}

/// BCSSTK01/BCSSTM01: its finite eigenvalues by the dense route, and its
/// `K` and `M` in sparse full storage.
fn frame() -> (Vec<f64>, SparseColMat<usize, f64>, SparseColMat<usize, f64>) {
    let (k_dense, m_dense) = (
        read_symmetric("bcsstk01.mtx"),
        read_symmetric("bcsstm01.mtx"),
    );
    let reference = dense_reference(&k_dense, &m_dense);
    // Massless rotations carry no modes: one finite eigenvalue per
    // massive coordinate.
    assert_eq!(reference.len(), 24);
    (reference, to_sparse(&k_dense), to_sparse(&m_dense))
}

#[test]
fn bcsstk01_lowest_modes_match_an_independent_dense_solve_and_the_counts() {
    let (reference, k, m) = frame();
    let pencil = Pencil::new(&k, &m);
    let symbolic = pencil.analyse().unwrap();
    let factor = pencil.factor_llt(&symbolic, -1e-3 * reference[0]).unwrap();
    let problem = LanczosProblem {
        k: &k,
        m: &m,
        factor: &factor,
        k_norm: norm_one(&k),
        m_norm: norm_one(&m),
    };
    for wanted in [10, 24] {
        let pairs = lowest_pairs(&problem, wanted, &[], &[]).unwrap();
        assert_eq!(pairs.len(), wanted);
        for (i, (p, r)) in pairs.iter().zip(&reference).enumerate() {
            let rel = (p.value / r - 1.0).abs();
            assert!(
                rel < 1e-9,
                "mode {}: {} against {r} ({rel:e})",
                i + 1,
                p.value
            );
            assert!(p.residual <= RESIDUAL_TOLERANCE, "mode {}", i + 1);
        }
        // M-orthonormal shapes.
        for (i, a) in pairs.iter().enumerate() {
            let mut ma = vec![0.0; a.vector.len()];
            sparse_matvec(&m, &a.vector, &mut ma);
            for (j, b) in pairs.iter().enumerate() {
                let dot: f64 = ma.iter().zip(&b.vector).map(|(x, y)| x * y).sum();
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((dot - want).abs() < 1e-8, "φ{i}ᵀMφ{j} = {dot}");
            }
        }
    }
    // Sylvester's inertia: none below the lowest, ten below the gap after
    // the tenth, all 24 finite ones below twice the highest.
    let count = |shift: f64| pencil.count_below(&symbolic, shift).unwrap();
    assert_eq!(count(0.5 * reference[0]), 0);
    assert_eq!(count(0.5 * (reference[9] + reference[10])), 10);
    assert_eq!(count(2.0 * reference[23]), 24);
}

#[test]
fn our_ldlt_counts_the_frame_as_the_library_and_the_dense_solve_do() {
    // Our supernodal `LDLᵀ` on a frame modelled by others, its pattern
    // ordered by minimum degree on coordinates (no body blocks): its values
    // equal faer's, on one thread and side by side, and its negative pivots
    // give the dense solve's counts below, between and above the modes.
    let (lambda, k, m) = frame();
    let pencil = Pencil::new(&k, &m);
    let symbolic = pencil.analyse().unwrap();
    for (shift, below) in [
        (0.5 * lambda[0], 0),
        (0.5 * (lambda[9] + lambda[10]), 10),
        (2.0 * lambda[23], 24),
    ] {
        let library = pencil.ldlt_by(&symbolic, shift, LdltCode::Faer).unwrap();
        let scale = library.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for code in [LdltCode::Ours, LdltCode::OursSideBySide] {
            let ours = pencil.ldlt_by(&symbolic, shift, code).unwrap();
            let diff = ours
                .iter()
                .zip(&library)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(diff <= 1e-10 * scale, "{code:?}: {diff:e} of {scale:e}");
            assert_eq!(
                negative_pivots(&symbolic, &ours),
                Some(below),
                "{code:?} at {shift}"
            );
        }
    }
}

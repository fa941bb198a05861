use faer::Mat;
use modescope::model::synthetic::lattice;
use modescope::solve::shifted::Pencil;
use modescope::solve::sparse_assembly::assemble_sparse;
use std::time::Instant;

fn main() {
    let model = lattice(100, 100, true);
    let sys = assemble_sparse(&model).unwrap();
    let pencil = Pencil::of_system(&sys);
    let sym = pencil.analyse().unwrap();
    let llt = pencil.factor_llt(&sym, -1.0).unwrap();
    let (ldlt, _) = pencil.factor_ldlt(&sym, 5.4e4).unwrap();
    let n = sys.dof();
    let rhs = Mat::<f64>::from_fn(n, 6, |i, j| ((i * 7 + j * 13) % 17) as f64 - 8.0);
    for (name, f) in [
        ("llt", &llt),
        ("ldlt", &ldlt),
        ("llt", &llt),
        ("ldlt", &ldlt),
    ] {
        let mut t = Vec::new();
        for _ in 0..12 {
            let mut x = rhs.clone();
            let t0 = Instant::now();
            f.solve_in_place(x.as_mut()).unwrap();
            t.push(t0.elapsed().as_secs_f64() * 1e3);
        }
        t.sort_by(f64::total_cmp);
        println!("{name}: min {:.1} med {:.1} max {:.1}", t[0], t[6], t[11]);
    }
}
